// Relume's viewer: an embeddable, relightable view of one coin face.
//
//   const viewer = new Viewer(container, options);
//   await viewer.open('face/info.json');
//   viewer.setLight(x, y[, z]); viewer.setView({zoom, center, rotation});
//   viewer.setMode('specular', {kd, ks, exponent}); viewer.setBand('ir'); await viewer.whenIdle();
//
// Tiles that fail are fetched again until they arrive (see loader.js): the
// coarser level stays drawn meanwhile, `whenIdle()` waits, and after a few
// seconds without progress the viewer says that part of the image is still
// loading ('stalled' event) until the view is complete.
//
// Data flows one way: input -> camera and light -> scheduler -> loader ->
// texture cache -> renderer. A frame is drawn only when something changed.

import { viewerActions } from './actions.js';
import { TextureCache } from './cache.js';
import { Camera } from './camera.js';
import { checkComposite, drawsComposite } from './composite.js';
import { openFace, tileUrl } from './face.js';
import { Input } from './input.js';
import { normalise, rotateLight } from './light.js';
import { TileLoader } from './loader.js';
import { MODES, checkedParams, modeLayers } from './modes.js';
import { texCoords, tileKey } from './pyramid.js';
import { drawnLayers, frameRecipe, modeShading } from './recipe.js';
import { Renderer } from './renderer.js';
import { addStylesheet, fetchResource, loadShaders } from './resources.js';
import { drawList, plan } from './scheduler.js';

const DEFAULT_LIGHT = [0.4, 0.4, Math.sqrt(1 - 0.32)];
const RADIANS = Math.PI / 180;
// What the viewer says to a visitor; pages pass their own (translated) words.
export const WORDS = {
  stillLoading: 'Part of the image is still loading',
  cannotShow: 'This image cannot be shown right now.',
  noWebgl: 'This viewer needs WebGL2, which this browser does not provide.',
};

export class Viewer {
  /**
   * container: the element to fill. options: {light, mode, cacheBytes
   * (texture budget, default 256 MB), maxInFlight (tile images, default 12),
   * backoff ({firstMs, capMs}: retries of failed images, default 500 ms
   * doubling to 8 s), stallMs (no progress for this long is a stall, default
   * 4000), indicator (default true), words (see WORDS)}.
   */
  constructor(container, options = {}) {
    this.options = options;
    this.container = container;
    this.handlers = {};
    this.face = null;
    this.camera = null;
    this.mode = options.mode ?? 'relight';
    this.band = null; // a spectral band's name: its layers stand in for the visible ones
    this.map = null; // the analysis map the map mode draws (face.maps)
    this.composite = null; // [red, green, blue] sources of a false-colour composite drawn instead of the mode
    this.params = Object.fromEntries(Object.entries(MODES).map(([name, m]) => [name, { ...m.params }])); // relume render's defaults
    this.objectLight = normalise(options.light ?? DEFAULT_LIGHT);
    this.frameRequested = false;
    this.idleWaiters = [];
    this.words = { ...WORDS, ...options.words };
    this.stalled = false;
    this.build();
    this.resize();
    this.input = new Input(container, viewerActions(this, () => normalise(options.light ?? DEFAULT_LIGHT)));
    this.observer = new ResizeObserver(() => this.resize());
    this.observer.observe(container);
    this.onOnline = () => this.loader?.nudge({ force: true });
    addEventListener('online', this.onOnline);
  }

  build() {
    addStylesheet();
    this.container.classList.add('relume-viewer');
    if (!this.container.hasAttribute('tabindex')) this.container.tabIndex = 0;
    this.canvas = element('canvas', 'relume-canvas', this.container);
    this.overlay = element('div', 'relume-overlay', this.container);
    if (this.options.indicator !== false) {
      this.indicator = element('div', 'relume-light', this.container);
      this.indicator.setAttribute('aria-hidden', 'true');
      this.indicatorDot = element('div', 'relume-light-dot', this.indicator);
    }
    this.updateIndicator(); // where the light is before any face draws
    this.message = element('div', 'relume-message', this.container);
    this.message.setAttribute('role', 'status');
    this.notice = element('div', 'relume-notice', this.container);
    this.notice.setAttribute('role', 'status');
    this.notice.hidden = true;
  }

