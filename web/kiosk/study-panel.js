// The website's study view, a panel under a coin's details: every mode the
// face can be drawn in with each of its parameters as a slider, its analysis
// maps in false colour with their scale, its spectral bands, a probe that
// plots how a point (and a second, to compare) reflects light, a ruler and a
// scale bar in millimetres, false-colour composites of its bands, and an export
// of the view as a PNG with a caption. All of it rides in the route (mode,
// params, band, map, probe, ruler, composite), so a link reopens it. The kiosk
// shows only its named enhancements (coin-screen.js).

import { defaultComposite, drawsComposite } from '../viewer/composite.js';
import { MODES } from '../viewer/modes.js';
import { probeProfile } from '../viewer/probe.js';
import { h } from './dom.js';
import { mapLegend, shortNumber } from './map-legend.js';
import { formatLength, pixelSize } from './measure.js';
import { plotProfiles, profileLuminance, profileStats } from './profile-plot.js';
import { exportView, download } from './study-export.js';
import { StudyMarks } from './study-marks.js';
import { bandName, formatNumber, say } from './strings.js';

const STEPS = 1000; // a slider's steps across its range
const COMPOSITE = '+composite'; // the band picker's value for a false-colour composite (no band is named so)
export const PROBE_RADIUS = 2; // px: a probe averages a small disc, as relume profile --radius 2

export class StudyPanel {
  /** app: the App; choose(mode, params): show the face so (the coin screen's setMode); band(name or null): draw that band. */
  constructor(app, choose, band) {
    this.app = app;
    this.choose = choose;
    this.band = band;
    this.element = h('details', '', 'study');
    this.marks = new StudyMarks(app.viewer, () => this.marksMoved());
    this.plot = h('div', '', 'probe-plot');
    this.probed = 0; // counts probes, so that a late answer never replaces a newer one
  }

  /** A face opened (or a link came): its marks and map from the route, measured by the face's pixel size. */
  open(route) {
    const { viewer } = this.app;
    if (viewer.face.maps.includes(route.map)) {
      try { viewer.setMap(route.map); } catch { /* the band has no such map: the face's first */ }
    }
    viewer.setComposite(drawsComposite(viewer.face, route.composite) && viewer.face.bands.length ? route.composite : null);
    this.marks.show({ probe: route.probe ?? [], ruler: route.ruler ?? [] }, this.size(), this.app.lang);
    this.probe();
  }

  /** {map, probe, ruler, composite} to carry into a route. */
  linkState() {
    const { viewer } = this.app;
    const { probe, ruler } = this.marks.marks;
    return { map: viewer.mode === 'map' ? viewer.map : undefined, probe: probe.length ? probe : undefined,
      ruler: ruler.length ? ruler : undefined, composite: viewer.composite ?? undefined };
  }

  /** {mm, approximate} per image pixel of the face on screen, or null. */
  size() {
    const coin = this.app.model.coin.get(this.app.route.coin);
    return pixelSize(this.app.viewer.face, coin?.diameter);
  }

  /** The panel for the face on screen, drawn in `mode` (among `modes`, those it can be drawn in). */
  render(mode, modes) {
    const { app } = this;
    const summary = h('summary', say(app.lang, 'study'));
    const select = this.picker('studyMode', modes.map((m) => [m, say(app.lang, `mode-${m}`)]), mode, (value) => {
      app.viewer.setComposite(null);
      this.choose(value);
      app.rememberLightAndView();
    });
    const sliders = Object.entries(app.viewer.params[mode]).map(([key, value]) => this.slider(mode, key, value));
    const maps = mode === 'map' && !app.viewer.composite ? [this.maps(), this.legend()] : [];
    this.element.replaceChildren(summary, select, ...maps, ...sliders, ...this.bands(), this.tools(), this.plot);
    this.modes = modes;
    this.marks.lang = app.lang;
    return this.element;
  }

  /** A labelled select of [value, text] options; `pick(value)` on a change. */
  picker(label, options, selected, pick) {
    const select = h('select');
    select.setAttribute('aria-label', say(this.app.lang, label));
    for (const [value, text] of options) {
      const option = h('option', text);
      option.value = value;
      option.selected = value === selected;
      select.appendChild(option);
    }
    select.onchange = () => pick(select.value);
    return select;
  }

