// Data-driven rules (rbf, bln) against the Python reference's vectors
// (tests/vectors/tables.json, written by `python -m relume.face.vectors tests/vectors`).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

import { checkRelume } from '../../web/viewer/checks.js';
import { relumeFace } from '../../web/viewer/face.js';
import { relightUniforms } from '../../web/viewer/light.js';
import { nodeWeights, tableAt, tableRule } from '../../web/viewer/tablerule.js';
import { manifest } from './faces.mjs';

const { lights, cases } = JSON.parse(readFileSync(new URL('../vectors/tables.json', import.meta.url)));

function close(actual, expected, tolerance, what) {
  assert.equal(actual.length, expected.length, `${what}: length`);
  actual.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) <= tolerance, `${what}[${i}]: ${v} != ${expected[i]}`));
}

/** A Relume manifest of a 600x300 face whose relight layer has the rule of `spec` (a tables.json case). */
function tableManifest(spec) {
  const info = manifest(600, 300, 64);
  const planes = spec.rule.table[0].length - 1;
  const images = Math.ceil(planes / 3);
  Object.assign(info, { colorspace: 'mrgb' });
  Object.assign(info.relume, { basis: spec.rule.name, terms: planes, storage: [...Array(planes).keys()] });
  info.relume.layers.relight = {
    images: Array.from({ length: images }, (_, j) => `plane_${j}`), scale: spec.scale, bias: spec.bias, rule: spec.rule,
  };
  return info;
}

test('the vectors cover rbf and bln, and every light', () => {
  assert.deepEqual(new Set(Object.values(cases).map((c) => c.rule.name)), new Set(['rbf', 'bln']));
  for (const spec of Object.values(cases)) assert.equal(spec.node_weights.length, lights.length);
});

test('node weights and the constant colour match the Python reference at every light', () => {
  for (const [name, spec] of Object.entries(cases)) {
    const rule = tableRule(spec.rule);
    lights.forEach((light, i) => {
      const w = nodeWeights(rule, light);
      assert.ok(w.every(Number.isFinite), `${name} light ${i}: weights not finite`);
      close(Array.from(w), spec.node_weights[i], 1e-9, `${name} node weights, light ${i}`);
      close(Array.from(tableAt(rule, light).slice(0, 3)), spec.constant[i], 1e-9, `${name} constant, light ${i}`);
    });
  }
});

test('relight uniforms of a table face are what the Python renderer folds, its constant in the bias', () => {
  for (const [name, spec] of Object.entries(cases)) {
    const face = relumeFace('/f/', tableManifest(spec));
    assert.equal(face.basis, spec.rule.name);
    assert.equal(face.colorspace, 'mrgb');
    lights.forEach((light, i) => {
      const { matrices, bias } = relightUniforms(face, face.layers.relight, light);
      close(Array.from(matrices), spec.matrices[i], 1e-5, `${name} matrices, light ${i}`);
      close(bias, spec.offsets[i], 1e-5, `${name} bias, light ${i}`);
    });
  }
});

test('a frame at the same light reuses the uniforms; a new light computes new ones', () => {
  const face = relumeFace('/f/', tableManifest(cases.rbf));
  const layer = face.layers.relight;
  const first = relightUniforms(face, layer, lights[1]);
  assert.equal(relightUniforms(face, layer, [...lights[1]]), first);
  const moved = relightUniforms(face, layer, lights[2]);
  assert.notEqual(moved, first);
  close(moved.bias, cases.rbf.offsets[2], 1e-5, 'bias after the move');
});

test('a broken table rule is refused with a message naming the field', () => {
  const broken = (name, change) => {
    const info = structuredClone(tableManifest(cases[name]));
    change(info.relume, info.relume.layers.relight.rule);
    return info;
  };
  const refused = [
    [broken('rbf', (r, rule) => { rule.sigma = 0; }), /relume\.layers\.relight\.rule\.sigma must be a number from 0\.000001 to 10, got 0/],
    [broken('rbf', (r, rule) => { rule.lights.pop(); }), /rule\.lights must be a list of 7 lights \(one per node\), got a list of 6/],
    [broken('rbf', (r, rule) => { rule.table[3][2] = [1, 'x', 0]; }), /rule\.table\[3\]\[2\]\[1\] must be a number/],
    [broken('rbf', (r, rule) => { rule.table[0].pop(); }), /rule\.table\[0\] must be a list of 5 rows/],
    [broken('rbf', (r, rule) => { rule.name = 'bln'; }), /rule\.name must be relume\.basis \(rbf\), got "bln"/],
    [broken('rbf', (r) => { delete r.layers.relight.rule; }), /relume\.layers\.relight\.rule must be an object, got nothing/],
    [broken('rbf', (r) => { r.terms = 99; }), /relume\.terms must be a whole number from 1 to 48, got 99/],
    [broken('bln', (r, rule) => { rule.resolution = 3; }), /rule\.table must be a list of 9 nodes \(resolution\^2\), got a list of 16/],
    [broken('bln', (r, rule) => { rule.resolution = 1; }), /rule\.resolution must be a whole number from 2 to 64, got 1/],
    [broken('bln', (r) => { r.layers.relight.images.push('plane_2'); }), /relume\.layers\.relight\.scale must be a list of 9 numbers/],
    [Object.assign(tableManifest(cases.bln), { colorspace: 'rgb' }), /colorspace must be mrgb for basis bln, got "rgb"/],
  ];
  for (const [info, pattern] of refused) assert.throws(() => checkRelume(info), pattern);
});
