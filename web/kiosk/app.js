// The kiosk and public website: screens over the collection, around one viewer.
//
// Data flows one way: the location hash (a route) -> render(route) -> screens.
// Every action (a tap, the language switch, a link, back) changes the route;
// only the light and view, changed by the viewer, are written back into it.

import { Viewer } from '../viewer/index.js';
import { pick, readCollection, renderProse } from './content.js';
import { h } from './dom.js';
import { KioskMode } from './kiosk-mode.js';
import { HotspotOverlay, MAX_BUTTONS } from './overlay.js';
import { formatRoute, parseRoute, pathUrl, samePlace } from './routes.js';
import { showMe } from './show-me.js';
import { languageName, say, viewerWords } from './strings.js';
import { loadXml } from './xml.js';

// Visitors who ask their system for less motion get the end of each animation at once.
const reducedMotion = () => matchMedia('(prefers-reduced-motion: reduce)').matches;
const DEFAULT_LIGHT = [0.4, 0.4, Math.sqrt(1 - 0.32)];
const REOPEN_MS = [2000, 4000, 8000]; // a face that could not open is tried again, while it is on screen

/** The app in `root`, or null when the collection cannot be read (the page says so; the console says why). */
export async function start(root, contentUrl = 'content/collection.xml') {
  const params = new URLSearchParams(location.search);
  let model;
  try {
    model = readCollection(await loadXml(contentUrl));
  } catch (e) {
    root.textContent = say(navigator.language.slice(0, 2), 'noCollection');
    root.classList.add('unavailable');
    console.error(`Relume: the collection cannot be shown: ${e.message}`);
    return null;
  }
  const mode = params.has('website') ? 'website' : params.has('kiosk') ? 'kiosk' : model.mode;
  const idle = {
    timeout: Number(params.get('idle')) || model.idle.timeout,
    countdown: Number(params.get('countdown')) || model.idle.countdown,
  };
  const app = new App(root, model, mode, idle);
  window.relume = app; // for the console and the browser tests
  return app;
}

class App {
  constructor(root, model, mode, idle) {
    this.root = root;
    this.model = model;
    this.mode = mode;
    this.lang = model.defaultLanguage;
    this.route = { screen: 'home' };
    this.openFace = null; // "coin/side" in the viewer, or being opened
    this.shownFace = null; // "coin/side" once it is open
    this.animation = null;
    document.documentElement.classList.add(`mode-${mode}`);
    this.shell();
    this.viewer = new Viewer(this.el.viewer, { light: DEFAULT_LIGHT, words: viewerWords(this.lang) });
    this.viewer.on('view', () => this.rememberLightAndView());
    this.viewer.on('light', () => this.rememberLightAndView());
    this.viewer.on('error', (e) => {
      if (e.tile) console.warn(`Relume: tile ${e.tile} failed, retrying: ${e.message}`);
      else console.error(`Relume: cannot open ${e.url ?? 'the viewer'}: ${e.message}`);
    });
    this.hotspots = new HotspotOverlay(this.viewer, (spot) => this.hotspotButton(spot));
    if (mode === 'kiosk') this.kiosk = new KioskMode(this, idle);
    addEventListener('hashchange', () => this.render(parseRoute(location.hash)));
    this.render(parseRoute(location.hash));
  }

  // --- the page's fixed parts ---

  shell() {
    this.root.replaceChildren();
    const el = (tag, className, parent = this.root, attrs = {}) => parent.appendChild(Object.assign(h(tag, '', className), attrs));
    const header = el('header', 'bar');
    this.el = { header };
    this.el.home = el('button', 'nav home', header, { type: 'button', onclick: () => this.go({ screen: 'home' }) });
    this.el.back = el('button', 'nav back', header, { type: 'button', onclick: () => this.back() });
    this.el.title = el('div', 'collection-title', header);
    this.el.languages = el('nav', 'languages', header);
    if (this.model.demo) this.el.demo = el('div', 'demo-banner', this.root, { role: 'note' });
    const main = el('main', 'screens');
    this.el.homeScreen = el('section', 'screen home-screen', main);
    this.el.categoryScreen = el('section', 'screen category-screen', main);
    const coin = el('section', 'screen coin-screen', main);
    this.el.coinScreen = coin;
    const stage = el('div', 'stage', coin);
    this.el.flipper = el('div', 'flipper', stage);
    this.el.viewer = el('div', 'coin-viewer', this.el.flipper);
    this.el.hint = el('p', 'hint', stage);
    this.el.flip = el('button', 'flip', stage, { type: 'button', onclick: () => this.flip() });
    this.el.details = el('aside', 'details', coin);
    this.el.story = el('aside', 'story', coin);
    this.el.story.hidden = true;
    this.el.idle = el('div', 'idle-warning', this.root, { role: 'alertdialog', hidden: true });
    this.el.attract = el('div', 'attract', this.root, { hidden: true });
  }

