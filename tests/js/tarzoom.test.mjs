// Relight's tarzoom layout (web/viewer/tarzoom.js) on the shared samples: one
// .tzb per plane image (openlime-bln-sample) and all interleaved (openlime-ybln-sample).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';

import { openFace, tileUrl } from '../../web/viewer/face.js';
import { rangeRequest, tarzoom } from '../../web/viewer/tarzoom.js';

const DATA = new URL('../../../shared/data/', import.meta.url);
const skip = existsSync(new URL('openlime-bln-sample/', DATA)) && existsSync(new URL('openlime-ybln-sample/', DATA))
  ? false : 'shared test data not present';
const load = async (url, kind) => {
  const text = readFileSync(url, 'utf8');
  return kind === 'json' ? JSON.parse(text) : text;
};
const clone = (value) => JSON.parse(JSON.stringify(value));

/** The bytes a tile URL names: the range of its .tzb. */
function tileBytes(url) {
  const { url: file, headers, first, last } = rangeRequest(url);
  assert.equal(headers.Range, `bytes=${first}-${last}`);
  return readFileSync(file).subarray(first, last + 1);
}

for (const [sample, data] of [['openlime-bln-sample', 'plane_'], ['openlime-ybln-sample', 'planes.tzb']]) {
  test(`${sample}: every tile of every plane image is a whole JPEG at its range`, { skip }, async () => {
    const face = await openFace(new URL(`${sample}/`, DATA).pathname, load);
    assert.equal(face.basis, 'bln');
    assert.deepEqual(face.levels.map((l) => [l.number, l.width, l.height, l.cols, l.rows]), [[0, 256, 256, 1, 1], [1, 512, 512, 2, 2], [2, 1024, 1024, 4, 4]]);
    assert.equal(face.tileSize, 256);
    const seen = new Set();
    for (const image of face.layers.relight.images) {
      for (const l of face.levels) {
        for (let row = 0; row < l.rows; row++) {
          for (let col = 0; col < l.cols; col++) {
            assert.ok(l.present(col, row));
            const url = tileUrl(face, image, l.number, col, row);
            assert.ok(url.includes(data), url);
            const bytes = tileBytes(url);
            assert.deepEqual([bytes[0], bytes[1], bytes.at(-2), bytes.at(-1)], [0xff, 0xd8, 0xff, 0xd9], url);
            seen.add(url);
          }
        }
      }
    }
    assert.equal(seen.size, face.layers.relight.images.length * 21); // 1 + 4 + 16 tiles each, none twice
  });
}

test('a tile of no bytes is absent; a URL with no range is fetched as it is', () => {
  const index = { width: 300, height: 200, tilesize: 256, overlap: 0, nlevels: 2, format: 'jpg', offsets: [0, 10, 20, 20] };
  const layout = tarzoom('/f/', ['plane_0'], [index], false);
  assert.deepEqual(layout.levels, [[150, 100], [300, 200]]);
  assert.deepEqual([layout.present(0, 0, 0), layout.present(1, 0, 0), layout.present(1, 1, 0)], [true, true, false]);
  assert.equal(layout.tileUrl('plane_0', 1, 0, 0), '/f/plane_0.tzb#bytes=10-19');
  assert.deepEqual(rangeRequest('/f/plane_0_files/1/0_0.jpg'), { url: '/f/plane_0_files/1/0_0.jpg', headers: {} });
});

test('every field of a tarzoom index is checked, by name', () => {
  const good = { width: 300, height: 200, tilesize: 256, overlap: 0, nlevels: 2, format: 'jpg', offsets: [0, 10, 20, 20] };
  const cases = [
    [{ width: 0 }, /plane_0\.tzi: width must be a whole number from 1 to 1048576, got 0$/],
    [{ tilesize: 8 }, /plane_0\.tzi: tilesize must be a whole number from 16 to 4096, got 8$/],
    [{ overlap: -1 }, /plane_0\.tzi: overlap must be a whole number from 0 to 16, got -1$/],
    [{ nlevels: 9 }, /plane_0\.tzi: nlevels must be at most 8 levels \(each halves the size\), got 9$/],
    [{ format: 'gif' }, /plane_0\.tzi: format must be one of jpg, png, webp, got "gif"$/],
    [{ offsets: [0, 10] }, /plane_0\.tzi: offsets must be a list of 4 offsets \(3 tiles of 1 images, and the end\), got a list of 2$/],
    [{ offsets: [0, 10, 5, 20] }, /plane_0\.tzi: offsets\[2\] must be a whole number from 10 to/],
    [{ mode: 'interleaved', stride: 0 }, /plane_0\.tzi: stride must be a whole number from 1 to 64, got 0$/],
  ];
  for (const [change, pattern] of cases) {
    assert.throws(() => tarzoom('/f/', ['plane_0'], [{ ...clone(good), ...change }], false), pattern, JSON.stringify(change));
  }
  assert.throws(() => tarzoom('/f/', ['plane_0', 'plane_1'], [good, { ...good, width: 301 }], false),
    /plane_1\.tzi: width must be the same as the first index's \(300\), got 301$/);
});

test('a Relight face with neither Deep Zoom nor tarzoom tiles names its missing plane_0.dzi', async () => {
  const info = { width: 300, height: 200, type: 'hsh', nplanes: 27, materials: [{ scale: new Array(27).fill(1), bias: new Array(27).fill(0) }] };
  const missing = async (url, kind) => {
    if (url.endsWith('info.json')) return info;
    throw new Error(`${url}: HTTP 404`);
  };
  await assert.rejects(openFace('/f/', missing), /^Error: \/f\/plane_0\.dzi: HTTP 404$/);
});
