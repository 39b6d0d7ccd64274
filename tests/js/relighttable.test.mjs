// Relight's data-driven faces (rbf and bilinear, mrgb and mycc) against the
// Python reference's vectors (tests/vectors/relight.json, written by
// `python -m relume.face.vectors tests/vectors` from relighttable.py).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

import { openlimeFace, parseDzi } from '../../web/viewer/face.js';
import { relightUniforms } from '../../web/viewer/light.js';

const { lights, cases } = JSON.parse(readFileSync(new URL('../vectors/relight.json', import.meta.url)));
const dzi = () => parseDzi('Format="jpg" Overlap="0" TileSize="256" Width="300" Height="200"', 'plane_0.dzi');
const clone = (value) => JSON.parse(JSON.stringify(value));

function close(actual, expected, tolerance, what) {
  assert.equal(actual.length, expected.length, `${what}: length`);
  actual.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) <= tolerance, `${what}[${i}]: ${v} != ${expected[i]}`));
}

test('the vectors cover rbf and bilinear, mrgb and mycc, and a plane past the mycc split', () => {
  const infos = Object.values(cases).map((c) => c.info);
  assert.deepEqual(new Set(infos.map((i) => i.type)), new Set(['rbf', 'bilinear']));
  assert.deepEqual(new Set(infos.map((i) => i.colorspace)), new Set(['mrgb', 'mycc']));
  assert.ok(infos.some((i) => i.colorspace === 'mycc' && Math.ceil(i.yccplanes.reduce((a, b) => a + b) / 3) > i.yccplanes[0]));
});

test('a Relight data-driven face reads into the table and the layer the Python reads', () => {
  for (const [name, spec] of Object.entries(cases)) {
    const face = openlimeFace('/f/', clone(spec.info), dzi());
    const layer = face.layers.relight;
    assert.equal(face.basis, spec.info.type === 'rbf' ? 'rbf' : 'bln', name);
    assert.equal(layer.rule.nodes, spec.table.length, `${name}: nodes`);
    close(Array.from(layer.rule.table), spec.table.flat(2), 1e-12, `${name} table`);
    close(layer.scale, spec.scale, 1e-12, `${name} scale`);
    close(layer.bias, spec.bias, 1e-12, `${name} bias`);
    assert.equal(layer.images.length, spec.scale.length / 3);
  }
});

test('its relight uniforms are what the Python renderer folds, at every light', () => {
  for (const [name, spec] of Object.entries(cases)) {
    const face = openlimeFace('/f/', clone(spec.info), dzi());
    lights.forEach((light, i) => {
      const { matrices, bias } = relightUniforms(face, face.layers.relight, light);
      close(Array.from(matrices), spec.matrices[i], 1e-5, `${name} matrices, light ${i}`);
      close(bias, spec.offsets[i], 1e-5, `${name} bias, light ${i}`);
    });
  }
});

/** A copy of `info` with `field` (a dotted path, [k] for list items) set to `value` (undefined deletes it). */
function broken(info, field, value) {
  const out = clone(info);
  const keys = field.replace(/\[(\d+)\]/g, '.$1').split('.');
  const parent = keys.slice(0, -1).reduce((o, k) => o[k], out);
  if (value === undefined) delete parent[keys.at(-1)];
  else parent[keys.at(-1)] = value;
  return out;
}

test('every field of a Relight data-driven manifest is checked, by name', () => {
  const rbf = cases['rbf-mrgb'].info;
  const bln = cases['bilinear-mycc'].info;
  const bad = [
    [rbf, 'type', 'rbg', /info\.json: type must be one of hsh, ptm, rbf, bilinear, got "rbg"$/],
    [rbf, 'colorspace', 'rgb', /info\.json: colorspace must be one of mrgb, mycc, got "rgb"$/],
    [rbf, 'nplanes', 0, /info\.json: nplanes must be a whole number from 1 to 48, got 0$/],
    [rbf, 'sigma', 0, /info\.json: sigma must be a number from 0\.000001 to 10, got 0$/],
    [rbf, 'lights', undefined, /info\.json: lights must be a list of 3 to 30000 numbers, got nothing$/],
    [rbf, 'lights', [0, 0, 1, 0], /info\.json: lights must be x, y, z for each light/],
    [rbf, 'basis', [1, 2, 3], /info\.json: basis must be a list of 105 bytes \(4 planes and the mean, 7 nodes, RGB\), got a list of 3$/],
    [rbf, 'basis[7]', 256, /info\.json: basis\[7\] must be a whole number from 0 to 255, got 256$/],
    [rbf, 'basis[8]', 1.5, /info\.json: basis\[8\] must be a whole number from 0 to 255, got 1\.5$/],
    [rbf, 'materials[0].range', [1, 2], /info\.json: materials\[0\]\.range must be a list of at least 4 numbers, got a list of 2$/],
    [rbf, 'materials[0].range[2]', 0, /info\.json: materials\[0\]\.range\[2\] must be a non-zero number, got 0$/],
    [rbf, 'materials[0].scale', [1, 2, 3], /info\.json: materials\[0\]\.scale must be a list of at least 4 numbers/],
    [bln, 'resolution', 1, /info\.json: resolution must be a whole number from 2 to 64, got 1$/],
    [bln, 'resolution', 4, /info\.json: basis must be a list of 384 bytes/],
    [bln, 'yccplanes', [2, 2], /info\.json: yccplanes must be a list of 3 plane counts \(Y, C1, C2\), got a list of 2$/],
    [bln, 'yccplanes[1]', -1, /info\.json: yccplanes\[1\] must be a whole number from 0 to 48, got -1$/],
    [bln, 'yccplanes', [0, 0, 0], /info\.json: yccplanes must be counts that sum to 1 to 48, got a list of 3$/],
  ];
  for (const [info, field, value, pattern] of bad) {
    assert.throws(() => openlimeFace('/f/', broken(info, field, value), dzi()), pattern, `${field} = ${JSON.stringify(value)}`);
  }
});
