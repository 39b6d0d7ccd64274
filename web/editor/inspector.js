// What is selected, to edit beside the coin: the collection's, a category's,
// a coin's or a hotspot's texts (texts.js), a coin's facts and categories, a
// hotspot's "show me" and media; the tools over the viewer; new coins and
// categories. Each change is one edit of the draft.

import { h, reducedMotion } from '../kiosk/dom.js';
import { drawsMode } from '../kiosk/coin-screen.js';
import { showMe } from '../kiosk/show-me.js';
import { MODES } from '../viewer/modes.js';
import { childElements, markupOf } from './draft.js';
import { shapeElement } from './shapes.js';
import { escapeAttribute, escapeText } from './source.js';
import { TextsPanel } from './texts.js';
import { word } from './words.js';

// The modes a <show> may name (collection.xsd): natural light, the enhancements, and an analysis map.
const SHOW_MODES = ['relight', 'specular', 'shading', 'diffuse-gain', 'unsharp-image', 'unsharp-luminance',
  'unsharp-coefficients', 'unsharp-normals', 'detail', 'map'];
const ID = /^[A-Za-z_][\w.-]*$/;
const MIN_SHOW_Z = 0.01;

export class Inspector {
  constructor(app) {
    this.app = app;
    this.draft = app.draft;
    this.panels = [];
    this.form = null; // 'coin' or 'category' while a new one is being made
  }

  update(origin) {
    for (const panel of this.panels) panel.update(origin);
  }

  /** How many prose fields hold markup that is not well-formed (typed, so not yet in the draft). */
  pendingMarkup() {
    return this.app.el.inspector.querySelectorAll('td.invalid').length;
  }

  panel(find, key) {
    const panel = new TextsPanel(this.draft, word, () => this.app.updateBar());
    this.panels.push(panel);
    return panel.show(find, key);
  }

  /** The panel for the route on screen. */
  render() {
    const { route } = this.app;
    const el = this.app.el.inspector;
    this.panels = [];
    if (this.form) return el.replaceChildren(this.form === 'coin' ? this.coinForm() : this.categoryForm());
    const draft = this.draft;
    if (route.screen === 'home') {
      el.replaceChildren(h('h2', word('collection')), this.panel(() => draft.doc.documentElement, 'collection'));
    } else if (route.screen === 'category') {
      el.replaceChildren(h('h2', route.category), this.panel(() => draft.byId('category', route.category), `category/${route.category}`));
    } else if (route.screen === 'hotspot') {
      el.replaceChildren(...this.hotspot(route.hotspot));
    } else {
      el.replaceChildren(...this.coin(route.coin));
    }
  }

  coin(id) {
    const coin = () => this.draft.byId('coin', id);
    const out = [h('h2', id), this.panel(coin, `coin/${id}`)];
    const facts = h('div', '', 'facts');
    for (const name of ['weight', 'diameter']) {
      const measure = childElements(coin()).find((e) => e.localName === name);
      if (!measure) continue;
      facts.append(field(word(name), measure.textContent, (v) => this.setMeasure(coin, name, { value: v }), `${name}`),
        field(word('unit'), measure.getAttribute('unit'), (v) => this.setMeasure(coin, name, { unit: v }), `${name}-unit`));
    }
    out.push(facts, this.categories(coin));
    out.push(h('p', `${word('keysHint')}`, 'hint'));
    return out;
  }

  setMeasure(coin, name, { value, unit }) {
    const measure = childElements(coin()).find((e) => e.localName === name);
    const options = { key: `coin/${coin().getAttribute('id')}/${name}/${value === undefined ? 'unit' : 'value'}`, origin: this };
    if (unit !== undefined) return this.draft.setAttributes(measure, { unit }, name, options);
    return this.draft.setContent(measure, escapeText(value), name, options);
  }

  categories(coin) {
    const box = h('fieldset', '', 'coin-categories');
    box.appendChild(h('legend', word('inCategories')));
    const chosen = () => coin().getAttribute('categories').trim().split(/\s+/).filter(Boolean);
    for (const c of this.draft.model.categories) {
      const label = box.appendChild(h('label'));
      const check = label.appendChild(Object.assign(document.createElement('input'), { type: 'checkbox', checked: chosen().includes(c.id) }));
      check.dataset.category = c.id;
      label.append(` ${c.name.get(this.draft.defaultLanguage) ?? c.id}`);
      check.onchange = () => {
        const ids = this.draft.model.categories.map((k) => k.id)
          .filter((k) => (k === c.id ? check.checked : chosen().includes(k)));
        this.draft.setAttributes(coin(), { categories: ids.join(' ') }, 'categories');
      };
    }
    return box;
  }

