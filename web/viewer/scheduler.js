// The scheduler: which tiles a view needs, in what order, and what to draw
// for a tile that has not arrived. Pure functions over the face model.

import { baseLevel, chooseLevel, parent, tileRect, visibleTiles } from './pyramid.js';

/**
 * The tiles a view needs, in the order to fetch them.
 *
 * polygon: the viewport in image pixels; center: the image point at its
 * middle; devicePixels: device pixels per image pixel. Returns {index (the
 * level drawn), targets (its visible present tiles), wanted (the base tile,
 * coarse and cheap, then the targets nearest the centre first)}.
 */
export function plan(face, polygon, center, devicePixels) {
  const index = chooseLevel(face, devicePixels);
  const distance = (t) => {
    const [x0, y0, x1, y1] = tileRect(face, t.index, t.col, t.row);
    return Math.hypot((x0 + x1) / 2 - center[0], (y0 + y1) / 2 - center[1]);
  };
  const targets = visibleTiles(face, index, polygon).sort((a, b) => distance(a) - distance(b));
  const base = baseLevel(face);
  const wanted = index > base ? visibleTiles(face, base, polygon).concat(targets) : targets;
  return { index, targets, wanted };
}

/**
 * What to draw for each target tile: the tile itself when `ready(tile)`, else
 * its nearest ready ancestor drawn over the target's area only (so that no
 * hole opens and nothing spills where the face has no tile); targets with
 * nothing ready are left out. Returns [{tile, rect}] coarse first.
 */
export function drawList(face, targets, ready) {
  const out = [];
  for (const target of targets) {
    let tile = target;
    while (tile && !ready(tile)) tile = parent(tile);
    if (tile) out.push({ tile, rect: tileRect(face, target.index, target.col, target.row) });
  }
  return out.sort((a, b) => a.tile.index - b.tile.index);
}
