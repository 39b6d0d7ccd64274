// The collection being edited. Its XML text is the one truth: every edit is a
// splice of that text (source.js), so that what the curator did not touch stays
// byte for byte as it was; the DOM and the kiosk's model are read from the text
// after each edit, and the screens from them. Data flows one way: an action ->
// an edit of the text -> parse -> every view redrawn.

import { readCollection } from '../kiosk/content.js';
import { History } from './history.js';
import {
  escapeAttribute, escapeText, indexOfElement, insertElement, removeElement, replaceElement, setAttributes, setContent,
  xmlChars,
} from './source.js';

export const XML_NS = 'http://www.w3.org/XML/1998/namespace';

// Where a new child goes among its siblings: the schema's sequences (collection.xsd).
const ORDER = {
  collection: ['title', 'introduction', 'settings', 'categories', 'coins'],
  settings: ['languages', 'mode', 'idle', 'featured'],
  category: ['name', 'description'],
  coin: ['name', 'date', 'mint', 'material', 'weight', 'diameter', 'description', 'credits', 'face'],
  face: ['source', 'hotspot'],
  hotspot: ['circle', 'title', 'story', 'media', 'show'],
  media: ['caption', 'transcript'],
};
const SHAPES = new Set(['circle', 'rect', 'polygon']);

export class Draft {
  /** text: the document as loaded; digest: the server's digest of the bytes it came from. */
  constructor(text, digest) {
    this.history = new History(text);
    this.savedText = text;
    this.digest = digest;
    this.listeners = new Set();
    this.read(text);
  }

  get text() {
    return this.history.text;
  }

  get dirty() {
    return this.text !== this.savedText;
  }

