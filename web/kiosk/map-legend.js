// An analysis map's colour scale: its name, its ends in the map's own units
// (viewer.mapRange) and the false-colour gradient between them. The kiosk's
// stage shows it while a curator's show draws a map; the website's study
// panel shows it under its map picker.

import { gradient } from '../viewer/false-colour.js';
import { h } from './dom.js';
import { bandName, say } from './strings.js';

/** A number as `lang` writes it, to three significant digits. */
export function shortNumber(value, lang) {
  return new Intl.NumberFormat(lang, { maximumSignificantDigits: 3 }).format(value);
}

/** The legend of the map `viewer` draws, in `lang`; `titled`: with the map's name above it, and its band's. */
export function mapLegend(viewer, lang, titled = false) {
  const [low, high] = viewer.mapRange();
  const bar = h('div', '', 'legend-bar');
  bar.style.background = gradient();
  const legend = h('div', '', 'legend');
  const band = viewer.band ? ` (${bandName(viewer.band, lang)})` : ''; // an infrared map's colours are not the visible one's
  if (titled) legend.append(h('strong', `${say(lang, `map-${viewer.map}`)}${band}`));
  legend.append(h('span', shortNumber(low, lang), 'legend-low'), bar, h('span', shortNumber(high, lang), 'legend-high'),
    h('small', say(lang, `unit-${viewer.map.split('-')[0]}`)));
  return legend;
}
