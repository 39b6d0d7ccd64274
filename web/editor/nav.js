// The collection's tree: the collection, its categories, its coins and their
// faces, each a link to its route (the kiosk's), the current one marked.

import { pick } from '../kiosk/content.js';
import { h } from '../kiosk/dom.js';
import { formatRoute } from '../kiosk/routes.js';
import { word } from './words.js';

/** The tree of `app`'s collection, the route on screen marked. */
export function navigation(app) {
  const { model } = app.draft;
  const { route } = app;
  const name = (map, fallback) => pick(map, model.defaultLanguage, model.defaultLanguage) || fallback;
  const list = h('ul');
  const item = (text, target, current, className = '') => {
    const li = list.appendChild(h('li', '', className));
    const a = li.appendChild(h('a', text));
    a.href = formatRoute(target);
    if (current) a.setAttribute('aria-current', 'page');
    return li;
  };
  item(word('collection'), { screen: 'home' }, route.screen === 'home', 'root');
  list.appendChild(h('li', word('categories'), 'heading'));
  for (const c of model.categories) {
    item(name(c.name, c.id), { screen: 'category', category: c.id }, route.category === c.id, 'category');
  }
  list.appendChild(h('li', word('coins'), 'heading'));
  for (const coin of model.coins) {
    item(name(coin.name, coin.id), { screen: 'coin', coin: coin.id, side: coin.faces.obverse ? 'obverse' : 'reverse' }, false, 'coin');
    for (const side of ['obverse', 'reverse'].filter((s) => coin.faces[s])) {
      const count = coin.faces[side].hotspots.length;
      const li = item(`${word(side)} (${count})`, { screen: 'coin', coin: coin.id, side },
        route.coin === coin.id && route.side === side, 'face');
      li.dataset.face = `${coin.id}/${side}`;
    }
  }
  const add = list.appendChild(h('li', '', 'add'));
  const button = add.appendChild(h('button', `+ ${word('newCoin')}`));
  button.type = 'button';
  button.dataset.action = 'new-coin';
  button.onclick = () => app.inspector.newCoin();
  const addCategory = add.appendChild(h('button', `+ ${word('newCategory')}`));
  addCategory.type = 'button';
  addCategory.dataset.action = 'new-category';
  addCategory.onclick = () => app.inspector.newCategory();
  return list;
}
