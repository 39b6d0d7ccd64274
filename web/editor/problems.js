// Validation as the curator types: the draft checked by `relume validate`'s
// own rules (on the server, which has the schema and the files), each problem
// with its message, its line in the file and a jump to the element; and the
// file's text, with the line of the problem shown.

import { h } from '../kiosk/dom.js';
import { elementsOf, lineOf } from './source.js';
import { word } from './words.js';

const CHECK_MS = 400; // after the last keystroke

export class Problems {
  constructor(app) {
    this.app = app;
    this.el = app.el.problems;
    this.list = h('ol', '', 'problem-list');
    this.summary = h('p', '', 'problem-summary');
    this.summary.setAttribute('role', 'status');
    this.source = h('details', '', 'source-view');
    this.source.appendChild(h('summary', word('source_view')));
    this.lines = this.source.appendChild(h('pre'));
    this.source.ontoggle = () => this.source.open && this.showSource();
    this.el.replaceChildren(this.summary, this.list, this.source);
  }

  changed() {
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.check(), CHECK_MS);
    if (this.source.open) this.showSource();
  }

  async check() {
    const text = this.app.draft.text;
    try {
      const reply = await this.app.api.check(text);
      if (text === this.app.draft.text) this.show(reply); // an answer for an older draft is dropped
    } catch (e) {
      this.summary.textContent = e.message;
    }
  }

  /** Show {problems, warnings} (of /api/check or /api/save). */
  show({ problems = [], warnings = [] }) {
    const all = [...problems.map((p) => ({ ...p, kind: 'problem' })), ...warnings.map((p) => ({ ...p, kind: 'warning' }))];
    this.summary.textContent = problems.length ? `${word('problems')}: ${problems.length}` : word('valid');
    this.el.classList.toggle('has-problems', problems.length > 0);
    this.list.replaceChildren(...all.map((p) => {
      const li = h('li', '', p.kind);
      const jump = li.appendChild(h('button', `${word('line')} ${p.line}`));
      jump.type = 'button';
      jump.onclick = () => this.jump(p.line);
      li.appendChild(h('span', ` ${p.message}`));
      return li;
    }));
  }

  /** Go to the element that a problem's line points at, and show that line of the file. */
  jump(line) {
    const { draft } = this.app;
    const spans = elementsOf(draft.text);
    let index = 0;
    spans.forEach((s, i) => { if (lineOf(draft.text, s.start) <= line) index = i; });
    const element = draft.doc.getElementsByTagName('*')[index];
    this.app.go(routeOf(element));
    this.source.open = true;
    this.showSource(line);
    requestAnimationFrame(() => focusField(this.app.el.inspector, element));
  }

  showSource(mark = this.marked) {
    this.marked = mark;
    const lines = this.app.draft.text.split('\n');
    this.lines.replaceChildren(...lines.map((text, i) => {
      const row = h('span', `${String(i + 1).padStart(5)}  ${text.replace(/\r$/, '')}`, i + 1 === mark ? 'marked' : '');
      row.dataset.line = i + 1;
      return row;
    }));
    const marked = this.lines.querySelector('.marked');
    if (marked) this.lines.scrollTop = marked.offsetTop - this.lines.offsetTop - this.lines.clientHeight / 2; // the list stays in view
  }
}

/** The editor's route for an element: its hotspot, its coin's face, its category, or the collection. */
export function routeOf(element) {
  for (let e = element; e && e.nodeType === 1; e = e.parentNode) {
    if (e.localName === 'hotspot') {
      const face = e.parentNode;
      return { screen: 'hotspot', coin: face.parentNode.getAttribute('id'), side: face.getAttribute('side'), hotspot: e.getAttribute('id') };
    }
    if (e.localName === 'face') return { screen: 'coin', coin: e.parentNode.getAttribute('id'), side: e.getAttribute('side') };
    if (e.localName === 'coin') {
      const face = [...e.children].find((c) => c.localName === 'face');
      return { screen: 'coin', coin: e.getAttribute('id'), side: face?.getAttribute('side') ?? 'obverse' };
    }
    if (e.localName === 'category') return { screen: 'category', category: e.getAttribute('id') };
  }
  return { screen: 'home' };
}

/** Focus the field of `element`, or of the nearest element above it that has one (a problem inside a <p>, say). */
function focusField(panel, element) {
  for (let e = element; e && e.nodeType === 1; e = e.parentNode) {
    const lang = e.getAttribute('xml:lang');
    const input = panel.querySelector(`[data-field="${e.localName}"]${lang ? `[data-lang="${lang}"]` : ''}`);
    if (input) return input.focus();
  }
}
