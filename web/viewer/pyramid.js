// The tile pyramid of a face: which level suits a zoom, where each tile lies,
// which tiles exist and which a view sees. Pure geometry over the face model.

/** Image pixels per texel of level `index` (levels coarse first, finest last). */
export function texelSize(face, index) {
  return 2 ** (face.levels[face.levels.length - 1].number - face.levels[index].number);
}

/**
 * The level whose texels are about one device pixel when one image pixel
 * covers `devicePixels` device pixels: the finest level no finer than needed.
 */
export function chooseLevel(face, devicePixels) {
  const last = face.levels.length - 1;
  if (Number.isNaN(devicePixels)) return 0; // a broken camera: the coarsest level, never an undefined one
  // Texel size 2^k covers 2^k * devicePixels px; pick k nearest to a 1 px texel.
  const k = Math.round(-Math.log2(Math.max(devicePixels, 1e-9)));
  return Math.max(0, Math.min(last, last - Math.max(0, k)));
}

// A 512 px face fits one 256 px tile a level below full resolution: as its base that level cost the kiosk
// 22 % of what it fetched (0.23 of 1.04 MB) and came before the first sharp tile; two levels below it is 0.09 MB.
const BASE_STEPS = 2;

/**
 * The level fetched first, drawn until the view's own tiles come and wherever one fails: the finest that
 * holds the whole face in one tile, and at least BASE_STEPS coarser than full resolution.
 */
export function baseLevel(face) {
  const last = face.levels.length - 1;
  return Math.max(0, Math.min(face.levels.findLastIndex((l) => l.cols === 1 && l.rows === 1), last - BASE_STEPS));
}

/** A tile's area (overlap excluded) in image pixels: [x0, y0, x1, y1]. */
export function tileRect(face, index, col, row) {
  const f = texelSize(face, index);
  const { width, height } = face.levels[index];
  const s = face.tileSize;
  return [col * s * f, row * s * f, Math.min(width, (col + 1) * s) * f, Math.min(height, (row + 1) * s) * f];
}

/** The texels a tile image holds (overlap included) in its level's pixels: [x0, y0, x1, y1]. */
export function tileBox(face, index, col, row) {
  const { width, height } = face.levels[index];
  const s = face.tileSize;
  const o = face.overlap;
  return [
    Math.max(0, col * s - o), Math.max(0, row * s - o),
    Math.min(width, (col + 1) * s + o), Math.min(height, (row + 1) * s + o),
  ];
}

/**
 * Texture coordinates [u0, v0, u1, v1] at the corners of `rect` (image pixels)
 * in the image of tile (col, row) of level `index`.
 */
export function texCoords(face, index, col, row, rect) {
  const f = texelSize(face, index);
  const [bx0, by0, bx1, by1] = tileBox(face, index, col, row);
  const u = (x) => (x / f - bx0) / (bx1 - bx0);
  const v = (y) => (y / f - by0) / (by1 - by0);
  return [u(rect[0]), v(rect[1]), u(rect[2]), v(rect[3])];
}

/** Present tiles of level `index` whose area meets the convex `polygon` (image pixels). */
export function visibleTiles(face, index, polygon) {
  const level = face.levels[index];
  const f = texelSize(face, index) * face.tileSize;
  const xs = polygon.map((p) => p[0]);
  const ys = polygon.map((p) => p[1]);
  const c0 = Math.max(0, Math.floor(Math.min(...xs) / f));
  const c1 = Math.min(level.cols - 1, Math.floor(Math.max(...xs) / f));
  const r0 = Math.max(0, Math.floor(Math.min(...ys) / f));
  const r1 = Math.min(level.rows - 1, Math.floor(Math.max(...ys) / f));
  // Non-finite input (a NaN view, a zero tile size) must not become an endless walk.
  if (![c0, c1, r0, r1].every(Number.isFinite)) return [];
  const out = [];
  for (let row = r0; row <= r1; row++) {
    for (let col = c0; col <= c1; col++) {
      if (level.present(col, row) && overlaps(rectPolygon(tileRect(face, index, col, row)), polygon)) {
        out.push({ index, col, row });
      }
    }
  }
  return out;
}

/** The tile one level coarser that holds this tile's area, or null at the top. */
export function parent({ index, col, row }) {
  return index > 0 ? { index: index - 1, col: col >> 1, row: row >> 1 } : null;
}

export function tileKey({ index, col, row }) {
  return `${index}/${col}_${row}`;
}

function rectPolygon([x0, y0, x1, y1]) {
  return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
}

/** Whether two convex polygons overlap with positive area (separating axes). */
export function overlaps(a, b) {
  for (const poly of [a, b]) {
    for (let i = 0; i < poly.length; i++) {
      const [x0, y0] = poly[i];
      const [x1, y1] = poly[(i + 1) % poly.length];
      const axis = [y0 - y1, x1 - x0];
      const project = (p) => p.map(([x, y]) => x * axis[0] + y * axis[1]);
      const pa = project(a);
      const pb = project(b);
      const eps = 1e-9 * (Math.abs(axis[0]) + Math.abs(axis[1]) + 1);
      if (Math.max(...pa) <= Math.min(...pb) + eps || Math.max(...pb) <= Math.min(...pa) + eps) return false;
    }
  }
  return true;
}
