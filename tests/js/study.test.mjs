// The website's study view without a browser: its measurements (measure.js)
// and its links (routes.js's map, probe and ruler).

import { test } from 'node:test';
import assert from 'node:assert/strict';

import { distance, formatLength, pixelSize, scaleBar } from '../../web/kiosk/measure.js';
import { formatRoute, parseRoute, samePlace } from '../../web/kiosk/routes.js';
import { discPixels, gridLights, GRID } from '../../web/viewer/probe.js';

const face = { width: 400, height: 300, pixelSizeInMM: null, coverage: null };

test("a face's own pixel size wins; else the coin's diameter over its mask's, said to be approximate", () => {
  assert.deepEqual(pixelSize({ ...face, pixelSizeInMM: 0.02 }, { value: 20, unit: 'mm' }), { mm: 0.02, approximate: false });
  // a mask of a disc 200 px across: pi * 100^2 of 400 x 300 px
  const disc = { ...face, coverage: (Math.PI * 100 ** 2) / (400 * 300) };
  const size = pixelSize(disc, { value: 2, unit: 'cm' });
  assert.ok(size.approximate && Math.abs(size.mm - 0.1) < 1e-12, JSON.stringify(size));
  assert.equal(pixelSize(disc, { value: 20, unit: 'furlong' }), null);
  assert.equal(pixelSize(face, { value: 20, unit: 'mm' }), null); // no mask coverage: nothing to go by
  assert.equal(pixelSize(disc, null), null);
});

test('a scale bar is the longest 1, 2 or 5 times a power of ten that fits', () => {
  assert.deepEqual(scaleBar(0.05, 160), { mm: 5, px: 100 }); // 8 mm fit: 5
  assert.equal(scaleBar(0.1, 160).mm, 10); // 16 mm fit
  assert.equal(scaleBar(0.001, 160).mm, 0.1); // 0.16 mm
  assert.equal(scaleBar(1, 100).mm, 100); // exactly a power of ten
  assert.equal(scaleBar(0.03, 160).mm, 2); // 4.8 mm
  for (const mmPerPx of [0.0007, 0.013, 0.2, 3.3]) {
    const { mm, px } = scaleBar(mmPerPx, 160);
    assert.ok(px <= 160 + 1e-9 && px > 160 / 2.5 - 1e-9, `${mmPerPx}: ${px} px`);
    const lead = mm / 10 ** Math.floor(Math.log10(mm) + 1e-9);
    assert.ok([1, 2, 5].some((k) => Math.abs(lead - k) < 1e-9), `${mmPerPx}: ${mm} mm`);
  }
});

test('a ruler measures in mm, written in the language', () => {
  assert.equal(distance([10, 10], [40, 50], 0.1), 5);
  assert.equal(formatLength(12.3456, 'en'), '12.3\u00a0mm');
  assert.equal(formatLength(12.3456, 'fr'), '12,3\u00a0mm');
  assert.equal(formatLength(5, 'en', true), '≈\u202f5\u00a0mm');
});

test("a link keeps the study view's map, probe points and ruler, and drops malformed ones", () => {
  const route = { screen: 'coin', coin: 'alpha', side: 'obverse', mode: 'map', map: 'od-dark', probe: [[10.5, 20], [30, 40.2]], ruler: [[1, 2], [3, 4]] };
  const hash = formatRoute(route);
  assert.equal(hash, '#/coin/alpha/obverse?mode=map&map=od-dark&probe=10.5,20;30,40.2&ruler=1,2;3,4');
  assert.deepEqual(parseRoute(hash), route);
  assert.ok(samePlace(route, { screen: 'coin', coin: 'alpha', side: 'obverse' }));
  assert.equal(formatRoute({ ...route, mode: 'specular', probe: undefined, ruler: undefined }), '#/coin/alpha/obverse?mode=specular');
  const bad = parseRoute('#/coin/a/obverse?map=<b>&probe=1,2;3&ruler=1,2&mode=map');
  assert.deepEqual([bad.map, bad.probe, bad.ruler], [undefined, undefined, undefined]);
  assert.deepEqual(parseRoute('#/coin/a/obverse?probe=1,2;3,4;5,6').probe, undefined); // two points at most
});

test("the probe samples profile.py's grid, and a disc of its pixels", () => {
  const lights = gridLights();
  assert.equal(lights.length, 3209); // relume profile --csv's rows at GRID 65
  assert.equal(GRID, 65);
  for (const { light } of lights) assert.ok(Math.abs(Math.hypot(...light) - 1) < 1e-12);
  assert.deepEqual(discPixels(face, [10.7, 20.2], 0), [[10, 20]]);
  assert.equal(discPixels(face, [10.7, 20.2], 2).length, 13);
  assert.equal(discPixels(face, [0, 0], 2).length, 6); // the image's corner cuts it
  assert.deepEqual(discPixels(face, [400, 5], 2), []); // outside
});
