import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

import { basisWeights, lightFromDisc, relightUniforms, rotateLight } from '../../web/viewer/light.js';

const vectors = (name) => JSON.parse(readFileSync(new URL(`../vectors/${name}`, import.meta.url)));

function close(actual, expected, tolerance, what) {
  assert.equal(actual.length, expected.length, `${what}: length`);
  actual.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) <= tolerance, `${what}[${i}]: ${v} != ${expected[i]}`));
}

test('weights match the Python reference for every basis and light', () => {
  const { theta_max: thetaMax, lights, bases } = vectors('bases.json');
  for (const [name, { weights }] of Object.entries(bases)) {
    lights.forEach((light, i) => close(basisWeights(name, light, thetaMax), weights[i], 1e-9, `${name} light ${i}`));
  }
});

test('relight uniforms fold weights into the dequantisation as the Python renderer does', () => {
  const { theta_max: thetaMax, lights, bases } = vectors('uniforms.json');
  for (const [name, spec] of Object.entries(bases)) {
    const face = { storage: spec.storage, colorspace: spec.colorspace, thetaMax };
    lights.forEach((light, i) => {
      const { matrices, bias } = relightUniforms(face, { rule: name, scale: spec.scale, bias: spec.bias }, light);
      close(Array.from(matrices), spec.matrices[i], 1e-5, `${name} matrices, light ${i}`);
      close(bias, spec.offsets[i], 1e-5, `${name} bias, light ${i}`);
    });
  }
});

test('a point of the disc gives a unit light, the rim a grazing one', () => {
  const [x, y, z] = lightFromDisc(0.3, -0.4);
  assert.ok(Math.abs(Math.hypot(x, y, z) - 1) < 1e-12 && z > 0);
  assert.deepEqual(lightFromDisc(2, 0), [1, 0, 0]);
});

test('turning a light keeps its height and length', () => {
  const turned = rotateLight([1, 0, 0.5], Math.PI / 2);
  close(turned, [0, 1, 0.5], 1e-12, 'turned');
});
