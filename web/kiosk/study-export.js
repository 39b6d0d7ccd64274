// The study view exported as a PNG: the coin as drawn (the viewer's canvas),
// the marks over it (the study's SVG, drawn as an image: one drawing for the
// screen and the file), and under it a caption of what it shows, with the
// map's colour scale when a map is drawn.

import { cssStops } from '../viewer/false-colour.js';

const LINE_PX = 20; // css px per caption line
const PAD = 12;

/**
 * A PNG Blob of `viewer`'s view with the `marks` SVG over it and `lines` of caption under it;
 * `legend`: {low, high} texts of the map's scale ends, or null.
 */
export async function exportView(viewer, marks, lines, legend = null) {
  const shot = await createImageBitmap(await viewer.snapshot());
  const dpr = shot.width / viewer.camera.viewport.width;
  const strip = (PAD * 2 + LINE_PX * (lines.length + (legend ? 1 : 0))) * dpr;
  const canvas = new OffscreenCanvas(shot.width, shot.height + Math.round(strip));
  const g = canvas.getContext('2d');
  g.fillStyle = '#111';
  g.fillRect(0, 0, canvas.width, canvas.height);
  g.drawImage(shot, 0, 0);
  g.drawImage(await svgImage(marks), 0, 0, shot.width, shot.height);
  g.scale(dpr, dpr);
  g.font = '14px system-ui, sans-serif';
  g.fillStyle = '#eee';
  let y = shot.height / dpr + PAD + 14;
  for (const line of lines) {
    g.fillText(line, PAD, y);
    y += LINE_PX;
  }
  if (legend) drawLegend(g, legend, y - 12);
  return canvas.convertToBlob({ type: 'image/png' });
}

/** Offer `blob` as a download named `name`. */
export function download(blob, name) {
  const a = Object.assign(document.createElement('a'), { href: URL.createObjectURL(blob), download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 60000);
}

async function svgImage(svg) {
  const copy = svg.cloneNode(true);
  copy.querySelector('.centre-mark')?.remove(); // the keyboard's aim, not part of the view
  copy.setAttribute('xmlns', 'http://www.w3.org/2000/svg');
  const url = URL.createObjectURL(new Blob([new XMLSerializer().serializeToString(copy)], { type: 'image/svg+xml' }));
  try {
    const image = new Image();
    image.src = url;
    await image.decode();
    return image;
  } finally {
    URL.revokeObjectURL(url);
  }
}

function drawLegend(g, { low, high }, top) {
  const width = 200;
  const bar = g.createLinearGradient(PAD, 0, PAD + width, 0);
  for (const [colour, at] of cssStops()) bar.addColorStop(at, colour);
  g.fillStyle = bar;
  g.fillRect(PAD + g.measureText(low).width + 8, top, width, 10);
  g.fillStyle = '#eee';
  g.fillText(low, PAD, top + 10);
  g.fillText(high, PAD + g.measureText(low).width + width + 16, top + 10);
}