  hotspot(id) {
    const spot = () => this.draft.byId('hotspot', id);
    const remove = h('button', word('deleteHotspot'), 'danger');
    remove.type = 'button';
    remove.dataset.action = 'delete-hotspot';
    remove.onclick = () => this.removeHotspot(id);
    return [h('h2', id), this.panel(spot, `hotspot/${id}`), this.showSection(spot), this.mediaSection(spot), remove];
  }

  // --- "show me" ---

  showSection(spot) {
    const section = h('section', '', 'show');
    section.appendChild(h('h3', word('showMe')));
    const show = childElements(spot()).find((e) => e.localName === 'show');
    const described = show ? [...show.attributes].map((a) => `${a.name} ${a.value}`).join(' · ') : word('showNone');
    section.appendChild(h('p', described, 'show-now'));
    const buttons = section.appendChild(h('div', '', 'row'));
    const button = (text, name, onclick) => {
      const b = buttons.appendChild(h('button', text));
      Object.assign(b, { type: 'button', onclick });
      b.dataset.action = name;
      return b;
    };
    if (show) button(word('showTry'), 'show-try', () => this.tryShow(this.app.draft.model.hotspot.get(spot().getAttribute('id')).show));
    button(word('showUse'), 'show-use', () => this.useView(spot));
    const current = () => childElements(spot()).find((e) => e.localName === 'show'); // found again: typing may have changed the DOM
    if (show) button(word('showRemove'), 'show-remove', () => this.draft.remove(current(), 'show me'));
    return section;
  }

  tryShow(show) {
    const { viewer } = this.app;
    viewer.setBand(viewer.face?.bands.includes(show.band) ? show.band : null);
    if (show.layer && viewer.face?.maps.includes(show.layer)) viewer.setMap(show.layer);
    if (show.mode && drawsMode(viewer, show.mode)) viewer.setMode(show.mode, show.params);
    showMe(this.app.viewer, show, reducedMotion());
    this.tools();
  }

  /** The hotspot's <show>: the light, zoom, centre (and turn and mode) of the viewer now. */
  useView(spot) {
    const { viewer } = this.app;
    const { zoom, center, rotation } = viewer.view;
    const mode = viewer.mode;
    const params = Object.entries(viewer.params[mode] ?? {}).filter(([k, v]) => v !== MODES[mode].params[k]);
    const attributes = {
      light: showLight(viewer.light).map((v) => fixed(v, 3)).join(' '), zoom: fixed(zoom, 2),
      center: center.map((v) => fixed(v, 0)).join(' '), rotation: Math.round(rotation * 10) ? fixed(rotation, 1) : null,
      mode: mode === 'relight' ? null : mode, params: params.length ? params.map(([k, v]) => `${k}=${fixed(v, 3)}`).join(' ') : null,
      layer: mode === 'map' ? viewer.map : null, band: viewer.band,
    };
    const show = childElements(spot()).find((e) => e.localName === 'show');
    if (show) this.draft.setAttributes(show, attributes, 'show me');
    else this.draft.insert(spot(), markupOf('show', attributes), 'show', 'show me');
  }

  // --- media ---

  mediaSection(spot) {
    const section = h('section', '', 'media-list');
    section.appendChild(h('h3', word('media')));
    childElements(spot()).filter((e) => e.localName === 'media').forEach((media, i) => {
      const item = section.appendChild(h('div', '', 'media-item'));
      item.appendChild(h('p', `${media.getAttribute('type')}: ${media.getAttribute('src')}`));
      const find = () => childElements(spot()).filter((e) => e.localName === 'media')[i];
      item.appendChild(this.panel(find, `${spot().getAttribute('id')}/media/${i}`));
      const remove = item.appendChild(h('button', word('removeMedia')));
      remove.type = 'button';
      remove.onclick = () => this.draft.remove(find(), 'media');
    });
    const label = section.appendChild(h('label', `${word('addMedia')} `, 'add-media'));
    const file = label.appendChild(Object.assign(document.createElement('input'), { type: 'file', accept: 'image/*,audio/*,video/*' }));
    file.onchange = () => file.files[0] && this.addMedia(spot, file.files[0]);
    return section;
  }

  async addMedia(spot, file) {
    let src;
    try {
      ({ src } = await this.app.api.media(file));
    } catch (e) {
      return this.app.say(e.message);
    }
    const type = ['audio', 'video'].find((t) => file.type.startsWith(t)) ?? 'image';
    const lang = this.draft.defaultLanguage;
    const caption = markupOf('caption', { 'xml:lang': lang }, escapeText(file.name));
    this.draft.insert(spot(), `<media type="${type}" src="${escapeAttribute(src)}">\n  ${caption}\n</media>`, 'media', 'media');
  }

  // --- hotspots (the face editor's actions) ---

  changeRegion(id, region, label) {
    const shape = childElements(this.draft.byId('hotspot', id))[0];
    const { tag, attributes } = shapeElement(region);
    if (shape.localName === tag) this.draft.setAttributes(shape, attributes, label);
    else this.draft.replace(shape, markupOf(tag, attributes), label);
  }