  /** Call `listener({origin})` after every change of the text. */
  onChange(listener) {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /** Read the DOM of `text` (parsed already as `doc`, or parsed here); the model follows when asked for. */
  read(text, doc = parse(text)) {
    if (!doc) throw new Error('not well-formed XML');
    this.doc = doc;
    this.readModel = null;
  }

  /** The kiosk's model of the draft (content.js), read on first use after each change: typing needs only the DOM. */
  get model() {
    this.readModel ??= readCollection(this.doc);
    return this.readModel;
  }

  get defaultLanguage() {
    return this.doc.documentElement.getAttribute('default-language');
  }

  /** The languages the collection offers, in its order (settings/languages). */
  get languages() {
    return (this.doc.getElementsByTagName('languages')[0]?.textContent ?? '').trim().split(/\s+/).filter(Boolean);
  }

  changed(origin, doc) {
    this.read(this.text, doc);
    for (const listener of this.listeners) listener({ origin });
  }

  /** Apply `edit(text) -> text` as one step labelled `label`; {key, origin} merge typing and name who edited. */
  apply(label, edit, { key = null, origin = null, patch = null } = {}) {
    const text = edit(this.text);
    if (text === this.text) return false;
    // A new text inside one element (`patch` puts the same nodes into the DOM) needs no parse of the whole:
    // typing stays quick in a collection of megabytes.
    const doc = patch ? this.doc : parse(text);
    if (!doc) {
      console.error(`Relume editor: an edit (${label}) would break the XML; it was not applied`);
      return false;
    }
    patch?.();
    this.history.push(text, label, { key, time: performance.now() });
    this.changed(origin, doc);
    return true;
  }

  undo() {
    if (!this.history.undoLabel) return;
    this.history.undo();
    this.changed('history');
  }

  redo() {
    if (!this.history.redoLabel) return;
    this.history.redo();
    this.changed('history');
  }

  /** The text was saved (as `text`, now on disk with `digest`). */
  saved(text, digest) {
    this.savedText = text;
    this.digest = digest;
  }

  /** Start again from the file on disk. */
  reload(text, digest) {
    const doc = parse(text);
    if (!doc) throw new Error('the file on disk is not well-formed XML now; mend it, then reload');
    readCollection(doc); // throws, before anything changes, where the editor cannot show it
    this.history.reset(text);
    this.saved(text, digest);
    this.changed('reload', doc);
  }

  // --- finding elements ---

  /** The document-order index of an element of the draft's DOM; one of an older DOM is refused, not misplaced. */
  index(element) {
    if (element?.ownerDocument !== this.doc) throw new Error('an element of an earlier state of the draft');
    return indexOfElement(element);
  }

  /** The element of `tag` with this id, or null. */
  byId(tag, id) {
    return [...this.doc.getElementsByTagName(tag)].find((e) => e.getAttribute('id') === id) ?? null;
  }

  /** The <face> of a coin's side, or null. */
  face(coin, side) {
    return childElements(this.byId('coin', coin)).find((f) => f.localName === 'face' && f.getAttribute('side') === side) ?? null;
  }

  /** The child of `parent` named `tag` in `lang`, or null. */
  translation(parent, tag, lang) {
    return childElements(parent).find((e) => e.localName === tag && langOf(e) === lang) ?? null;
  }

  // --- edits ---

  setAttributes(element, changes, label, options) {
    const index = this.index(element);
    return this.apply(label, (text) => setAttributes(text, index, changes), options);
  }

  setContent(element, markup, label, options) {
    const index = this.index(element);
    return this.apply(label, (text) => setContent(text, index, markup), options);
  }

  /**
   * Set the plain text of `tag` in `lang` under `parent`: the element is added
   * where it is missing and removed when a translation is emptied (the default
   * language's stays, empty: validation says what is missing).
   */
  setText(parent, tag, lang, typed, options) {
    const value = xmlChars(typed);
    return this.setChild(parent, tag, lang, escapeText(value), value.trim() === '', options, (e) => [e.ownerDocument.createTextNode(value)]);
  }

  /** Set a prose field's markup (its <p> paragraphs); an error message where the markup is not well-formed, else null. */
  setProse(parent, tag, lang, markup, options) {
    const problem = markupProblem(markup);
    if (problem) return problem;
    const nodes = (e) => [...parse(`<prose>${markup}</prose>`).documentElement.childNodes].map((n) => e.ownerDocument.importNode(n, true));
    this.setChild(parent, tag, lang, markup, markup.trim() === '', options, nodes);
    return null;
  }

  /** Set the content of `tag` in `lang`; `nodes(element)`: the same content as DOM nodes, for the patch. */
  setChild(parent, tag, lang, content, empty, options, nodes) {
    const existing = this.translation(parent, tag, lang);
    const label = `${tag} (${lang})`;
    const isDefault = lang === this.defaultLanguage;
    if (existing && empty && !isDefault) return this.remove(existing, label, options);
    if (existing) {
      const patch = () => existing.replaceChildren(...nodes(existing));
      return this.apply(label, (text) => setContent(text, this.index(existing), content), { ...options, patch });
    }
    if (empty) return false;
    return this.insert(parent, `<${tag} xml:lang="${escapeAttribute(lang)}">${content}</${tag}>`, tag, label, options);
  }

  /** Insert `markup` (an element named `tag`) under `parent` where the schema puts it (after its kind's last one). */
  insert(parent, markup, tag, label, options) {
    const position = insertPosition(parent, tag);
    const index = this.index(parent);
    return this.apply(label, (text) => insertElement(text, index, position, markup), options);
  }

  replace(element, markup, label, options) {
    const index = this.index(element);
    return this.apply(label, (text) => replaceElement(text, index, markup), options);
  }

  remove(element, label, options) {
    const index = this.index(element);
    return this.apply(label, (text) => removeElement(text, index), options);
  }
}

/** The DOM of an XML text, or null where it is not well-formed. */
function parse(text) {
  const doc = new DOMParser().parseFromString(text, 'application/xml');
  return doc.getElementsByTagName('parsererror').length ? null : doc;
}

/** The element children of `parent`. */
export function childElements(parent) {
  return parent ? [...parent.childNodes].filter((n) => n.nodeType === 1) : [];
}

export function langOf(element) {
  return element.getAttributeNS(XML_NS, 'lang') || element.getAttribute('xml:lang');
}

/** An element's markup: `<tag a="v" ...>` with escaped values, self-closed when it has no content. */
export function markupOf(tag, attributes, content = '') {
  const attrs = Object.entries(attributes).filter(([, v]) => v !== null && v !== undefined)
    .map(([k, v]) => ` ${k}="${escapeAttribute(String(v))}"`).join('');
  return content ? `<${tag}${attrs}>${content}</${tag}>` : `<${tag}${attrs}/>`;
}

/** An error message where a prose field's markup is not well-formed XML, else null. */
export function markupProblem(markup) {
  const doc = new DOMParser().parseFromString(`<prose>${markup}</prose>`, 'application/xml');
  const error = doc.querySelector('parsererror');
  return error ? error.textContent.split('\n').find((l) => l.trim()) ?? 'not well-formed' : null;
}

function insertPosition(parent, tag) {
  const order = ORDER[parent.localName] ?? [];
  const rank = (name) => order.indexOf(SHAPES.has(name) ? 'circle' : name);
  const children = childElements(parent);
  let position = 0;
  children.forEach((c, i) => { if (rank(c.localName) <= rank(tag)) position = i + 1; });
  return position;
}
