// Relight's tarzoom layout, as builder/relume/face/tarzoom.py reads it: the
// tiles of each plane image concatenated in one `plane_K.tzb` beside its JSON
// index `plane_K.tzi` (or all images interleaved in `planes.tzb`, index
// `planes.tzi`, `"mode": "interleaved"`, `stride` images per tile): tilesize,
// overlap, format, width, height, nlevels, and offsets, the byte at which each
// tile starts and, last, the end of the data. Level 0 is the coarsest; level L
// is the full size halved, rounding down, nlevels - 1 - L times; tile (L, x, y)
// is number (the tiles of the levels before) + y * columns + x; image j of tile
// i spans offsets[i * stride + j] up to the next offset. A tile of no bytes is absent.
//
// A tile's URL is the .tzb's with `#bytes=FIRST-LAST`: the loader asks for that
// range (HTTP Range; the fragment never reaches the server, and keys the tile).

import { checkTarzoom } from './checks.js';

/**
 * The tarzoom pyramids of a Relight face's plane images at `base`, or null
 * where it has no plane_0.tzi nor planes.tzi. `load(url, 'json')` fetches.
 */
export async function loadTarzoom(base, images, load) {
  const separate = await load(`${base}${images[0]}.tzi`, 'json').catch(() => null);
  if (separate) {
    const rest = await Promise.all(images.slice(1).map((name) => load(`${base}${name}.tzi`, 'json')));
    return tarzoom(base, images, [separate, ...rest], false);
  }
  const interleaved = await load(`${base}planes.tzi`, 'json').catch(() => null);
  return interleaved && tarzoom(base, images, [interleaved], true);
}

/** The layout of checked indexes: {tileSize, overlap, format, width, height, levels: [[w, h]], present(level, col, row), span(...)}. */
export function tarzoom(base, images, indexes, interleaved) {
  const names = interleaved ? ['planes'] : images;
  indexes.forEach((index, k) => checkTarzoom(index, `${names[k]}.tzi`, interleaved ? images.length : 1, indexes[0]));
  const first = indexes[0];
  const levels = Array.from({ length: first.nlevels }, (_, n) => [first.width >> (first.nlevels - 1 - n), first.height >> (first.nlevels - 1 - n)]);
  const grids = levels.map(([w, h]) => [Math.ceil(w / first.tilesize), Math.ceil(h / first.tilesize)]);
  const starts = grids.map((_, n) => grids.slice(0, n).reduce((sum, [c, r]) => sum + c * r, 0));
  const span = (image, level, col, row) => {
    const j = images.indexOf(image);
    const index = interleaved ? first : indexes[j];
    const at = (starts[level] + row * grids[level][0] + col) * (interleaved ? index.stride : 1) + (interleaved ? j : 0);
    return [index.offsets[at], index.offsets[at + 1]];
  };
  const url = (image) => `${base}${interleaved ? 'planes' : image}.tzb`;
  return {
    tileSize: first.tilesize, overlap: first.overlap, format: first.format ?? 'jpg', width: first.width, height: first.height,
    levels,
    present: (level, col, row) => { const [a, b] = span(images[0], level, col, row); return b > a; },
    tileUrl: (image, level, col, row) => { const [a, b] = span(image, level, col, row); return `${url(image)}#bytes=${a}-${b - 1}`; },
  };
}

/** {url, headers} of a tile URL: a range of a .tzb asked for with an HTTP Range header. */
export function rangeRequest(url) {
  const m = url.match(/^(.*)#bytes=(\d+)-(\d+)$/);
  return m ? { url: m[1], headers: { Range: `bytes=${m[2]}-${m[3]}` }, first: Number(m[2]), last: Number(m[3]) } : { url, headers: {} };
}