  /**
   * Open the face whose manifest is at `url`; resolves to the face model. On
   * failure the container says so in the visitor's words, and the promise
   * rejects (and 'error' reports) with what went wrong technically.
   */
  async open(url) {
    if (this.destroyed) throw new Error('this viewer was destroyed');
    try {
      this.renderer ??= new Renderer(this.canvas, await loadShaders());
    } catch (e) {
      this.say(e.noWebgl ? 'noWebgl' : 'cannotShow');
      this.emit('error', { message: e.message });
      throw e;
    }
    const face = await openFace(new URL(url, document.baseURI).href, fetchResource).catch((e) => {
      if (this.destroyed) throw e;
      this.close();
      this.say('cannotShow');
      this.emit('error', { message: e.message, url });
      throw e;
    });
    if (this.destroyed) throw new Error('this viewer was destroyed while the face opened');
    this.close();
    this.say(null);
    this.face = face;
    if (this.band && !face.bands.includes(this.band)) this.band = null;
    if (!face.maps.includes(this.map)) this.map = face.maps[0] ?? null;
    if (this.composite && !drawsComposite(face, this.composite)) this.composite = null;
    if (!this.layersOf(this.mode).every((l) => face.layers[l])) this.mode = 'relight'; // this face lacks the mode's layers
    this.camera = new Camera(face);
    this.cache = new TextureCache(this.options.cacheBytes ?? 256 * 2 ** 20, (key, tex) => {
      this.renderer.release(tex.texture);
      this.loader.forget(key);
    });
    this.wakeOnIdle = null; // any wake-up pending belongs to the previous face's loader
    this.loader = new TileLoader({
      maxInFlight: this.options.maxInFlight, backoff: this.options.backoff, stallMs: this.options.stallMs,
      onLoad: (key, bitmaps) => this.loaded(key, bitmaps), onError: (key, error) => this.failed(key, error),
      onStall: (stalled) => this.stall(stalled),
    });
    this.resize(); // sizes the camera's viewport, then asks for the tiles
    return face;
  }

  close() {
    this.cache?.clear();
    this.loader?.want([]);
    this.face = null;
    this.renderer?.draw({ width: this.canvas.width, height: this.canvas.height, items: [] }); // not the last face
    this.container.classList.add('relume-empty');
  }

  /** Take the viewer off the page: its listeners, observer, pending frame and tiles gone. */
  destroy() {
    this.close();
    this.destroyed = true;
    cancelAnimationFrame(this.frameId);
    this.frameRequested = false;
    removeEventListener('online', this.onOnline);
    this.input.destroy();
    this.observer.disconnect();
    this.container.replaceChildren();
  }

  get light() {
    return [...this.objectLight];
  }

  /** Set the object-space light; z defaults to what makes it unit length. Non-finite values are ignored. */
  setLight(x, y, z) {
    if (![x, y, z ?? 0].every(Number.isFinite)) return; // a NaN light would draw black for good
    this.objectLight = normalise([x, y, z ?? Math.sqrt(Math.max(0, 1 - x * x - y * y))]);
    this.emit('light', { light: this.light });
    this.loader?.nudge(); // someone is looking: failed tiles are tried again now
    this.redraw();
  }

  get view() {
    return this.camera ? structuredClone(this.camera.view) : null;
  }

  /** Change any of {zoom, center, rotation}; the light stays where it is on screen. */
  setView(view) {
    if (!this.camera) return;
    const before = this.camera.view.rotation;
    this.camera.set(view);
    this.turnLight(this.camera.view.rotation - before);
    this.viewChanged();
  }

  /** Whether this browser can draw the modes that look at neighbours (float framebuffers). */
  drawsFields() {
    return this.renderer?.floatTargets ?? false;
  }

  setMode(name, params = {}) {
    if (!Object.hasOwn(MODES, name)) throw new Error(`unknown mode ${name} (known: ${Object.keys(MODES).join(', ')})`);
    const layers = this.layersOf(name);
    if (this.face && !layers.every((l) => this.face.layers[l])) {
      throw new Error(`this face has no ${layers.join(' and ')} layer for mode ${name}`);
    }
    if (MODES[name].field && this.renderer && !this.renderer.floatTargets) {
      throw new Error(`this browser cannot draw mode ${name}: it renders into no float framebuffer (EXT_color_buffer_float)`);
    }
    this.params[name] = checkedParams(name, params);
    this.mode = name;
    this.update();
  }