  /** The map picker: the face's analysis maps by name. */
  maps() {
    const { app } = this;
    const { viewer } = app;
    const select = this.picker('studyMap', viewer.face.maps.map((m) => [m, `${say(app.lang, `map-${m}`)} (${m})`]), viewer.map, (value) => {
      viewer.setMap(value);
      this.choose('map', viewer.params.map);
      app.rememberLightAndView();
    });
    select.classList.add('maps');
    return labelled(say(app.lang, 'studyMap'), select);
  }

  /** The map's colour scale, its ends in the map's own units. */
  legend() {
    return mapLegend(this.app.viewer, this.app.lang);
  }

  number(value) {
    return shortNumber(value, this.app.lang);
  }

  /**
   * A picker of the face's spectral bands, with visible light first and a false-colour composite last,
   * whose three sources (red, green, blue) are picked below it; none for a face without bands.
   */
  bands() {
    const { app } = this;
    const { viewer } = app;
    const names = viewer.face?.bands ?? [];
    if (!names.length) return [];
    const options = ['', ...names].map((name) => [name, bandName(name, app.lang)]);
    options.push([COMPOSITE, say(app.lang, 'composite')]);
    const select = this.picker('studyBand', options, viewer.composite ? COMPOSITE : viewer.band ?? '', (value) => {
      if (value === COMPOSITE) viewer.setMode('relight'); // a composite relights its sources: no mode's sliders apply
      viewer.setComposite(value === COMPOSITE ? defaultComposite(names) : null);
      this.band(value === COMPOSITE ? null : value || null); // the coin screen draws the panel again
      this.probe();
      app.rememberLightAndView();
    });
    select.classList.add('bands');
    const channels = viewer.composite ? ['red', 'green', 'blue'].map((channel, k) => this.channel(channel, k, names)) : [];
    return [labelled(say(app.lang, 'studyBand'), select), ...channels];
  }

  /** The picker of the composite's `channel` (its k-th source): a band, or the visible light's luminance or a channel. */
  channel(channel, k, bands) {
    const { app } = this;
    const { viewer } = app;
    const options = [...bands.map((b) => [b, bandName(b, app.lang)]), ...['visible', 'red', 'green', 'blue'].map((s) => [s, say(app.lang, `source-${s}`)])];
    const select = this.picker(`channel-${channel}`, options, viewer.composite[k], (value) => {
      viewer.setComposite(viewer.composite.map((s, i) => (i === k ? value : s)));
      app.rememberLightAndView();
    });
    select.dataset.channel = channel;
    return labelled(say(app.lang, `channel-${channel}`), select);
  }

  /** The probe and ruler switches, what they have measured, and the export. */
  tools() {
    const { app } = this;
    const box = h('div', '', 'study-tools');
    const size = this.size();
    for (const tool of ['probe', 'measure']) {
      const b = h('button', say(app.lang, tool));
      b.type = 'button';
      b.dataset.tool = tool;
      b.disabled = tool === 'measure' && !size;
      b.setAttribute('aria-pressed', String(this.marks.tool === tool));
      b.onclick = () => {
        this.marks.setTool(this.marks.tool === tool ? null : tool);
        this.render(app.viewer.mode, this.modes);
      };
      box.append(b);
    }
    const save = h('button', say(app.lang, 'exportPng'));
    save.type = 'button';
    save.dataset.tool = 'export';
    save.onclick = () => this.export();
    box.append(save);
    const hint = this.marks.tool ? say(app.lang, `${this.marks.tool}Hint`) : '';
    const length = this.marks.rulerLength();
    const scale = size ? `1 px = ${formatLength(size.mm, app.lang, size.approximate)}` : say(app.lang, 'noScale');
    box.append(h('p', hint, 'tool-hint'), h('p', length === null ? '' : `${say(app.lang, 'length')}: ${this.marks.label(length)}`, 'ruler-length'),
      h('p', scale, 'pixel-size'));
    return box;
  }

  marksMoved() {
    this.probe();
    const length = this.element.querySelector('.ruler-length');
    const mm = this.marks.rulerLength();
    if (length) length.textContent = mm === null ? '' : `${say(this.app.lang, 'length')}: ${this.marks.label(mm)}`;
    this.app.rememberLightAndView();
  }

