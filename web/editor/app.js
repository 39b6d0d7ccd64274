// The curator's editor: the collection's tree, the face in the relightable
// viewer with its hotspots, the texts of what is selected, validation as the
// curator types, saving. Routes are the kiosk's (#/coin/ID/SIDE/hotspot/HID).
//
// Data flows one way: an action -> one edit of the draft's text (draft.js) ->
// every view drawn again from the parsed text. The server (api.js) only
// loads, checks, saves and builds faces.

import { h } from '../kiosk/dom.js';
import { formatRoute, parseRoute, pathUrl } from '../kiosk/routes.js';
import { Viewer } from '../viewer/index.js';
import { Api, ApiError } from './api.js';
import { Draft } from './draft.js';
import { FaceEditor } from './face-editor.js';
import { Inspector } from './inspector.js';
import { navigation } from './nav.js';
import { Problems } from './problems.js';
import { word } from './words.js';

const STATUS_MS = { building: 700, idle: 3000 };
const REDRAW_MS = 300; // after the last keystroke, the tree and the outlines show the new names

/** The editor in `root`, served by `relume edit` (the token is in the page's address). */
export async function start(root) {
  const token = new URLSearchParams(location.search).get('token') ?? '';
  const api = new Api(new URL('../', location.href), token);
  let loaded;
  try {
    loaded = await api.collection();
  } catch (e) {
    root.textContent = e.status === 403 ? 'Open the address that relume edit printed (it holds the key to this collection).' : e.message;
    return null;
  }
  let app;
  try {
    app = new EditorApp(root, api, loaded);
  } catch (e) {
    // Well-formed, but missing what the kiosk's model needs (a coin's weight, a hotspot's shape): mend by hand.
    await unreadable(root, api, loaded, e);
    return null;
  }
  window.relumeEditor = app; // for the console and the browser tests
  return app;
}

/** The page for a collection the editor cannot show: what `relume validate` says, and how to go on. */
async function unreadable(root, api, loaded, error) {
  const { problems } = await api.check(loaded.text).catch(() => ({ problems: [] }));
  const list = h('ol', '', 'problem-list');
  for (const p of problems) list.appendChild(h('li', `${word('line')} ${p.line}: ${p.message}`, 'problem'));
  root.replaceChildren(h('h1', `${word('title')}: ${loaded.name}`), h('p', word('unreadable'), 'unreadable'),
    list.childElementCount ? list : h('p', error.message, 'problem'));
  root.classList.add('cannot-edit');
}

class EditorApp {
  constructor(root, api, loaded) {
    this.api = api;
    this.name = loaded.name;
    this.draft = new Draft(loaded.text, loaded.digest);
    this.route = { screen: 'home' };
    this.saves = 0;
    this.el = this.build(root);
    this.viewer = new Viewer(this.el.viewer, { light: [0.4, 0.4, Math.sqrt(0.68)] });
    this.faceEditor = new FaceEditor(this.viewer, {
      select: (id) => this.select(id),
      change: (id, region, label) => this.inspector.changeRegion(id, region, label),
      add: (region) => this.inspector.addHotspot(region),
      remove: (id) => this.inspector.removeHotspot(id),
      tool: () => this.inspector?.tools(),
    }, word);
    this.inspector = new Inspector(this);
    this.problems = new Problems(this);
    this.draft.onChange(({ origin }) => this.changed(origin));
    addEventListener('hashchange', () => this.render(parseRoute(location.hash)));
    addEventListener('keydown', (e) => this.key(e));
    addEventListener('beforeunload', (e) => { if (this.draft.dirty || this.inspector.pendingMarkup()) e.preventDefault(); });
    this.render(parseRoute(location.hash));
    this.problems.check();
    this.pollStatus();
    if (loaded.cannot_save) this.say(loaded.cannot_save); // e.g. bytes that are not the file's encoding
  }