  // --- routes ---

  /** Show a route, as a new history entry (or replacing this one). */
  go(route, { replace = false } = {}) {
    const hash = formatRoute({ lang: this.lang === this.model.defaultLanguage ? undefined : this.lang, ...route });
    if (replace) {
      history.replaceState(null, '', hash);
      this.render(parseRoute(hash));
    } else if (location.hash === hash) {
      this.render(parseRoute(hash));
    } else {
      location.hash = hash; // renders on hashchange
    }
  }

  back() {
    const r = this.route;
    if (r.screen === 'hotspot') return this.go({ screen: 'coin', coin: r.coin, side: r.side });
    if (r.screen === 'coin') {
      const category = this.model.coin.get(r.coin)?.categories[0];
      return this.go(category ? { screen: 'category', category } : { screen: 'home' });
    }
    return this.go({ screen: 'home' });
  }

  render(route) {
    this.stopAnimation();
    clearTimeout(this.remember); // a pending write belongs to the screen being left
    clearTimeout(this.reopen);
    this.lang = this.model.languages.includes(route.lang) ? route.lang : this.model.defaultLanguage;
    document.documentElement.lang = this.lang;
    this.viewer.setWords(viewerWords(this.lang));
    const known = (route.screen !== 'category' || this.category(route.category))
      && (!route.coin || this.model.coin.get(route.coin))
      && (route.screen !== 'hotspot' || this.model.hotspot.get(route.hotspot));
    this.route = known ? route : { screen: 'home' };
    this.header();
    for (const [screen, element] of [['home', this.el.homeScreen], ['category', this.el.categoryScreen]]) {
      element.hidden = this.route.screen !== screen;
    }
    this.el.coinScreen.hidden = !['coin', 'hotspot'].includes(this.route.screen);
    if (this.route.screen === 'home') this.homeScreen();
    if (this.route.screen === 'category') this.categoryScreen(this.category(this.route.category));
    if (!this.el.coinScreen.hidden) this.coinScreen(this.route);
  }

  category(id) {
    return this.model.categories.find((c) => c.id === id);
  }

  text(map) {
    return pick(map, this.lang, this.model.defaultLanguage) ?? '';
  }

  prose(map) {
    return renderProse(pick(map, this.lang, this.model.defaultLanguage), document, (target) => this.link(target));
  }

  /** An <a> for a curator's link to a coin or a hotspot. */
  link({ coin, hotspot }) {
    const a = document.createElement('a');
    const h = hotspot && this.model.hotspot.get(hotspot);
    const route = h ? { screen: 'hotspot', coin: h.coin, side: h.side, hotspot } : { screen: 'coin', coin, side: 'obverse' };
    if (this.lang !== this.model.defaultLanguage) route.lang = this.lang;
    a.href = formatRoute(route);
    a.className = 'story-link';
    return a;
  }

