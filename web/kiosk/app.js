// The kiosk and public website: screens over the collection, around one viewer.
//
// Data flows one way: the location hash (a route) -> render(route) -> screens.
// Every action (a tap, the language switch, a link, back) changes the route;
// only the light and view, changed by the viewer, are written back into it.

import { Viewer } from '../viewer/index.js';
import { pick, readCollection, renderProse } from './content.js';
import { placement } from './hotspots.js';
import { IdleWatch } from './idle.js';
import { formatRoute, parseRoute, samePlace } from './routes.js';
import { languageName, say } from './strings.js';

const SHOW_ME_MS = 1200;
// Visitors who ask their system for less motion get the end of each animation at once.
const reducedMotion = () => matchMedia('(prefers-reduced-motion: reduce)').matches;
const DEFAULT_LIGHT = [0.4, 0.4, Math.sqrt(1 - 0.32)];
const ATTRACT_PERIOD_S = 14; // one sweep of the light around the coin
const ATTRACT_COIN_S = 28; // then the next featured coin

export async function start(root, contentUrl = 'content/collection.xml') {
  const params = new URLSearchParams(location.search);
  let model;
  try {
    model = readCollection(await loadXml(contentUrl));
  } catch (e) {
    root.textContent = `The collection cannot be shown: ${e.message}`;
    throw e;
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

async function loadXml(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  const doc = new DOMParser().parseFromString(await response.text(), 'application/xml');
  const error = doc.querySelector('parsererror');
  if (error) throw new Error(`${url}: not well-formed XML (${error.textContent.split('\n')[0]})`);
  return doc;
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
    this.viewer = new Viewer(this.el.viewer, { maxInFlight: 6, light: DEFAULT_LIGHT });
    this.viewer.on('view', () => { this.placeHotspots(); this.rememberLightAndView(); });
    this.viewer.on('light', () => this.rememberLightAndView());
    new ResizeObserver(() => this.placeHotspots()).observe(this.el.viewer);
    if (mode === 'kiosk') this.kiosk(idle);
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
    this.lang = this.model.languages.includes(route.lang) ? route.lang : this.model.defaultLanguage;
    document.documentElement.lang = this.lang;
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
    img.src = `thumbs/${coin.id}-${side}.png`;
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
        await this.viewer.open(`faces/${coin.id}-${side}/info.json`);
      } catch (e) {
        this.viewer.showMessage(`${this.text(coin.name)}: ${e.message}`);
        return;
      } finally {
        if (flipping) await this.turn(0);
      }
      if (this.openFace !== key) return; // another route came meanwhile
      this.shownFace = key;
    }
    if (route.view) this.viewer.setView(route.view);
    if (route.light) this.viewer.setLight(...route.light);
    this.hotspotButtons(coin.faces[side]?.hotspots ?? []);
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
      for (const spot of spots) {
        const b = h('button', this.text(spot.title));
        b.type = 'button';
        b.onclick = () => this.go({ screen: 'hotspot', coin: coin.id, side, hotspot: spot.id });
        const li = h('li');
        li.appendChild(b);
        list.appendChild(li);
      }
      d.appendChild(list);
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
    const src = `content/${m.src}`;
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
        Object.assign(track, { kind: 'captions', src: `content/${m.captions}`, srclang: this.lang, default: true });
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
    this.spots = spots;
    this.viewer.overlay.replaceChildren(...spots.map((spot) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.className = `hotspot ${spot.region.kind}`;
      b.setAttribute('aria-label', this.text(spot.title));
      b.dataset.hotspot = spot.id;
      b.onclick = () => this.go({ screen: 'hotspot', coin: spot.coin, side: spot.side, hotspot: spot.id, ...this.lightAndView() });
      return b;
    }));
    this.placeHotspots();
  }

  placeHotspots() {
    if (!this.spots?.length || !this.viewer.camera) return;
    const buttons = this.viewer.overlay.children;
    this.spots.forEach((spot, i) => {
      const p = placement(spot.region, this.viewer.camera);
      Object.assign(buttons[i].style, {
        left: `${p.left}px`, top: `${p.top}px`, width: `${p.width}px`, height: `${p.height}px`,
        transform: `rotate(${p.rotation}deg)`,
      });
    });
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
    const from = { light: this.viewer.light, view: this.viewer.view };
    const to = {
      light: show.light ?? from.light,
      view: { zoom: show.zoom ?? from.view.zoom, center: show.center ?? from.view.center, rotation: show.rotation ?? from.view.rotation },
    };
    const turn = ((((to.view.rotation - from.view.rotation) % 360) + 540) % 360) - 180;
    const start = performance.now();
    const step = (now) => {
      const t = reducedMotion() ? 1 : Math.min(1, (now - start) / SHOW_ME_MS);
      const e = t < 0.5 ? 2 * t * t : 1 - (-2 * t + 2) ** 2 / 2;
      const mix = (a, b) => a + (b - a) * e;
      this.viewer.setView({
        zoom: from.view.zoom * (to.view.zoom / from.view.zoom) ** e,
        center: [mix(from.view.center[0], to.view.center[0]), mix(from.view.center[1], to.view.center[1])],
        rotation: from.view.rotation + turn * e,
      });
      this.viewer.setLight(...[0, 1, 2].map((k) => mix(from.light[k], to.light[k])));
      this.animation = t < 1 ? requestAnimationFrame(step) : null;
    };
    this.animation = requestAnimationFrame(step);
  }

  stopAnimation() {
    if (this.animation) cancelAnimationFrame(this.animation);
    this.animation = null;
  }

  // --- kiosk mode: no page zoom, selection or menu; idle warning, reset, attract ---

  kiosk(idle) {
    const stop = (e) => e.preventDefault();
    document.addEventListener('contextmenu', stop);
    document.addEventListener('selectstart', stop);
    document.addEventListener('dragstart', stop);
    document.addEventListener('wheel', (e) => { if (e.ctrlKey) e.preventDefault(); }, { passive: false });
    document.addEventListener('keydown', (e) => { if (e.ctrlKey && ['+', '-', '=', '0'].includes(e.key)) e.preventDefault(); });
    for (const name of ['gesturestart', 'gesturechange']) document.addEventListener(name, stop);
    const meta = document.querySelector('meta[name=viewport]');
    meta?.setAttribute('content', 'width=device-width, initial-scale=1, maximum-scale=1, user-scalable=no');
    this.idle = new IdleWatch({
      ...idle,
      onWarn: (left) => this.warn(left),
      onTick: (left) => this.warn(left),
      onCancel: () => { this.el.idle.hidden = true; },
      onReset: () => this.reset(),
    });
    for (const name of ['pointerdown', 'keydown', 'wheel']) {
      document.addEventListener(name, () => this.touched(), { capture: true, passive: true });
    }
    this.idle.restart();
  }

  touched() {
    if (!this.el.attract.hidden) {
      this.stopAttract();
      this.go({ screen: 'home' }, { replace: true });
      // The touch that wakes the kiosk must not also press what the home screen puts under it.
      const swallow = (e) => { e.stopPropagation(); e.preventDefault(); };
      document.addEventListener('click', swallow, { capture: true, once: true });
      setTimeout(() => document.removeEventListener('click', swallow, { capture: true }), 600);
    }
    this.idle.activity();
  }

  warn(left) {
    const box = this.el.idle;
    box.hidden = false;
    box.replaceChildren(h('h2', say(this.lang, 'idleTitle')), h('p', `${say(this.lang, 'idleBody')} ${left} ${say(this.lang, 'seconds')}`, 'countdown'));
  }

  /** Back to the start: every state reset, then the attract loop. */
  reset() {
    this.el.idle.hidden = true;
    this.stopAnimation();
    this.lang = this.model.defaultLanguage;
    if (this.viewer.camera) this.viewer.setView(this.viewer.camera.home());
    this.viewer.setLight(...DEFAULT_LIGHT);
    this.go({ screen: 'home' }, { replace: true });
    this.attract();
  }

  attract() {
    const featured = this.model.featured.filter((id) => this.model.coin.get(id));
    if (!featured.length) return;
    const box = this.el.attract;
    box.hidden = false;
    box.replaceChildren(h('p', say(this.lang, 'attract'), 'attract-call'));
    this.root.classList.add('attracting');
    const begin = performance.now();
    let shown = -1;
    const step = (now) => {
      const s = (now - begin) / 1000;
      const index = Math.floor(s / ATTRACT_COIN_S) % featured.length;
      if (index !== shown) {
        shown = index;
        this.render({ screen: 'coin', coin: featured[index], side: 'obverse' });
      }
      const a = (2 * Math.PI * s) / ATTRACT_PERIOD_S;
      this.viewer.setLight(0.75 * Math.cos(a), 0.75 * Math.sin(a));
      this.attracting = requestAnimationFrame(step);
    };
    this.attracting = requestAnimationFrame(step);
  }

  stopAttract() {
    cancelAnimationFrame(this.attracting);
    this.attracting = null;
    this.el.attract.hidden = true;
    this.root.classList.remove('attracting');
  }
}

function h(tag, text = '', className = '') {
  const e = document.createElement(tag);
  if (text) e.textContent = text;
  if (className) e.className = className;
  return e;
}

function format(value, lang) {
  return new Intl.NumberFormat(lang).format(value);
}