  build(root) {
    root.replaceChildren();
    const el = {};
    const add = (parent, tag, className, text = '') => parent.appendChild(h(tag, text, className));
    const bar = add(root, 'header', 'bar');
    add(bar, 'div', 'editor-title', `${word('title')}: ${this.name}`);
    el.undo = this.button(add(bar, 'span', 'group'), word('undo'), () => this.draft.undo(), 'undo');
    el.redo = this.button(el.undo.parentNode, word('redo'), () => this.draft.redo(), 'redo');
    el.save = this.button(add(bar, 'span', 'group'), word('save'), () => this.save(), 'save');
    el.saveState = add(el.save.parentNode, 'span', 'save-state');
    const previews = add(bar, 'span', 'group');
    this.button(previews, word('previewKiosk'), () => this.preview(false), 'preview-kiosk');
    this.button(previews, word('previewWebsite'), () => this.preview(true), 'preview-website');
    el.faces = add(bar, 'span', 'faces-state');
    el.faces.setAttribute('role', 'status');
    el.banner = add(root, 'div', 'banner');
    el.banner.hidden = true;
    const body = add(root, 'div', 'editor-body');
    el.nav = add(body, 'nav', 'tree');
    el.main = add(body, 'main', 'stage');
    el.tools = add(el.main, 'div', 'tools');
    el.viewer = add(el.main, 'div', 'editor-viewer');
    el.hint = add(el.main, 'p', 'hint');
    el.inspector = add(body, 'aside', 'inspector');
    el.problems = add(root, 'section', 'problems');
    return el;
  }

  button(parent, text, onclick, name) {
    const b = parent.appendChild(h('button', text));
    b.type = 'button';
    b.onclick = onclick;
    if (name) b.dataset.action = name;
    return b;
  }

  // --- routes ---

  /** Show `route` now, as a new history entry (back and forward, and the tree's links, come by hashchange). */
  go(route) {
    history.pushState(null, '', formatRoute(route));
    this.render(parseRoute(location.hash));
  }

  /** Select hotspot `id` of the face on screen (null: none). */
  select(id) {
    const { coin, side } = this.route;
    this.go(id ? { screen: 'hotspot', coin, side, hotspot: id } : { screen: 'coin', coin, side });
  }

  render(route, { keepInspector = false } = {}) {
    const model = this.draft.model;
    const known = (route.screen !== 'category' || model.categories.some((c) => c.id === route.category))
      && (!route.coin || model.coin.get(route.coin)?.faces[route.side])
      && (route.screen !== 'hotspot' || model.hotspot.get(route.hotspot));
    this.route = known ? route : route.coin && model.coin.get(route.coin) ? { screen: 'coin', coin: route.coin, side: 'obverse' } : { screen: 'home' };
    this.el.nav.replaceChildren(navigation(this));
    const onFace = ['coin', 'hotspot'].includes(this.route.screen);
    this.el.main.hidden = !onFace;
    if (onFace) this.showFace();
    else this.faceEditor.draw(null);
    if (!keepInspector) this.inspector.render();
    this.updateBar();
  }

  async showFace() {
    const { coin, side } = this.route;
    const key = `${coin}-${side}`;
    const spots = this.draft.model.coin.get(coin).faces[side].hotspots;
    const labelled = spots.map((s) => ({ ...s, label: s.title.get(this.draft.model.defaultLanguage) ?? s.id }));
    this.inspector.tools();
    if (this.openFace !== key) {
      this.openFace = key;
      this.faceShown = null;
      this.faceEditor.show([], null);
      try {
        await this.viewer.open(`../faces/${pathUrl(key)}/info.json`);
      } catch {
        if (this.openFace === key) this.el.hint.textContent = word('faceMissing');
        this.openFace = null; // tried again when the faces change
        return;
      }
      if (this.openFace !== key) return;
      this.faceShown = key;
      this.inspector.tools();
    }
    this.faceEditor.show(labelled, this.route.hotspot ?? null);
  }

  /** The draft changed (an edit, undo or redo, a reload): every view again, from its text. */
  changed(origin) {
    // Typing (an edit made by a panel) keeps the panels, so that the field keeps its focus and caret,
    // and redraws the rest once the curator pauses: a large collection's model costs a few frames.
    const typed = Boolean(origin) && !['history', 'reload'].includes(origin);
    clearTimeout(this.redraw);
    if (typed) {
      this.inspector.update(origin);
      this.redraw = setTimeout(() => this.render(this.route, { keepInspector: true }), REDRAW_MS);
    } else {
      this.render(this.route);
    }
    this.updateBar();
    this.problems.changed();
  }

