// Hotspot regions as the editor changes them: moved, resized by a handle,
// drawn, polygon points added and removed; all in full-resolution image
// pixels (the schema's), whole pixels, kept inside the face. Pure: the face
// editor (face-editor.js) turns pointer and key events into these calls.
//
// A region is the kiosk's (content.js): {kind: 'circle', x, y, r},
// {kind: 'rect', x, y, width, height} or {kind: 'polygon', points: [[x, y], ...]}.

const MIN_SIZE = 2; // px: a region smaller than this cannot be picked up again

/** `region` moved by [dx, dy] image px, as far as the face ({width, height}) allows. */
export function moved(region, [dx, dy], face) {
  const box = bounds(region);
  const x = clamp(dx, -box.x0, face.width - box.x1);
  const y = clamp(dy, -box.y0, face.height - box.y1);
  if (region.kind === 'polygon') return rounded({ ...region, points: region.points.map(([px, py]) => [px + x, py + y]) });
  return rounded({ ...region, x: region.x + x, y: region.y + y });
}

/** The handles of a region: [{name, at: [x, y]}] (a circle's radius, a rectangle's corners, a polygon's points). */
export function handles(region) {
  if (region.kind === 'circle') return [{ name: 'radius', at: [region.x + region.r, region.y] }];
  if (region.kind === 'rect') {
    const { x, y, width: w, height: h } = region;
    return [['nw', x, y], ['ne', x + w, y], ['se', x + w, y + h], ['sw', x, y + h]].map(([name, hx, hy]) => ({ name, at: [hx, hy] }));
  }
  return region.points.map((at, i) => ({ name: `point-${i}`, at }));
}

/** `region` with handle `name` dragged to image point `to` (inside the face). */
export function dragged(region, name, to, face) {
  const [tx, ty] = [clamp(to[0], 0, face.width), clamp(to[1], 0, face.height)];
  if (region.kind === 'circle') {
    const most = Math.min(region.x, region.y, face.width - region.x, face.height - region.y);
    return rounded({ ...region, r: clamp(Math.hypot(tx - region.x, ty - region.y), MIN_SIZE, Math.max(MIN_SIZE, most)) });
  }
  if (region.kind === 'rect') {
    // The opposite corner stays where it is.
    const fixed = handles(region).find((h) => h.name === OPPOSITE[name]).at;
    return rectBetween(fixed, [tx, ty]);
  }
  const i = pointIndex(name);
  return rounded({ ...region, points: region.points.map((p, k) => (k === i ? [tx, ty] : p)) });
}

