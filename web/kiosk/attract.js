// The attract loop of an idle kiosk: the featured coins one after another,
// the light sweeping slowly round each, until a visitor touches the screen.

import { h } from './dom.js';
import { contentUrl } from './routes.js';
import { say } from './strings.js';

const ATTRACT_PERIOD_S = 14; // one sweep of the light around the coin
const ATTRACT_COIN_S = 28; // then the next featured coin

export class AttractLoop {
  /** app: the App (its model, viewer, page, language and lifetime). */
  constructor(app) {
    this.app = app;
    this.frame = null;
  }

  get running() {
    return !this.app.el.attract.hidden;
  }

  start() {
    const { app } = this;
    const featured = app.model.featured.filter((id) => app.model.coin.get(id));
    if (!featured.length) return;
    const box = app.el.attract;
    box.hidden = false;
    const call = app.model.theme.attract.size ? app.text(app.model.theme.attract) : say(app.lang, 'attract');
    box.replaceChildren(h('p', call, 'attract-call'));
    if (app.model.theme.logo) box.prepend(Object.assign(h('img', '', 'attract-logo'), { src: contentUrl(app.model.theme.logo), alt: '' }));
    app.root.classList.add('attracting');
    const begin = performance.now();
    let shown = -1;
    const step = (now) => {
      const s = (now - begin) / 1000;
      const index = Math.floor(s / ATTRACT_COIN_S) % featured.length;
      if (index !== shown) {
        shown = index;
        app.render({ screen: 'coin', coin: featured[index], side: 'obverse' });
      }
      const a = (2 * Math.PI * s) / ATTRACT_PERIOD_S;
      app.viewer.setLight(0.75 * Math.cos(a), 0.75 * Math.sin(a));
      this.frame = app.lifetime.requestAnimationFrame(step);
    };
    step(begin); // the first coin at once, not on a frame that a loaded machine may give late
  }

  stop() {
    this.app.lifetime.cancelAnimationFrame(this.frame);
    this.frame = null;
    this.app.el.attract.hidden = true;
    this.app.root.classList.remove('attracting');
  }
}
