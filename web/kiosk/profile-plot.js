// The probe's plot: each point's appearance profile (its luminance over the
// light's lx, ly; viewer/probe.js) in the map colour scale, and with two
// points A minus B on a blue-white-red scale, as `relume profile` plots them.
// Each panel has its scale's ends written under it.

import { STOPS, cssStops, falseColour } from '../viewer/false-colour.js';
import { GRID } from '../viewer/probe.js';

const PANEL = 150; // css px a panel
const GAP = 16;
const BAR = 8;
const LUMA = [0.299, 0.587, 0.114];
const BLUE = [0.13, 0.4, 0.67];
const RED = [0.7, 0.09, 0.17];
const INK = '#bbb'; // on the website's dark panel

/** Float32Array(GRID * GRID) of a profile's luminance (NaN outside the hemisphere). */
export function profileLuminance(values) {
  const out = new Float32Array(GRID * GRID);
  for (let k = 0; k < out.length; k++) out[k] = LUMA.reduce((sum, w, c) => sum + w * values[3 * k + c], 0);
  return out;
}

/** {peak, mean} of a luminance profile over the hemisphere: how much brighter its brightest light makes it. */
export function profileStats(luminance) {
  const inside = luminance.filter(Number.isFinite);
  return { peak: Math.max(...inside), mean: inside.reduce((a, b) => a + b, 0) / inside.length };
}

/** A canvas of the panels for luminance profiles `shown` (one or two), titled `titles`; `format(n)` writes a number. */
export function plotProfiles(shown, titles, format) {
  const top = Math.max(...shown.map((s) => profileStats(s).peak), 1e-6);
  const panels = shown.map((s, k) => ({ values: s, title: titles[k], low: 0, high: top, colour: falseColour }));
  if (shown.length === 2) {
    const difference = shown[0].map((v, k) => v - shown[1][k]);
    const reach = Math.max(...difference.filter(Number.isFinite).map(Math.abs), 1e-6);
    panels.push({ values: difference, title: `${titles[0]} − ${titles[1]}`, low: -reach, high: reach, colour: diverging });
  }
  const dpr = window.devicePixelRatio || 1;
  const canvas = document.createElement('canvas');
  canvas.className = 'profile-plot';
  canvas.width = Math.round((panels.length * (PANEL + GAP) - GAP) * dpr);
  canvas.height = Math.round((PANEL + 60) * dpr);
  canvas.style.width = `${canvas.width / dpr}px`;
  const g = canvas.getContext('2d');
  g.scale(dpr, dpr);
  g.font = '13px system-ui, sans-serif';
  panels.forEach((p, k) => drawPanel(g, p, k * (PANEL + GAP), format));
  return canvas;
}

function drawPanel(g, { values, title, low, high, colour }, x0, format) {
  const image = new ImageData(GRID, GRID);
  for (let row = 0; row < GRID; row++) {
    for (let col = 0; col < GRID; col++) {
      const v = values[row * GRID + col];
      if (!Number.isFinite(v)) continue;
      const at = 4 * ((GRID - 1 - row) * GRID + col); // ly goes up
      colour((v - low) / (high - low)).forEach((c, i) => { image.data[at + i] = Math.round(c * 255); });
      image.data[at + 3] = 255;
    }
  }
  const cells = new OffscreenCanvas(GRID, GRID);
  cells.getContext('2d').putImageData(image, 0, 0);
  g.fillStyle = INK;
  g.fillText(title, x0, 13);
  g.drawImage(cells, x0, 18, PANEL, PANEL);
  g.strokeStyle = '#888';
  g.beginPath();
  g.arc(x0 + PANEL / 2, 18 + PANEL / 2, PANEL / 2, 0, 2 * Math.PI);
  g.stroke();
  const bar = g.createLinearGradient(x0, 0, x0 + PANEL, 0);
  const stops = colour === falseColour ? STOPS : [BLUE, [1, 1, 1], RED];
  for (const [css, at] of cssStops(stops)) bar.addColorStop(at, css);
  g.fillStyle = bar;
  g.fillRect(x0, PANEL + 24, PANEL, BAR);
  g.fillStyle = INK;
  g.fillText(format(low), x0, PANEL + 50);
  const end = format(high);
  g.fillText(end, x0 + PANEL - g.measureText(end).width, PANEL + 50);
}

/** Blue at 0, white at a half, red at 1. */
function diverging(t) {
  const x = Math.min(Math.max(t, 0), 1);
  const [from, to, f] = x < 0.5 ? [BLUE, [1, 1, 1], 2 * x] : [[1, 1, 1], RED, 2 * x - 1];
  return from.map((v, c) => v * (1 - f) + to[c] * f);
}