  addHotspot(region) {
    const { coin, side } = this.app.route;
    const id = this.freeId(`${coin}-${side}-`);
    const lang = this.draft.defaultLanguage;
    const { tag, attributes } = shapeElement(region);
    const markup = [`<hotspot id="${id}">`, `  ${markupOf(tag, attributes)}`, `  <title xml:lang="${lang}">${id}</title>`,
      `  <story xml:lang="${lang}"><p></p></story>`, '</hotspot>'].join('\n');
    if (this.draft.insert(this.draft.face(coin, side), markup, 'hotspot', word('addHotspot'))) this.app.select(id);
  }

  removeHotspot(id) {
    const spot = this.draft.byId('hotspot', id);
    if (spot && this.draft.remove(spot, word('removeHotspot'))) this.app.select(null);
  }

  freeId(prefix) {
    const taken = new Set([...this.draft.doc.getElementsByTagName('*')].map((e) => e.getAttribute('id')).filter(Boolean));
    let n = 1;
    while (taken.has(`${prefix}${n}`)) n += 1;
    return `${prefix}${n}`;
  }

  // --- new coins and categories ---

  newCoin() {
    this.form = 'coin';
    this.sources = null; // asked for again: the curator may have put a new stack beside the XML
    this.render();
    this.app.api.sources().then(({ sources }) => {
      this.sources = sources;
      for (const select of this.sourceSelects ?? []) addSources(select, sources); // in place: the curator may be typing
    }, (e) => this.app.say(e.message));
  }

  newCategory() {
    this.form = 'category';
    this.render();
  }

  /** The form for a new coin: its id, name, category and the sources of its faces (found beside the XML). */
  coinForm() {
    const form = h('form', '', 'new-coin');
    form.appendChild(h('h2', word('newCoin')));
    const id = form.appendChild(labelled(word('id'), 'input', 'id'));
    const name = form.appendChild(labelled(word('field-name'), 'input', 'name'));
    const category = form.appendChild(labelled(word('categories'), 'select', 'category'));
    for (const c of this.draft.model.categories) category.input.appendChild(option(c.id, c.name.get(this.draft.defaultLanguage) ?? c.id));
    const sides = ['obverse', 'reverse'].map((side) => {
      const select = form.appendChild(labelled(`${word(side)}: ${word('source')}`, 'select', side));
      select.input.appendChild(option('', word('sourceNone')));
      addSources(select.input, this.sources ?? []);
      return [side, select.input];
    });
    this.sourceSelects = sides.map(([, select]) => select);
    return this.formEnd(form, () => {
      const coinId = id.input.value.trim();
      const faces = sides.filter(([, select]) => select.value);
      const problem = this.idProblem(coinId) ?? (faces.length ? null : 'a coin needs the source of at least one face');
      if (problem) return problem;
      const lang = this.draft.defaultLanguage;
      const line = (tag, text = '') => `  ${markupOf(tag, { 'xml:lang': lang }, escapeText(text)).replace(/\/>$/, `></${tag}>`)}`;
      const markup = [`<coin id="${coinId}" categories="${category.input.value}">`, line('name', name.input.value),
        line('date'), line('mint'), line('material'), '  <weight unit="g"></weight>', '  <diameter unit="mm"></diameter>',
        `  <description xml:lang="${lang}"><p></p></description>`, line('credits'),
        ...faces.flatMap(([side, select]) => {
          const [kind, ...path] = select.value.split(':');
          return [`  <face side="${side}">`, `    ${markupOf('source', { [kind]: path.join(':') })}`, '  </face>'];
        }), '</coin>'].join('\n');
      const coins = this.draft.doc.documentElement.getElementsByTagName('coins')[0];
      this.draft.insert(coins, markup, 'coin', word('newCoin'));
      this.app.go({ screen: 'coin', coin: coinId, side: faces[0][0] });
      return null;
    });
  }

  categoryForm() {
    const form = h('form', '', 'new-category');
    form.appendChild(h('h2', word('newCategory')));
    const id = form.appendChild(labelled(word('id'), 'input', 'id'));
    const name = form.appendChild(labelled(word('field-name'), 'input', 'name'));
    return this.formEnd(form, () => {
      const categoryId = id.input.value.trim();
      const problem = this.idProblem(categoryId);
      if (problem) return problem;
      const lang = this.draft.defaultLanguage;
      const markup = [`<category id="${categoryId}">`, `  <name xml:lang="${lang}">${escapeText(name.input.value)}</name>`, '</category>'].join('\n');
      const categories = this.draft.doc.documentElement.getElementsByTagName('categories')[0];
      this.draft.insert(categories, markup, 'category', word('newCategory'));
      this.app.go({ screen: 'category', category: categoryId });
      return null;
    });
  }