  /** Plot the probe's points (none: no plot) by the relightable layer drawn (a band's, for a band). */
  async probe() {
    const { viewer } = this.app;
    const points = this.marks.marks.probe;
    const ticket = ++this.probed;
    if (!points.length || !viewer.face) {
      this.plot.replaceChildren();
      return;
    }
    const face = viewer.face;
    const layer = viewer.layersOf('relight')[0];
    const profiles = await Promise.all(points.map((p) => probeProfile(face, layer, p, PROBE_RADIUS).catch((error) => {
      console.warn(`probe at ${p.join(', ')}: ${error.message}`);
      return { error };
    })));
    if (ticket !== this.probed || face !== viewer.face) return;
    this.plot.replaceChildren(...this.plotted(points, profiles));
    this.plot.scrollIntoView({ block: 'nearest' }); // the panel may end below the fold: the scholar sees the result come
  }

  plotted(points, profiles) {
    const { lang } = this.app;
    const names = points.map((p, k) => `${'AB'[k]} (${p.map((v) => formatNumber(Math.round(v), lang)).join(', ')})`);
    const failed = profiles.findIndex((p) => p?.error);
    if (failed >= 0) return [h('p', `${names[failed]}: ${say(lang, 'probeFailed')}`, 'probe-none probe-failed')];
    if (profiles.some((p) => !p)) return [h('p', say(lang, 'probeBackground'), 'probe-none')];
    const shown = profiles.map((p) => profileLuminance(p.values));
    const rows = shown.map((s, k) => {
      const { peak, mean } = profileStats(s);
      const row = h('p', `${names[k]}: ${say(lang, 'peakMean')} ${this.number(peak / mean)}`, 'probe-stat');
      row.dataset.peakMean = String(peak / mean);
      return row;
    });
    const plot = plotProfiles(shown, names.map((n) => n.split(' ')[0]), (v) => this.number(v));
    return [plot, h('p', say(lang, 'profileAxes'), 'probe-axes'), ...rows];
  }

  /** Download the view as a PNG: the coin, the marks and scale bar, and a caption of what it shows. */
  async export() {
    const { app } = this;
    const { viewer } = app;
    const coin = app.model.coin.get(app.route.coin);
    const light = viewer.light.map((v) => v.toFixed(2)).join(', ');
    const what = viewer.composite ? [this.compositeCaption()] : [say(app.lang, `mode-${viewer.mode}`)];
    if (viewer.mode === 'map' && !viewer.composite) what.push(`${say(app.lang, `map-${viewer.map}`)} (${viewer.map})`);
    if (!viewer.composite) what.push(bandName(viewer.band, app.lang));
    what.push(`${say(app.lang, 'light')} (${light})`);
    const size = this.size();
    const lines = [`${app.text(coin.name)}, ${say(app.lang, app.route.side)}`, what.join(' · ')];
    if (size) lines.push(`1 px = ${formatLength(size.mm, app.lang, size.approximate)}`);
    const [low, high] = viewer.mode === 'map' ? viewer.mapRange() : [];
    const legend = viewer.mode === 'map' ? { low: this.number(low), high: this.number(high) } : null;
    const blob = await exportView(viewer, this.marks.svg, lines, legend);
    const shown = viewer.composite ? `composite-${viewer.composite.join('-')}` : viewer.mode === 'map' ? viewer.map : viewer.mode;
    download(blob, `${coin.id}-${app.route.side}-${shown}.png`);
  }

  /** 'False-colour composite: R IR, G visible red, B visible green'. */
  compositeCaption() {
    const { app } = this;
    const name = (s) => (app.viewer.face.bands.includes(s) ? bandName(s, app.lang) : say(app.lang, `source-${s}`));
    return `${say(app.lang, 'composite')}: ${app.viewer.composite.map((s, k) => `${'RGB'[k]} ${name(s)}`).join(', ')}`;
  }

  destroy() {
    this.probed += 1; // a probe on its way draws nothing
    this.marks.destroy();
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
      if (mode === 'map') this.element.querySelector('.legend').replaceWith(this.legend());
      app.rememberLightAndView();
    };
    const label = h('label', '', 'param');
    label.append(h('span', key), input, output);
    return label;
  }
}

function labelled(text, control) {
  const label = h('label', '', 'param');
  label.append(h('span', text), control);
  return label;
}
