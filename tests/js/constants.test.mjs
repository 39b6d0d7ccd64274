// The numbers and tables the viewer shares with the builder, against what the
// Python side exports (tests/vectors/constants.json, written by
// `python -m relume.vectors tests/vectors`).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

import { OPENLIME_THETA_MAX, PTM_STORAGE, openlimeFace, openlimeLevels } from '../../web/viewer/face.js';
import { PASS_COMPOSITE, PICKS, compositeLayers, pick } from '../../web/viewer/composite.js';
import { STOPS, falseColour } from '../../web/viewer/false-colour.js';
import { MODES, checkedParams, detailLights, modeLayers, modeUniforms } from '../../web/viewer/modes.js';

const constants = JSON.parse(readFileSync(new URL('../vectors/constants.json', import.meta.url), 'utf8'));
const shader = readFileSync(new URL('../../web/shaders/relight.frag', import.meta.url), 'utf8');

/** A Relight/OpenLIME manifest and Deep Zoom descriptor of `type` with `nplanes` planes. */
function openlime(type, colorspace, nplanes, width = 600, height = 400, tileSize = 256) {
  const info = {
    width, height, format: 'jpg', type, colorspace, nplanes,
    materials: [{ scale: new Array(nplanes).fill(1), bias: new Array(nplanes).fill(0) }],
  };
  return [info, { format: 'jpg', overlap: 0, tileSize, width, height }];
}

test("the OpenLIME clamp is the builder's", () => {
  assert.equal(OPENLIME_THETA_MAX, constants.openlime_theta_max);
});

test("the storage order of every basis a Relight face can have is the builder's", () => {
  assert.deepEqual(PTM_STORAGE, constants.storage.ptm);
  assert.deepEqual(PTM_STORAGE, constants.storage.lptm);
  const faces = {
    hsh1: openlime('hsh', 'rgb', 3), hsh2: openlime('hsh', 'rgb', 12), hsh3: openlime('hsh', 'rgb', 27),
    hsh4: openlime('hsh', 'rgb', 48), ptm: openlime('ptm', 'rgb', 18), lptm: openlime('ptm', 'lrgb', 9),
    yhsh1: openlime('hsh', 'ycc', 3), yhsh2: openlime('hsh', 'ycc', 12), yhsh3: openlime('hsh', 'ycc', 27),
    yhsh4: openlime('hsh', 'ycc', 48), yptm: openlime('ptm', 'ycc', 18),
  };
  assert.deepEqual(Object.keys(faces).sort(), Object.keys(constants.storage).sort());
  for (const [basis, [info, dzi]] of Object.entries(faces)) {
    const face = openlimeFace('/', info, dzi);
    assert.equal(face.basis, basis);
    assert.deepEqual(face.storage, constants.storage[basis], basis);
    assert.equal(face.layers.relight.rule, basis, `${basis}: the relight layer's rule is its basis`);
  }
});

test("each mode's shader numbers are the builder's, for every basis family and two settings", () => {
  assert.ok(constants.mode_uniforms.length >= 8);
  for (const { mode, family, params, uniforms } of constants.mode_uniforms) {
    const got = modeUniforms(mode, params, family);
    got.forEach((v, i) => assert.ok(Math.abs(v - uniforms[i]) < 1e-9, `${mode} ${family} ${JSON.stringify(params)}: ${got} != ${uniforms}`));
  }
});

test("a mode's parameters are its defaults and the given ones, each checked", () => {
  assert.deepEqual(checkedParams('specular', { ks: 0.3 }), { kd: 0.6, ks: 0.3, exponent: 75 });
  assert.deepEqual(checkedParams('specular'), MODES.specular.params); // nothing sticks from an earlier call
  assert.throws(() => checkedParams('specular', { shine: 1 }), /no parameter shine/);
  for (const bad of [0, -5, Number.NaN, Infinity, '40']) {
    assert.throws(() => checkedParams('specular', { exponent: bad }), /exponent must be a number from 1 to 1000/);
  }
  assert.throws(() => checkedParams('shading', { kd: 1 }), /it takes: none/);
});

test("a spectral band's layers are the ones the builder writes and its band view reads, mode by mode", () => {
  const { band, map, written, modes } = constants.band_layers;
  assert.deepEqual(Object.keys(modes), Object.keys(MODES));
  for (const [mode, layers] of Object.entries(modes)) {
    assert.deepEqual(modeLayers(mode, band, map), layers, mode);
    for (const name of layers) assert.ok(written.includes(name), `${mode}: ${name} is written`);
  }
});