  /** Create and Cancel under a form; `create()` returns a problem to show, or null once done. */
  formEnd(form, create) {
    const note = form.appendChild(h('p', '', 'form-problem'));
    const row = form.appendChild(h('div', '', 'row'));
    const ok = row.appendChild(h('button', word('create')));
    ok.type = 'submit';
    const cancel = row.appendChild(h('button', word('cancel')));
    cancel.type = 'button';
    cancel.onclick = () => { this.form = null; this.render(); };
    form.onsubmit = (e) => {
      e.preventDefault();
      const was = this.form;
      this.form = null;
      const problem = create();
      if (problem) {
        this.form = was;
        note.textContent = problem;
      }
    };
    return form;
  }

  idProblem(id) {
    if (!ID.test(id)) return `"${id}" cannot be an id: start with a letter, then letters, digits, - _ or . (no spaces)`;
    if ([...this.draft.doc.getElementsByTagName('*')].some((e) => e.getAttribute('id') === id)) return `"${id}" is already an id in this collection`;
    return null;
  }

  /** The tools over the viewer: draw a hotspot, the mode the coin is shown in. */
  tools() {
    const { viewer, faceEditor, el } = this.app;
    const tools = h('div', '', 'row');
    for (const kind of ['circle', 'rect', 'polygon']) {
      const b = tools.appendChild(h('button', `+ ${word(kind)}`));
      b.type = 'button';
      b.dataset.tool = kind;
      b.setAttribute('aria-pressed', String(faceEditor.tool === kind));
      b.onclick = () => faceEditor.draw(faceEditor.tool === kind ? null : kind);
    }
    const label = tools.appendChild(h('label', `${word('mode')} `));
    const select = label.appendChild(document.createElement('select'));
    select.dataset.control = 'mode';
    for (const mode of SHOW_MODES.filter((m) => m !== 'map' && drawsMode(viewer, m))) {
      select.appendChild(Object.assign(document.createElement('option'), { value: mode, textContent: mode, selected: mode === viewer.mode }));
    }
    for (const map of viewer.face?.maps ?? []) { // a map, as <show mode="map" layer="od"> names it
      const selected = viewer.mode === 'map' && viewer.map === map;
      select.appendChild(Object.assign(document.createElement('option'), { value: `map:${map}`, textContent: `map ${map}`, selected }));
    }
    select.onchange = () => {
      const [mode, map] = select.value.split(':');
      if (map) viewer.setMap(map);
      viewer.setMode(mode);
    };
    el.tools.replaceChildren(tools, ...this.bandPicker());
    if (this.app.faceShown) el.hint.textContent = faceEditor.tool ? word('drawHint') : word('keysHint');
  }

  /** The face's spectral bands to show the coin in (none for a face without). */
  bandPicker() {
    const { viewer } = this.app;
    const bands = viewer.face?.bands ?? [];
    if (!bands.length) return [];
    const label = h('label', `${word('band')} `);
    const select = label.appendChild(document.createElement('select'));
    select.dataset.control = 'band';
    for (const band of ['', ...bands]) {
      select.appendChild(Object.assign(document.createElement('option'), { value: band, textContent: band || word('visible'), selected: band === (viewer.band ?? '') }));
    }
    select.onchange = () => {
      try {
        viewer.setBand(select.value || null);
      } catch {
        viewer.setMode('relight'); // the band lacks what the mode draws
        viewer.setBand(select.value || null);
      }
      this.tools();
    };
    return [label];
  }
}

/** A labelled one-line input that calls `change(value)` as the curator types. */
function field(labelText, value, change, name) {
  const label = h('label', `${labelText} `);
  const e = label.appendChild(Object.assign(document.createElement('input'), { value }));
  e.dataset.field = name;
  e.oninput = () => change(e.value);
  return label;
}

/** A <label> holding its text and a control (`.input`), named for the tests and the keys. */
function labelled(text, tag, name) {
  const label = h('label', `${text} `);
  label.input = label.appendChild(document.createElement(tag));
  label.input.name = name;
  return label;
}

function addSources(select, sources) {
  for (const s of sources) select.appendChild(option(`${s.kind}:${s.path}`, `${s.path} (${s.kind})`));
}

function option(value, text) {
  return Object.assign(document.createElement('option'), { value, textContent: text });
}

/** A light a <show> may hold: a grazing one (z at or below 0.01) raised to z = 0.01, the validator's z > 0 kept once rounded. */
function showLight([x, y, z]) {
  if (z > MIN_SHOW_Z) return [x, y, z];
  const k = Math.sqrt((1 - MIN_SHOW_Z ** 2) / (x * x + y * y || 1));
  return [x * k, y * k, MIN_SHOW_Z];
}

function fixed(value, digits) {
  return String(Number(value.toFixed(digits)));
}
