import { test } from 'node:test';
import assert from 'node:assert/strict';

import { Camera } from '../../web/viewer/camera.js';
import { relumeFace } from '../../web/viewer/face.js';
import { tileKey } from '../../web/viewer/pyramid.js';
import { drawList, plan } from '../../web/viewer/scheduler.js';
import { manifest } from './faces.mjs';

const face = relumeFace('/f/', manifest(2048, 2048, 256, (n, c, r) => n === 11 && c === 7 && r === 7));

function view(zoom, center) {
  const camera = new Camera(face);
  camera.setViewport(1024, 1024);
  camera.set({ zoom, center });
  return plan(face, camera.visiblePolygon(), camera.view.center, camera.scale());
}

test('the base tile comes first, then the view level nearest the centre first', () => {
  const { index, wanted, targets } = view(2, [1024, 1024]);
  assert.equal(face.levels[index].number, 11);
  assert.deepEqual(wanted[0], { index: 8, col: 0, row: 0 });
  assert.equal(wanted.length, 1 + targets.length);
  const centre = targets.slice(0, 4).map((t) => `${t.col},${t.row}`).sort();
  assert.deepEqual(centre, ['3,3', '3,4', '4,3', '4,4']);
  const d = targets.map((t) => Math.hypot((t.col + 0.5) * 256 - 1024, (t.row + 0.5) * 256 - 1024));
  assert.deepEqual(d, [...d].sort((a, b) => a - b));
});

test('absent tiles are not wanted', () => {
  const { wanted } = view(1, [1024, 1024]);
  assert.equal(wanted.length, 1 + 16); // level 10, 4x4
  const fine = view(8, [1900, 1900]).wanted;
  assert.ok(!fine.some((t) => t.index === 11 && t.col === 7 && t.row === 7));
});

test('a missing tile is drawn from its nearest loaded ancestor, over its own area only', () => {
  const { targets } = view(2, [1024, 1024]);
  const loaded = new Set([tileKey({ index: 8, col: 0, row: 0 }), tileKey(targets[0]), tileKey({ index: 10, col: 2, row: 2 })]);
  const list = drawList(face, targets, (t) => loaded.has(tileKey(t)));
  assert.equal(list.length, targets.length);
  const own = list.find((d) => d.tile.index === 11);
  assert.deepEqual(own.tile, targets[0]);
  const t55 = targets.find((t) => t.col === 5 && t.row === 5); // its level-10 parent (2, 2) is loaded
  const drawn = list.find((d) => d.rect[0] === 5 * 256 && d.rect[1] === 5 * 256);
  assert.deepEqual(drawn.tile, { index: 10, col: 2, row: 2 });
  assert.deepEqual(drawn.rect, [1280, 1280, 1536, 1536]);
  assert.ok(t55);
  assert.deepEqual(list.map((d) => d.tile.index), [...list.map((d) => d.tile.index)].sort((a, b) => a - b));
  assert.deepEqual(drawList(face, targets, () => false), []);
});