  updateBar() {
    const { history } = this.draft;
    this.el.undo.disabled = !history.undoLabel;
    this.el.redo.disabled = !history.redoLabel;
    this.el.undo.title = history.undoLabel ? `${word('undo')} ${history.undoLabel}` : '';
    this.el.redo.title = history.redoLabel ? `${word('redo')} ${history.redoLabel}` : '';
    const pending = this.inspector?.pendingMarkup() ?? 0;
    this.el.saveState.textContent = pending ? word('pendingMarkup') : this.draft.dirty ? word('unsaved') : this.savedNote ?? word('saved');
    document.documentElement.classList.toggle('dirty', this.draft.dirty || pending > 0);
  }

  key(e) {
    const typing = ['INPUT', 'TEXTAREA', 'SELECT'].includes(e.target.tagName);
    const mod = e.ctrlKey || e.metaKey;
    if (mod && e.key.toLowerCase() === 's') {
      e.preventDefault();
      this.save();
    } else if (mod && !typing && e.key.toLowerCase() === 'z') {
      e.preventDefault();
      if (e.shiftKey) this.draft.redo();
      else this.draft.undo();
    } else if (mod && !typing && e.key.toLowerCase() === 'y') {
      e.preventDefault();
      this.draft.redo();
    }
  }

  // --- saving, previews, the faces ---

  async save() {
    const text = this.draft.text;
    this.saving = true;
    try {
      const reply = await this.api.save(text, this.draft.digest);
      this.draft.saved(text, reply.digest);
      this.savedNote = `${word('saved')} (${reply.backup} keeps the version before)`;
      this.el.banner.hidden = true;
      this.problems.show(reply);
    } catch (e) {
      if (e instanceof ApiError && e.status === 409) this.conflict(e.message);
      else this.say(e.message);
    }
    this.saving = false;
    this.saves += 1; // answered, saved or not (the browser tests wait on it)
    this.updateBar();
  }

  /** Say that the file changed on disk (to `digest`, where known); "Keep editing" is not asked again for that change. */
  conflict(message, digest = null) {
    const b = this.el.banner;
    b.replaceChildren(h('span', `${message} ${word('conflict')}`));
    this.button(b, word('reload'), () => this.reload(), 'reload');
    this.button(b, word('keep'), () => { b.hidden = true; this.dismissed = digest; }, 'keep');
    b.className = 'banner conflict';
    b.hidden = false;
  }

  async reload() {
    try {
      const loaded = await this.api.collection();
      this.draft.reload(loaded.text, loaded.digest);
      this.el.banner.hidden = true;
    } catch (e) {
      this.say(`${this.name}: ${e.message}; the editor keeps what it shows`);
    }
  }

  say(message) {
    const b = this.el.banner;
    b.replaceChildren(h('span', message));
    this.button(b, '×', () => { b.hidden = true; });
    b.className = 'banner';
    b.hidden = false;
  }

  /** The kiosk or the website on the draft as it is now, saved or not, in a new tab. */
  async preview(website) {
    await this.api.draft(this.draft.text);
    const route = formatRoute(this.route);
    open(`../preview/index.html${website ? '?website' : ''}${route}`, `relume-preview-${website ? 'website' : 'kiosk'}`);
  }

  async pollStatus() {
    let state = 'idle';
    try {
      const status = await this.api.status();
      state = status.faces.state;
      this.showFaces(status.faces);
      const news = status.digest !== this.draft.digest && status.digest !== this.dismissed;
      if (news && !this.saving && this.el.banner.hidden) this.conflict(`${this.name}: ${word('changedOnDisk')}`, status.digest);
    } catch (e) {
      this.el.faces.textContent = e.message;
    }
    setTimeout(() => this.pollStatus(), state === 'building' ? STATUS_MS.building : STATUS_MS.idle);
  }

  showFaces(faces) {
    const text = {
      ready: word('facesReady'),
      building: `${word('facesBuilding')} ${faces.done + 1} of ${faces.total}${faces.current ? ` (${faces.current})` : ''}`,
      waiting: `${word('facesWaiting')}: ${faces.message}`, failed: `${word('facesFailed')}: ${faces.message}`,
    }[faces.state] ?? faces.state;
    this.el.faces.textContent = text;
    this.el.faces.dataset.state = faces.state;
    const finished = faces.state === 'ready' && this.facesState !== 'ready';
    this.facesState = faces.state;
    if (finished && ['coin', 'hotspot'].includes(this.route.screen) && !this.faceShown) this.render(this.route, { keepInspector: true });
  }
}
