// The website's panel for scholars, under a coin's details: every mode the
// face can be drawn in, each of its parameters as a slider, and the face's
// spectral bands. The choice rides in the route (mode=...&params=key:value,...
// &band=...), so a link reopens it.
// The kiosk shows only its named enhancements (coin-screen.js), never this.

import { MODES } from '../viewer/modes.js';
import { h } from './dom.js';
import { formatNumber, say } from './strings.js';

const STEPS = 1000; // a slider's steps across its range

export class StudyPanel {
  /** app: the App; choose(mode, params): show the face so (the coin screen's setMode); band(name or null): draw that band. */
  constructor(app, choose, band) {
    this.app = app;
    this.choose = choose;
    this.band = band;
    this.element = h('details', '', 'study');
  }

  /** The panel for the face on screen, drawn in `mode` (among `modes`, those it can be drawn in). */
  render(mode, modes) {
    const { app } = this;
    const summary = h('summary', say(app.lang, 'study'));
    const select = h('select');
    select.setAttribute('aria-label', say(app.lang, 'studyMode'));
    for (const m of modes) {
      const option = h('option', say(app.lang, `mode-${m}`));
      option.value = m;
      option.selected = m === mode;
      select.appendChild(option);
    }
    select.onchange = () => {
      this.choose(select.value);
      app.rememberLightAndView();
    };
    const sliders = Object.entries(app.viewer.params[mode]).map(([key, value]) => this.slider(mode, key, value));
    this.element.replaceChildren(summary, select, ...sliders, ...this.bands());
    return this.element;
  }

  /** A picker of the face's spectral bands, with visible light first; none for a face without bands. */
  bands() {
    const { app } = this;
    const names = app.viewer.face?.bands ?? [];
    if (!names.length) return [];
    const select = h('select', '', 'bands');
    select.setAttribute('aria-label', say(app.lang, 'studyBand'));
    for (const name of ['', ...names]) {
      const option = h('option', name ? name.toUpperCase() : say(app.lang, 'bandVisible'));
      option.value = name;
      option.selected = name === (app.viewer.band ?? '');
      select.appendChild(option);
    }
    select.onchange = () => {
      this.band(select.value || null);
      app.rememberLightAndView();
    };
    const label = h('label', '', 'param');
    label.append(h('span', say(app.lang, 'studyBand')), select);
    return [label];
  }

  slider(mode, key, value) {
    const { app } = this;
    const [lo, hi] = MODES[mode].ranges[key];
    const input = Object.assign(h('input'), { type: 'range', min: lo, max: hi, step: (hi - lo) / STEPS, value });
    input.dataset.param = key;
    const output = h('output', formatNumber(value, app.lang));
    input.oninput = () => {
      // the viewer alone: rebuilding the panel would end the drag
      app.viewer.setMode(mode, { ...app.viewer.params[mode], [key]: Number(input.value) });
      output.textContent = formatNumber(Number(input.value), app.lang);
      app.rememberLightAndView();
    };
    const label = h('label', '', 'param');
    label.append(h('span', key), input, output);
    return label;
  }
}