test("the modes table is the builder's, exactly", () => {
  assert.deepEqual(MODES, constants.modes);
  assert.deepEqual(Object.keys(MODES), Object.keys(constants.modes)); // and in the same order
});

test("the false-colour scale is the builder's, and the shader has room for all of it", () => {
  assert.deepEqual(STOPS, constants.false_colour);
  assert.equal(Number(shader.match(/^#define SCALE_STOPS (\d+)/m)[1]), STOPS.length);
  assert.deepEqual(falseColour(0), STOPS[0]);
  assert.deepEqual(falseColour(2), STOPS.at(-1)); // clamped
  falseColour(1.5 / 16).forEach((v, c) => assert.ok(Math.abs(v - (STOPS[1][c] + STOPS[2][c]) / 2) < 1e-12));
});

test("a composite's picks are the builder's, and its pass is a branch of the shader no mode or field has", () => {
  assert.deepEqual(PICKS, constants.composite_picks);
  assert.equal(Number(shader.match(/^#define PASS_COMPOSITE (\d+)/m)[1]), PASS_COMPOSITE);
  const taken = [...shader.matchAll(/^#define (?:MODE|FIELD)_\w+ (\d+)\s*$/gm)].map(([, n]) => Number(n));
  assert.ok(taken.length > 10 && !taken.includes(PASS_COMPOSITE));
  assert.deepEqual(compositeLayers(['ir', 'red', 'visible']), ['band:ir', 'relight', 'relight']);
  assert.deepEqual(['ir', 'red', 'green', 'blue', 'visible'].map(pick), [3, 0, 1, 2, 3]);
});

test("the map mode reads the map chosen, a band's own with a band", () => {
  assert.deepEqual(modeLayers('map', null, 'od'), ['od']);
  assert.deepEqual(modeLayers('map', 'ir', 'od'), ['band:ir:od']);
  assert.deepEqual(modeLayers('specular', 'ir', 'od'), ['band:ir', 'band:ir:normals']);
});

test("the shader's MODE_* branches are the recipes' shader numbers", () => {
  const defines = Object.fromEntries([...shader.matchAll(/^#define MODE_(\w+) (\d+)\s*$/gm)]
    .map(([, name, number]) => [name.toLowerCase().replaceAll('_', '-'), Number(number)]));
  const recipes = Object.fromEntries(Object.entries(constants.modes).map(([name, m]) => [name, m.shader]));
  assert.deepEqual(defines, recipes);
});

test("a neighbourhood mode's first pass is one of the shader's FIELD_* branches", () => {
  const fields = new Set([...shader.matchAll(/^#define FIELD_\w+ (\d+)\s*$/gm)].map(([, number]) => Number(number)));
  const used = Object.values(constants.modes).filter((m) => m.field !== undefined).map((m) => m.field);
  assert.ok(used.length >= 4);
  for (const field of used) assert.ok(fields.has(field), `FIELD ${field}`);
  const shaders = Object.values(constants.modes).map((m) => m.shader);
  for (const field of fields) assert.ok(!shaders.includes(field), `FIELD ${field} is a mode's number too`);
});

test("the detail mode's lights are the builder's, static, dynamic and between", () => {
  assert.ok(constants.detail_lights.length >= 12);
  for (const { light, follow, lights } of constants.detail_lights) {
    detailLights(light, follow).forEach((l, k) => l.forEach((v, i) => assert.ok(Math.abs(v - lights[k][i]) < 1e-9, `${light} ${follow}`)));
  }
});

test("the OpenLIME level rule reproduces every case of the builder's", () => {
  assert.ok(constants.openlime_levels.length > 0);
  for (const { width, height, tile_size: tileSize, levels } of constants.openlime_levels) {
    assert.deepEqual(openlimeLevels(width, height, tileSize), levels, `${width} x ${height}, tiles of ${tileSize}`);
  }
});

test('an OpenLIME face has the levels of the rule', () => {
  for (const { width, height, tile_size: tileSize, levels } of constants.openlime_levels) {
    const [info, dzi] = openlime('hsh', 'rgb', 27, width, height, tileSize);
    const face = openlimeFace('/', info, dzi);
    assert.deepEqual(face.levels.map((l) => [l.width, l.height]), levels);
    assert.deepEqual(face.levels.map((l) => l.number), levels.map((_, n) => n));
  }
});
