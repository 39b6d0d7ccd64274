import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';

import { openFace, parseDzi } from '../../web/viewer/face.js';

const SAMPLE = new URL('../../../shared/data/openlime-hsh-sample/', import.meta.url);
const skip = existsSync(SAMPLE) ? false : `shared test data not present: ${SAMPLE.pathname}`;

const load = async (url, kind) => {
  const text = readFileSync(new URL(url, SAMPLE), 'utf8');
  return kind === 'json' ? JSON.parse(text) : text;
};

test('the Relight/OpenLIME sample reads as hsh3 with its levels from the one-tile level', { skip }, async () => {
  const face = await openFace('./', load);
  assert.equal(face.basis, 'hsh3');
  assert.deepEqual(face.storage, [0, 1, 2, 3, 4, 5, 6, 7, 8]);
  assert.deepEqual(face.levels.map((l) => [l.number, l.width, l.cols]), [[0, 256, 1], [1, 512, 2], [2, 1024, 4]]);
  assert.equal(face.overlap, 0);
  assert.ok(Math.abs(face.thetaMax - (Math.PI / 2 - 0.15)) < 1e-12);
  // Relight: (byte/255 - b) * s; Relume: byte/255 * scale + bias.
  const info = await load('info.json', 'json');
  const { scale, bias } = info.materials[0];
  for (const byte of [0, 128, 255]) {
    const relight = (byte / 255 - bias[4]) * scale[4];
    const ours = (byte / 255) * face.layers.relight.scale[4] + face.layers.relight.bias[4];
    assert.ok(Math.abs(relight - ours) < 1e-12);
  }
  assert.equal(face.layers.relight.images.length, 9);
});

test('a Deep Zoom descriptor without its tile size is refused by name', () => {
  assert.throws(() => parseDzi('<Image Format="jpg" Overlap="1"><Size Width="1" Height="1"/></Image>', 'x.dzi'),
    /x.dzi: Deep Zoom descriptor lacks TileSize/);
});