/** `region` grown (or shrunk, for negative `by`) by `by` image px from its handle `name`, or as a whole. */
export function resized(region, by, face, name = null) {
  if (region.kind === 'circle') return dragged(region, 'radius', [region.x + region.r + by, region.y], face);
  if (region.kind === 'rect') {
    const corner = name ?? 'se';
    const at = handles(region).find((h) => h.name === corner).at;
    const sign = { nw: [-1, -1], ne: [1, -1], se: [1, 1], sw: [-1, 1] }[corner];
    return dragged(region, corner, [at[0] + sign[0] * by, at[1] + sign[1] * by], face);
  }
  const box = bounds(region);
  const [cx, cy] = [(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2];
  const half = Math.max(box.x1 - box.x0, box.y1 - box.y0) / 2 || 1;
  const f = Math.max(MIN_SIZE / half, (half + by) / half);
  const points = region.points.map(([x, y]) => [clamp(cx + (x - cx) * f, 0, face.width), clamp(cy + (y - cy) * f, 0, face.height)]);
  return rounded({ ...region, points });
}

/** A region drawn by a drag from `from` to `to` (a circle from its centre; a rectangle corner to corner). */
export function drawn(kind, from, to, face) {
  if (kind === 'rect') return rectBetween(from, to, face);
  const [x, y] = [clamp(from[0], 0, face.width), clamp(from[1], 0, face.height)];
  return dragged({ kind: 'circle', x, y, r: MIN_SIZE }, 'radius', to, face);
}

/** A default region of `kind` about image point `at` (the keyboard's way to add one), `size` px across. */
export function placed(kind, at, size, face) {
  const s = Math.max(MIN_SIZE * 4, Math.round(size));
  const h = s / 2;
  const [x, y] = [clamp(at[0], h, face.width - h), clamp(at[1], h, face.height - h)];
  if (kind === 'circle') return rounded({ kind, x, y, r: h });
  if (kind === 'rect') return rounded({ kind, x: x - h, y: y - h, width: s, height: s });
  return rounded({ kind, points: [[x, y - h], [x + h, y + h], [x - h, y + h]] });
}

/** A polygon with a point added after point `i`, half way to the next one. */
export function withPoint(region, i) {
  const a = region.points[i];
  const b = region.points[(i + 1) % region.points.length];
  const points = [...region.points];
  points.splice(i + 1, 0, [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2]);
  return rounded({ ...region, points });
}

/** A polygon without point `i`; the same polygon where that would leave fewer than three. */
export function withoutPoint(region, i) {
  if (region.points.length <= 3) return region;
  return { ...region, points: region.points.filter((_, k) => k !== i) };
}

/** The index of the polygon edge nearest `at` (the edge from point i to i + 1), where a new point goes. */
export function nearestEdge(region, at) {
  let best = 0;
  let distance = Infinity;
  region.points.forEach((a, i) => {
    const d = segmentDistance(at, a, region.points[(i + 1) % region.points.length]);
    if (d < distance) [best, distance] = [i, d];
  });
  return best;
}

/** {tag, attributes} of a region as the schema writes it. */
export function shapeElement(region) {
  if (region.kind === 'circle') return { tag: 'circle', attributes: { x: num(region.x), y: num(region.y), r: num(region.r) } };
  if (region.kind === 'rect') {
    return { tag: 'rect', attributes: { x: num(region.x), y: num(region.y), width: num(region.width), height: num(region.height) } };
  }
  return { tag: 'polygon', attributes: { points: region.points.map(([x, y]) => `${num(x)},${num(y)}`).join(' ') } };
}

/** {x0, y0, x1, y1} of a region. */
export function bounds(region) {
  if (region.kind === 'circle') return { x0: region.x - region.r, y0: region.y - region.r, x1: region.x + region.r, y1: region.y + region.r };
  if (region.kind === 'rect') return { x0: region.x, y0: region.y, x1: region.x + region.width, y1: region.y + region.height };
  const xs = region.points.map((p) => p[0]);
  const ys = region.points.map((p) => p[1]);
  return { x0: Math.min(...xs), y0: Math.min(...ys), x1: Math.max(...xs), y1: Math.max(...ys) };
}

export function pointIndex(name) {
  return Number(name.slice('point-'.length));
}

const OPPOSITE = { nw: 'se', ne: 'sw', se: 'nw', sw: 'ne' };

function rectBetween(a, b, face = null) {
  const [ax, ay, bx, by] = face ? [clamp(a[0], 0, face.width), clamp(a[1], 0, face.height), clamp(b[0], 0, face.width), clamp(b[1], 0, face.height)] : [...a, ...b];
  const x = Math.min(ax, bx);
  const y = Math.min(ay, by);
  return rounded({ kind: 'rect', x, y, width: Math.max(MIN_SIZE, Math.abs(bx - ax)), height: Math.max(MIN_SIZE, Math.abs(by - ay)) });
}

function rounded(region) {
  if (region.kind === 'polygon') return { ...region, points: region.points.map(([x, y]) => [Math.round(x), Math.round(y)]) };
  const out = { ...region };
  for (const k of ['x', 'y', 'r', 'width', 'height']) if (k in out) out[k] = Math.round(out[k]);
  for (const k of ['r', 'width', 'height']) if (k in out) out[k] = Math.max(MIN_SIZE, out[k]);
  return out;
}

function segmentDistance([px, py], [ax, ay], [bx, by]) {
  const [dx, dy] = [bx - ax, by - ay];
  const t = clamp(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy || 1), 0, 1);
  return Math.hypot(px - ax - t * dx, py - ay - t * dy);
}

function clamp(v, lo, hi) {
  return Math.min(hi, Math.max(lo, v));
}

function num(v) {
  return String(Number(v.toFixed(2)));
}