  header() {
    const { home, back, title, languages } = this.el;
    title.textContent = this.text(this.model.title);
    home.textContent = say(this.lang, 'home');
    back.textContent = `‹ ${say(this.lang, 'back')}`;
    home.hidden = back.hidden = this.route.screen === 'home';
    languages.setAttribute('aria-label', 'Language');
    languages.replaceChildren(...this.model.languages.map((lang) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.lang = lang;
      b.textContent = languageName(lang);
      b.setAttribute('aria-pressed', String(lang === this.lang));
      b.onclick = () => this.go({ ...this.route, lang, light: undefined, view: undefined, ...this.lightAndView() }, { replace: true });
      return b;
    }));
    if (this.el.demo) this.el.demo.textContent = say(this.lang, 'demo');
  }

  // --- screens ---

  homeScreen() {
    const s = this.el.homeScreen;
    s.replaceChildren(h('h1', this.text(this.model.title)));
    const intro = h('div', '', 'introduction');
    intro.appendChild(this.prose(this.model.introduction));
    s.appendChild(intro);
    s.appendChild(h('h2', say(this.lang, 'categories')));
    s.appendChild(this.cards(this.model.categories.map((c) => ({
      title: this.text(c.name),
      body: this.prose(c.description),
      image: this.thumb(this.model.coins.find((coin) => coin.categories.includes(c.id))),
      action: () => this.go({ screen: 'category', category: c.id }),
    }))));
  }

  categoryScreen(category) {
    const s = this.el.categoryScreen;
    s.replaceChildren(h('h1', this.text(category.name)));
    const about = h('div', '', 'introduction');
    about.appendChild(this.prose(category.description));
    s.appendChild(about);
    const coins = this.model.coins.filter((c) => c.categories.includes(category.id));
    s.appendChild(this.cards(coins.map((coin) => ({
      title: this.text(coin.name),
      body: document.createTextNode(this.text(coin.date)),
      image: this.thumb(coin),
      action: () => this.go({ screen: 'coin', coin: coin.id, side: 'obverse' }),
    }))));
  }

  cards(items) {
    const list = h('ul', '', 'cards');
    for (const item of items) {
      const button = h('button', '', 'card');
      button.type = 'button';
      if (item.image) button.appendChild(item.image);
      button.appendChild(h('span', item.title, 'card-title'));
      const body = h('span', '', 'card-body');
      body.appendChild(item.body);
      button.appendChild(body);
      button.onclick = item.action;
      const li = h('li');
      li.appendChild(button);
      list.appendChild(li);
    }
    return list;
  }

  thumb(coin, side = 'obverse') {
    if (!coin) return null;
    const img = document.createElement('img');
    img.src = pathUrl(`thumbs/${coin.id}-${side}.png`);
    img.alt = '';
    img.className = 'thumb';
    return img;
  }

  async coinScreen(route) {
    const coin = this.model.coin.get(route.coin);
    const side = coin.faces[route.side] ? route.side : 'obverse';
    this.details(coin, side);
    this.story(route.screen === 'hotspot' ? this.model.hotspot.get(route.hotspot) : null);
    const other = side === 'obverse' ? 'reverse' : 'obverse';
    this.el.flip.hidden = !coin.faces[other];
    this.el.flip.textContent = `⟲ ${say(this.lang, 'flip')} (${say(this.lang, other)})`;
    this.el.hint.textContent = say(this.lang, 'hint');
    const key = `${coin.id}/${side}`;
    if (this.openFace !== key) {
      const flipping = this.openFace?.startsWith(`${coin.id}/`);
      this.openFace = key;
      this.shownFace = null;
      this.hotspotButtons([]);
      if (flipping) await this.turn(90);
      try {
        await this.viewer.open(pathUrl(`faces/${coin.id}-${side}/info.json`));
      } catch {
        // The viewer says so in the visitor's words (and the console why); try again while on screen.
        if (this.openFace === key) this.reopenLater(key);
        return;
      } finally {
        if (flipping) await this.turn(0);
      }
      if (this.openFace !== key) return; // another route came meanwhile
      this.shownFace = key;
      this.reopenAttempts = 0;
    }
    if (route.view) this.viewer.setView(route.view);
    if (route.light) this.viewer.setLight(...route.light);
    this.hotspotButtons(coin.faces[side]?.hotspots ?? []);
  }

  /** Open the face again after a while (it failed: the server or the network may be back). */
  reopenLater(key) {
    const delay = REOPEN_MS[Math.min(this.reopenAttempts ?? 0, REOPEN_MS.length - 1)];
    this.reopenAttempts = (this.reopenAttempts ?? 0) + 1;
    clearTimeout(this.reopen);
    this.reopen = setTimeout(() => {
      if (this.openFace !== key) return;
      this.openFace = null;
      this.render(this.route);
    }, delay);
  }

  turn(degrees) {
    const from = this.el.flipper.style.transform || 'rotateY(0deg)';
    const to = `rotateY(${degrees}deg)`;
    this.el.flipper.style.transform = to;
    return this.el.flipper.animate([{ transform: from }, { transform: to }], { duration: reducedMotion() ? 0 : 220, easing: 'ease-in-out' }).finished;
  }

  flip() {
    const other = this.route.side === 'reverse' ? 'obverse' : 'reverse';
    this.go({ screen: 'coin', coin: this.route.coin, side: other });
  }

  details(coin, side) {
    const d = this.el.details;
    d.replaceChildren(h('h1', this.text(coin.name)));
    d.appendChild(h('p', say(this.lang, side), 'side'));
    const facts = h('dl', '', 'facts');
    const fact = (key, value) => { facts.appendChild(h('dt', say(this.lang, key))); facts.appendChild(h('dd', value)); };
    fact('date', this.text(coin.date));
    fact('mint', this.text(coin.mint));
    fact('material', this.text(coin.material));
    fact('weight', `${format(coin.weight.value, this.lang)} ${coin.weight.unit}`);
    fact('diameter', `${format(coin.diameter.value, this.lang)} ${coin.diameter.unit}`);
    d.appendChild(facts);
    const description = h('div', '', 'description');
    description.appendChild(this.prose(coin.description));
    d.appendChild(description);
    const spots = coin.faces[side]?.hotspots ?? [];
    if (spots.length) {
      d.appendChild(h('h2', say(this.lang, 'hotspots')));
      const list = h('ul', '', 'hotspot-list');
      // A list of tens of thousands would cost every frame (the page's layout walks it); past
      // the buttons a screen holds, the rest are found by zooming in on the coin.
      for (const spot of spots.slice(0, MAX_BUTTONS)) {
        const b = h('button', this.text(spot.title));
        b.type = 'button';
        b.onclick = () => this.go({ screen: 'hotspot', coin: coin.id, side, hotspot: spot.id });
        const li = h('li');
        li.appendChild(b);
        list.appendChild(li);
      }
      d.appendChild(list);
      const more = spots.length - MAX_BUTTONS;
      if (more > 0) d.appendChild(h('p', say(this.lang, 'moreHotspots').replace('{n}', format(more, this.lang)), 'more-hotspots'));
    }
    d.appendChild(h('p', `${say(this.lang, 'credits')}: ${this.text(coin.credits)}`, 'credits'));
  }

  story(spot) {
    const s = this.el.story;
    s.hidden = !spot;
    this.el.coinScreen.classList.toggle('with-story', Boolean(spot));
    if (!spot) return s.replaceChildren();
    const close = h('button', '×', 'close');
    close.type = 'button';
    close.setAttribute('aria-label', say(this.lang, 'close'));
    close.onclick = () => this.go({ screen: 'coin', coin: spot.coin, side: spot.side, ...this.lightAndView() });
    const title = h('h2', this.text(spot.title));
    title.tabIndex = -1; // focus lands on the story that opened, for keyboards and screen readers
    s.replaceChildren(close, title);
    const body = h('div', '', 'story-text');
    body.appendChild(this.prose(spot.story));
    s.appendChild(body);
    for (const media of spot.media) s.appendChild(this.media(media));
    s.onkeydown = (e) => { if (e.key === 'Escape') close.click(); };
    requestAnimationFrame(() => title.focus({ preventScroll: true }));
    if (spot.show) {
      const show = h('button', say(this.lang, 'showMe'), 'show-me');
      show.type = 'button';
      show.onclick = () => this.showMe(spot.show);
      s.appendChild(show);
    }
  }

  media(m) {
    const figure = h('figure', '', 'media');
    const src = pathUrl(`content/${m.src}`);
    const caption = this.text(m.caption);
    let element;
    if (m.type === 'image') {
      element = document.createElement('img');
      element.alt = caption;
    } else {
      element = document.createElement(m.type); // audio or video
      element.controls = true;
      if (m.captions) {
        const track = document.createElement('track');
        Object.assign(track, { kind: 'captions', src: pathUrl(`content/${m.captions}`), srclang: this.lang, default: true });
        element.appendChild(track);
      }
    }
    element.src = src;
    figure.appendChild(element);
    figure.appendChild(h('figcaption', caption));
    if (m.transcript.size) {
      const details = h('details');
      details.appendChild(h('summary', say(this.lang, 'transcript')));
      details.appendChild(this.prose(m.transcript));
      figure.appendChild(details);
    }
    return figure;
  }

  // --- hotspots on the coin ---

  hotspotButtons(spots) {
    this.hotspots.show(spots);
  }

  hotspotButton(spot) {
    const b = document.createElement('button');
    b.type = 'button';
    b.className = `hotspot ${spot.region.kind}`;
    b.setAttribute('aria-label', this.text(spot.title));
    b.dataset.hotspot = spot.id;
    b.onclick = () => this.go({ screen: 'hotspot', coin: spot.coin, side: spot.side, hotspot: spot.id, ...this.lightAndView() });
    return b;
  }

  // --- light and view ---

  /** The light and view of the coin on screen (to carry them into a route); none while a face opens. */
  lightAndView() {
    const showing = ['coin', 'hotspot'].includes(this.route.screen) && this.shownFace === this.openFace;
    return showing && this.viewer.camera ? { light: this.viewer.light, view: this.viewer.view } : {};
  }

  /** Keep the URL's light and view current, so that a link reopens this very view. */
  rememberLightAndView() {
    if (!['coin', 'hotspot'].includes(this.route.screen) || this.mode !== 'website') return;
    clearTimeout(this.remember);
    this.remember = setTimeout(() => {
      // The address may already show another screen whose hashchange has not
      // been handled yet (back, forward, a link): writing this screen's route
      // over it would undo that navigation.
      if (!samePlace(parseRoute(location.hash), this.route)) return;
      this.route = { ...this.route, ...this.lightAndView() };
      history.replaceState(null, '', formatRoute({ ...this.route, lang: this.lang === this.model.defaultLanguage ? undefined : this.lang }));
    }, 250);
  }

  /** Move the light and view to the curator's choice, smoothly. */
  showMe(show) {
    this.stopAnimation();
    this.animation = showMe(this.viewer, show, reducedMotion());
  }

  stopAnimation() {
    this.animation?.();
    this.animation = null;
  }
}

function format(value, lang) {
  return new Intl.NumberFormat(lang).format(value);
}
