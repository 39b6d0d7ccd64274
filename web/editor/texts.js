// Every text of one element (the collection, a category, a coin, a hotspot, a
// media item) in every language of the collection, side by side; prose with
// a live preview drawn by the kiosk's own code (content.js renderProse), and
// the translations still missing marked as such.

import { renderProse } from '../kiosk/content.js';
import { h } from '../kiosk/dom.js';
import { languageName } from '../kiosk/strings.js';
import { childElements, langOf } from './draft.js';
import { elementsOf, indexOfElement } from './source.js';

// The texts of each element, in the schema's order: [tag, 'line' | 'prose'].
export const FIELDS = {
  collection: [['title', 'line'], ['introduction', 'prose']],
  category: [['name', 'line'], ['description', 'prose']],
  coin: [['name', 'line'], ['date', 'line'], ['mint', 'line'], ['material', 'line'], ['description', 'prose'], ['credits', 'line']],
  hotspot: [['title', 'line'], ['story', 'prose']],
  media: [['caption', 'line'], ['transcript', 'prose']],
};
// Texts the schema lets a curator leave out (in every language at once).
const OPTIONAL = new Set(['collection/introduction', 'category/description', 'media/transcript']);

export class TextsPanel {
  /** draft: the Draft; words(key): the editor's words; typed(): called after each keystroke. */
  constructor(draft, words, typed) {
    this.draft = draft;
    this.words = words;
    this.typed = typed;
    this.element = h('section', '', 'texts');
    this.find = () => null;
  }

  /** The draft changed: redrawn, or only marked when the change was typed here (the inputs stay as typed). */
  update(origin) {
    if (origin === this) this.refresh();
    else this.render();
  }

  /** Show the texts of the element `find()` returns (found again after each edit); `key` names it for merging typing. */
  show(find, key) {
    this.find = find;
    this.key = key;
    this.render();
    return this.element;
  }

  render() {
    const target = this.find();
    this.cells = [];
    if (!target) return this.element.replaceChildren();
    const { languages, defaultLanguage } = this.draft;
    const spans = elementsOf(this.draft.text);
    const table = h('table', '', 'text-table');
    const head = table.createTHead().insertRow();
    head.appendChild(h('th', ''));
    for (const lang of languages) {
      const th = h('th', `${languageName(lang)}${lang === defaultLanguage ? ` (${this.words('default')})` : ''}`);
      th.lang = lang;
      head.appendChild(th);
    }
    const body = table.createTBody();
    for (const [tag, kind] of FIELDS[target.localName] ?? []) {
      const row = body.insertRow();
      row.appendChild(h('th', this.words(`field-${tag}`), 'field'));
      for (const lang of languages) row.appendChild(this.cell(target, tag, kind, lang, spans));
    }
    this.element.replaceChildren(table);
  }

  cell(target, tag, kind, lang, spans) {
    const td = h('td');
    td.lang = lang;
    const existing = childElements(target).find((e) => e.localName === tag && langOf(e) === lang);
    const input = document.createElement(kind === 'prose' ? 'textarea' : 'input');
    input.dataset.field = tag;
    input.dataset.lang = lang;
    input.setAttribute('aria-label', `${this.words(`field-${tag}`)} (${languageName(lang)})`);
    input.value = existing ? (kind === 'prose' ? inner(this.draft.text, spans, existing) : existing.textContent) : '';
    if (kind === 'prose') input.rows = Math.min(8, Math.max(3, input.value.split('\n').length + 1));
    const note = h('p', '', 'cell-note');
    const preview = kind === 'prose' ? h('div', '', 'prose-preview story-text') : null;
    td.append(input, note);
    if (preview) td.appendChild(preview);
    const cell = { tag, kind, lang, input, note, preview, td };
    input.addEventListener('input', () => this.edit(cell));
    this.cells.push(cell);
    this.mark(cell, target);
    return td;
  }

  edit(cell) {
    const target = this.find();
    if (!target) return;
    const options = { key: `${this.key}/${cell.tag}/${cell.lang}`, origin: this };
    if (cell.kind === 'line') {
      this.draft.setText(target, cell.tag, cell.lang, cell.input.value, options);
      return this.refresh();
    }
    const problem = this.draft.setProse(target, cell.tag, cell.lang, cell.input.value, options);
    cell.input.setCustomValidity(problem ?? '');
    cell.td.classList.toggle('invalid', Boolean(problem));
    if (problem) cell.note.textContent = `${this.words('markupProblem')}: ${problem}`;
    else this.refresh();
    this.typed(); // the bar says whether what is typed is in the draft
  }

  /** After the panel's own edit: previews and marks, the inputs left as the curator is typing them. */
  refresh() {
    const target = this.find();
    if (!target) return;
    for (const cell of this.cells) if (!cell.td.classList.contains('invalid')) this.mark(cell, target);
  }

  /** The "missing" mark and the preview of one cell. */
  mark(cell, target) {
    const given = childElements(target).filter((e) => e.localName === cell.tag && e.textContent.trim());
    const existing = childElements(target).find((e) => e.localName === cell.tag && langOf(e) === cell.lang);
    const leftOut = OPTIONAL.has(`${target.localName}/${cell.tag}`) && !given.length;
    const missing = !leftOut && !given.some((e) => langOf(e) === cell.lang);
    cell.td.classList.toggle('missing', missing);
    cell.note.textContent = missing ? this.words(cell.lang === this.draft.defaultLanguage ? 'missingDefault' : 'missing') : '';
    if (cell.preview) {
      const link = () => Object.assign(document.createElement('a'), { className: 'story-link', href: '#' });
      cell.preview.replaceChildren(existing ? renderProse(existing, document, link) : '');
    }
  }
}

/** The markup between an element's tags, as written in the file. */
function inner(text, spans, element) {
  const span = spans[indexOfElement(element)];
  return text.slice(span.openEnd, span.closeStart);
}
