// Appearance profiles in the browser: how one point of a face reflects light
// from every direction, by the face's own relighting rule, on the (lx, ly)
// grid of builder/relume/face/profile.py (GRID across, rows going up in ly;
// the mean of a disc's relit pixels, unclamped). The texels come from the
// full-resolution tiles, fetched and decoded here: the GPU's copies cannot be
// read back cheaply, and a probe needs a tile or two per image of the layer.

import { tileUrl } from './face.js';
import { imageUniforms, relightUniforms } from './light.js';
import { fetchImage } from './loader.js';

export const GRID = 65;

/** [{row, col, light}] of the grid's lights inside the hemisphere, as profile.py's grid_lights. */
export function gridLights(count = GRID) {
  const out = [];
  for (let row = 0; row < count; row++) {
    for (let col = 0; col < count; col++) {
      const lx = -1 + (2 * col) / (count - 1);
      const ly = -1 + (2 * row) / (count - 1);
      const z2 = 1 - lx * lx - ly * ly;
      if (z2 >= 0) out.push({ row, col, light: [lx, ly, Math.sqrt(z2)] });
    }
  }
  return out;
}

/** [x, y] full-resolution pixels within `radius` of image point [x, y], as profile.py's disc; [] outside the image. */
export function discPixels(face, [x, y], radius = 0) {
  if (!(x >= 0 && x < face.width && y >= 0 && y < face.height)) return [];
  const [cx, cy] = [Math.floor(x), Math.floor(y)];
  const out = [];
  for (let py = Math.max(0, Math.floor(y - radius)); py <= Math.min(face.height - 1, Math.floor(y + radius)); py++) {
    for (let px = Math.max(0, Math.floor(x - radius)); px <= Math.min(face.width - 1, Math.floor(x + radius)); px++) {
      if ((px - cx) ** 2 + (py - cy) ** 2 <= radius * radius) out.push([px, py]);
    }
  }
  return out;
}

/**
 * Texels of a layer at `pixels` of the full-resolution level: one Float32Array of 3 * images values
 * in 0..1 per pixel under a stored tile (an image not stored reads 0: its planes are constants).
 */
export async function layerTexels(face, layerName, pixels, signal) {
  const level = face.levels.at(-1);
  const { images, stored } = face.layers[layerName];
  const byTile = new Map();
  for (const [px, py] of pixels) {
    const [col, row] = [Math.floor(px / face.tileSize), Math.floor(py / face.tileSize)];
    if (!level.present(col, row)) continue;
    const key = `${col}_${row}`;
    if (!byTile.has(key)) byTile.set(key, { col, row, pixels: [] });
    byTile.get(key).pixels.push([px, py]);
  }
  // every image of every tile at once: a probe waits for one round trip, not one per image
  const tiles = await Promise.all([...byTile.values()].map(async ({ col, row, pixels: inTile }) => {
    const x0 = Math.max(0, col * face.tileSize - face.overlap);
    const y0 = Math.max(0, row * face.tileSize - face.overlap);
    const texels = inTile.map(() => new Float32Array(3 * images.length));
    await Promise.all(stored.map(async (j) => {
      const data = tileBytes(await fetchImage(tileUrl(face, images[j], level.number, col, row), signal));
      inTile.forEach(([px, py], k) => {
        const at = 4 * ((py - y0) * data.width + (px - x0));
        for (let c = 0; c < 3; c++) texels[k][3 * j + c] = data.data[at + c] / 255;
      });
    }));
    return texels;
  }));
  return tiles.flat();
}

/** The RGBA bytes ({data, width}) of a decoded tile, which it closes. */
function tileBytes(bitmap) {
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d', { colorSpace: 'srgb' });
  context.drawImage(bitmap, 0, 0);
  bitmap.close();
  return context.getImageData(0, 0, canvas.width, canvas.height);
}

/** [r, g, b] of one pixel's texels relit at `light` by the layer's rule (the shader's sum, LRGB's product). */
export function relitTexel(face, layer, texels, light, uniforms = relightUniforms(face, layer, light)) {
  const { matrices, bias } = uniforms;
  const out = [...bias];
  for (let j = 0; j < layer.images.length; j++) {
    for (let c = 0; c < 3; c++) {
      for (let o = 0; o < 3; o++) out[o] += matrices[9 * j + 3 * c + o] * texels[3 * j + c];
    }
  }
  if (face.colorspace !== 'lrgb' || layer.rule?.grey) return out;
  const { scale, bias: b } = imageUniforms(layer, 0);
  return out.map((v, o) => v * (texels[o] * scale[o] + b[o]));
}

/**
 * The appearance profile of image point `at` (the mean over a disc of `radius` px): {values:
 * Float32Array(GRID * GRID * 3), NaN outside the hemisphere; count: pixels averaged}, or null where
 * no tile is stored there (the background). `layerName`: the relightable layer (a band's, for a band).
 */
export async function probeProfile(face, layerName, at, radius = 0, signal = undefined) {
  const texels = await layerTexels(face, layerName, discPixels(face, at, radius), signal);
  if (!texels.length) return null;
  const layer = face.layers[layerName];
  const values = new Float32Array(GRID * GRID * 3).fill(NaN);
  for (const { row, col, light } of gridLights()) {
    const uniforms = relightUniforms(face, layer, light);
    const sum = [0, 0, 0];
    for (const t of texels) relitTexel(face, layer, t, light, uniforms).forEach((v, o) => { sum[o] += v; });
    for (let o = 0; o < 3; o++) values[3 * (row * GRID + col) + o] = sum[o] / texels.length;
  }
  return { values, count: texels.length };
}