  /** Draw a spectral band of the face (relume build --band), or the visible light with null. */
  setBand(name) {
    if (name !== null && !this.face?.bands.includes(name)) {
      throw new Error(`this face has no band ${name} (bands: ${this.face?.bands.join(', ') || 'none'})`);
    }
    const layers = modeLayers(this.mode, name, this.map);
    if (!layers.every((l) => this.face.layers[l])) throw new Error(`band ${name} has no ${layers.join(' and ')} layer for mode ${this.mode}`);
    this.band = name;
    this.update();
  }

  /** Which analysis map of the face (face.maps: lo, od, ...) the map mode draws, the band's own where a band is drawn. */
  setMap(name) {
    if (!this.face?.maps.includes(name)) throw new Error(`this face has no map ${name} (maps: ${this.face?.maps.join(', ') || 'none'})`);
    const [layer] = modeLayers('map', this.band, name);
    if (!this.face.layers[layer]) throw new Error(`band ${this.band} has no map ${name}`);
    this.map = name;
    this.update();
  }

  /** Draw a false-colour composite of three sources (composite.js: bands, visible, red, green, blue), or the mode with null. */
  setComposite(sources) {
    if (sources !== null) checkComposite(this.face, sources);
    this.composite = sources && [...sources];
    this.update();
  }

  /** [low, high]: the map mode's scale ends in the map's own units (its layer's dequantisation). */
  mapRange() {
    const { scale, bias } = this.face.layers[this.layersOf('map')[0]];
    const { low, high } = this.params.map;
    return [bias[0] + low * scale[0], bias[0] + high * scale[0]];
  }

  /** The face's layers a mode reads, in binding order: the band's own where a band is drawn. */
  layersOf(mode) {
    return modeLayers(mode, this.band, this.map);
  }

  /**
   * Resolves once every tile the current view needs is drawn. Failing tiles
   * are retried, so it waits through an outage; `stalled` (and the 'stalled'
   * event) tells when nothing has arrived for a while.
   */
  whenIdle() {
    if (this.isIdle()) return Promise.resolve();
    return new Promise((resolve) => this.idleWaiters.push(resolve));
  }

  /** The canvas as a PNG Blob. */
  snapshot() {
    this.frame();
    return new Promise((resolve) => this.canvas.toBlob(resolve, 'image/png'));
  }

  /**
   * Listen to 'light', 'view', 'idle', 'error' ({message, url} when a face
   * cannot open; {tile, message} at a tile's first failure, retried since) or
   * 'stalled' ({stalled, missing: tile images still to come}); returns a
   * function that stops listening.
   */
  on(event, handler) {
    (this.handlers[event] ??= new Set()).add(handler);
    return () => this.handlers[event].delete(handler);
  }

  emit(event, detail) {
    for (const handler of this.handlers[event] ?? []) handler(detail);
  }

  // --- internals ---

  // Rotating the coin on screen turns the object-space light with it, so that
  // the light stays put on screen.
  turnLight(degrees) {
    if (!degrees) return;
    this.objectLight = rotateLight(this.objectLight, degrees * RADIANS);
    this.emit('light', { light: this.light });
  }

  viewChanged() {
    this.emit('view', { view: this.view });
    this.update();
    this.loader?.nudge();
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.container;
    const dpr = window.devicePixelRatio || 1;
    this.canvas.width = Math.max(1, Math.round(w * dpr));
    this.canvas.height = Math.max(1, Math.round(h * dpr));
    if (this.camera) {
      this.camera.setViewport(w, h);
      this.update();
    }
  }

