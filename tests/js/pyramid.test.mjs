import { test } from 'node:test';
import assert from 'node:assert/strict';

import { Camera } from '../../web/viewer/camera.js';
import { relumeFace } from '../../web/viewer/face.js';
import { baseLevel, chooseLevel, overlaps, texCoords, tileBox, tileRect, visibleTiles } from '../../web/viewer/pyramid.js';
import { manifest } from './faces.mjs';

const big = relumeFace('/face/', manifest(4096, 4096));

test('the level is the one whose texels are about a device pixel', () => {
  const last = big.levels.length - 1; // 4096 px: level 12
  assert.equal(big.levels[last].number, 12);
  assert.equal(chooseLevel(big, 1), last);
  assert.equal(chooseLevel(big, 4), last); // zoomed past full resolution
  assert.equal(chooseLevel(big, 0.5), last - 1);
  assert.equal(chooseLevel(big, 1080 / 4096), last - 2); // fit in 1080 px: 0.26 px per image px
  assert.equal(chooseLevel(big, 0.75), last); // nearer 1 than 0.5 in octaves
  assert.equal(chooseLevel(big, 0.68), last - 1);
  assert.equal(chooseLevel(big, 1e-6), 0);
});

test('the base level is the finest that holds the face in one tile, two levels or more below full resolution', () => {
  assert.equal(big.levels[baseLevel(big)].number, 8); // 256 px
  const small = (size) => { const face = relumeFace('/face/', manifest(size, size)); return face.levels[baseLevel(face)]; };
  assert.deepEqual([512, 320, 256, 3].map((size) => small(size).width), [128, 80, 64, 1]);
});

test('a fit-to-screen 1920x1080 view sees every tile of its level, a 4x corner view a quarter', () => {
  const camera = new Camera(big);
  camera.setViewport(1920, 1080);
  const index = chooseLevel(big, camera.scale());
  assert.equal(visibleTiles(big, index, camera.visiblePolygon()).length, 16); // level 10: 1024 px, 4x4
  camera.set({ zoom: 4, center: [512, 512] });
  const fine = chooseLevel(big, camera.scale());
  assert.equal(fine, big.levels.length - 1);
  const seen = visibleTiles(big, fine, camera.visiblePolygon());
  // 1080 / (4 * 1080 / 4096) = 1024 image px tall, 1820 wide, about (512, 512): x 0..1422, y 0..1024
  assert.deepEqual(new Set(seen.map((t) => t.col)), new Set([0, 1, 2, 3, 4, 5]));
  assert.deepEqual(new Set(seen.map((t) => t.row)), new Set([0, 1, 2, 3]));
});

test('a rotated view leaves out the tiles outside its corners', () => {
  const camera = new Camera(big);
  camera.setViewport(1000, 1000);
  camera.set({ zoom: 4, rotation: 45 });
  const index = chooseLevel(big, camera.scale());
  const seen = visibleTiles(big, index, camera.visiblePolygon());
  const xs = camera.visiblePolygon().map((p) => p[0]);
  const ys = camera.visiblePolygon().map((p) => p[1]);
  const size = 256;
  const boxed = [];
  for (let r = Math.floor(Math.min(...ys) / size); r <= Math.floor(Math.max(...ys) / size); r++) {
    for (let c = Math.floor(Math.min(...xs) / size); c <= Math.floor(Math.max(...xs) / size); c++) boxed.push([c, r]);
  }
  assert.ok(seen.length < boxed.length, `${seen.length} of ${boxed.length} in the bounding box`);
  for (const t of seen) {
    const [x0, y0, x1, y1] = tileRect(big, t.index, t.col, t.row);
    assert.ok(overlaps([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], camera.visiblePolygon()));
  }
});

test('absent tiles are never visible', () => {
  const masked = relumeFace('/f/', manifest(1024, 1024, 256, (n, c, r) => c === 0 && r === 0));
  const all = [[0, 0], [1024, 0], [1024, 1024], [0, 1024]];
  const seen = visibleTiles(masked, masked.levels.length - 1, all);
  assert.equal(seen.length, 15);
  assert.ok(!seen.some((t) => t.col === 0 && t.row === 0));
});

test('tile areas, boxes and texture coordinates line up with the overlap', () => {
  const face = relumeFace('/f/', manifest(600, 300));
  const last = face.levels.length - 1;
  assert.deepEqual(tileRect(face, last, 2, 1), [512, 256, 600, 300]);
  assert.deepEqual(tileBox(face, last, 1, 0), [255, 0, 513, 257]);
  const [u0, v0, u1, v1] = texCoords(face, last, 1, 0, tileRect(face, last, 1, 0));
  assert.ok(Math.abs(u0 - 1 / 258) < 1e-12 && Math.abs(u1 - 257 / 258) < 1e-12);
  assert.ok(v0 === 0 && Math.abs(v1 - 256 / 257) < 1e-12);
  // One level coarser, a texel is 2 image pixels.
  assert.deepEqual(tileRect(face, last - 1, 1, 0), [512, 0, 600, 300]);
});