  /** Work out what the view needs, ask the loader for what is missing, and redraw. */
  update() {
    if (!this.face) return;
    const dpr = window.devicePixelRatio || 1;
    const p = plan(this.face, this.camera.visiblePolygon(), this.camera.view.center, this.camera.scale() * dpr);
    const layers = [...new Set(drawnLayers(this))];
    this.targets = p.targets;
    this.keep = new Set(p.wanted.flatMap((t) => layers.map((l) => layerKey(l, t))));
    const jobs = [];
    for (const tile of p.wanted) {
      for (const layer of layers) {
        const key = layerKey(layer, tile);
        if (this.cache.has(key)) continue;
        const number = this.face.levels[tile.index].number;
        const { images, stored } = this.face.layers[layer];
        const urls = stored.map((j) => tileUrl(this.face, images[j], number, tile.col, tile.row));
        jobs.push({ key, urls });
      }
    }
    this.loader.want(jobs);
    this.redraw();
  }

  loaded(key, bitmaps) {
    const { images, stored } = this.face.layers[key.slice(0, key.lastIndexOf(':'))]; // a band's layer names hold colons
    const texture = this.renderer.upload(bitmaps, stored, images.length);
    for (const b of bitmaps) b.close();
    this.cache.put(key, texture, texture.bytes, this.keep);
    this.redraw();
  }

  failed(key, error) {
    this.emit('error', { tile: key, message: String(error?.message ?? error) });
  }

  stall(stalled) {
    this.stalled = stalled;
    this.notice.hidden = !stalled;
    this.notice.textContent = stalled ? this.words.stillLoading : '';
    this.emit('stalled', { stalled, missing: this.loader.missing });
  }

  redraw() {
    if (this.frameRequested || this.destroyed) return;
    this.frameRequested = true;
    this.frameId = requestAnimationFrame(() => this.frame());
  }

  frame() {
    this.frameRequested = false;
    if (!this.face || !this.renderer) return;
    const layers = drawnLayers(this);
    const ready = (tile) => layers.every((l) => this.cache.has(layerKey(l, tile)));
    const items = drawList(this.face, this.targets, ready).map(({ tile, rect }) => ({
      rect,
      uv: texCoords(this.face, tile.index, tile.col, tile.row, rect),
      textures: layers.map((l) => this.cache.get(layerKey(l, tile)).texture), // in binding order
    }));
    this.renderer.draw({ width: this.canvas.width, height: this.canvas.height, clip: this.camera.clipMatrix(), ...frameRecipe(this), items });
    // Hotspots over a stage with no image on it point at nothing: the overlay waits for the first tile.
    this.container.classList.toggle('relume-empty', items.length === 0);
    this.updateIndicator();
    this.settle();
  }

  /** The relight pass's uniforms of the mode's layers at `light` (recipe.js). */
  shading(light = this.objectLight) {
    return modeShading(this, light);
  }

  isIdle() {
    return Boolean(this.face && this.loader.idle && !this.frameRequested);
  }

  settle() {
    if (!this.isIdle()) {
      // One wake-up per busy spell, not one per frame drawn while tiles arrive.
      if (!this.wakeOnIdle) {
        this.wakeOnIdle = this.loader.whenIdle().then(() => {
          this.wakeOnIdle = null;
          this.redraw();
        });
      }
      return;
    }
    this.emit('idle', {});
    for (const resolve of this.idleWaiters.splice(0)) resolve();
  }

  updateIndicator() {
    if (!this.indicator) return;
    const [x, y] = rotateLight(this.objectLight, -(this.camera?.view.rotation ?? 0) * RADIANS);
    this.indicatorDot.style.left = `${50 + 50 * x}%`;
    this.indicatorDot.style.top = `${50 - 50 * y}%`;
  }

  /** Show `text` over the view (null or '' hides it). */
  showMessage(text) {
    this.messageKey = null;
    this.message.textContent = text ?? '';
  }

  /** Replace some of the words the viewer says (a page's language changed). */
  setWords(words) {
    Object.assign(this.words, words);
    if (this.messageKey) this.say(this.messageKey);
    if (this.stalled) this.notice.textContent = this.words.stillLoading;
  }

  say(key) {
    this.showMessage(key && this.words[key]);
    this.messageKey = key;
  }
}

/** The cache and loader key of one layer's tile: `LAYER:TILE`. */
function layerKey(layer, tile) {
  return `${layer}:${tileKey(tile)}`;
}

function element(tag, className, parent) {
  const e = document.createElement(tag);
  e.className = className;
  parent.appendChild(e);
  return e;
}
