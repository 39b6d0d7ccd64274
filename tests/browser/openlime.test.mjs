// Faces written by Relight/OpenLIME in Debian's Chromium draw what `relume
// render` draws of them: the shared HSH sample, a Relight-style rbf face in
// Deep Zoom (tests/test_relightfaces.py's rbf_face, made from the bln sample's planes),
// a Relight ycc face in Deep Zoom (its ycc_face, made from the HSH sample),
// and the bln and ybln samples in Relight's tarzoom layout (tiles as HTTP ranges of a .tzb).

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { existsSync, rmSync, statSync } from 'node:fs';
import { join } from 'node:path';

import { PYTHON, ROOT, launch, openFacePage, pagePsnr, relumeInWorker, serve, tempDir } from './harness.mjs';

const HSH = join(ROOT, '../shared/data/openlime-hsh-sample');
const BLN = join(ROOT, '../shared/data/openlime-bln-sample');
const skip = !(existsSync(HSH) && existsSync(BLN)) && 'shared test data not present';
let work;
let browser;

before(async () => {
  if (skip) return;
  work = tempDir('relume-openlime-');
  browser = await launch();
});

after(async () => {
  await browser?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

/** tests/test_relightfaces.py's `maker`(source, target): a Relight-style face made there (rbf_face, ycc_face). */
function madeFace(maker, source, target) {
  const made = spawnSync(PYTHON, ['-c',
    `import sys, pathlib; sys.path.insert(0, "tests"); from test_relightfaces import ${maker}; `
    + `${maker}(sys.argv[1], pathlib.Path(sys.argv[2]))`, source, target], { cwd: ROOT, encoding: 'utf8' });
  if (made.status !== 0) throw new Error(made.stderr);
}

/** Serves `face` and runs `body({page, requests})` on a 1024 px viewer page of it; no page error may occur. */
async function onFacePage(face, body) {
  const server = await serve(face);
  try {
    const { context, page, errors, requests } = await openFacePage(browser, server.url, { width: 1024, height: 1024 });
    await body({ page, requests });
    assert.deepEqual(errors, []);
    await context.close();
  } finally {
    server.stop();
  }
}

/** Asserts that the page draws `face` within 45 dB of `relume render` at two lights. */
async function drawsAsRendered(t, page, face, name) {
  for (const light of [[0.55, -0.15, 0.821], [-0.2, 0.6, 0.775]]) {
    await page.evaluate((l) => { window.viewer.setLight(...l); return window.viewer.whenIdle(); }, light);
    const reference = join(work, `${name}.png`);
    await relumeInWorker('render', face, '--light', ...light, '-o', reference);
    const psnr = await psnrAgainst(page, reference);
    t.diagnostic(`${name} light ${light}: ${psnr.toFixed(1)} dB`);
    assert.ok(psnr >= 45, `${name}: PSNR ${psnr.toFixed(1)} dB for light ${light}`);
  }
}

/** PSNR (dB) of the canvas against a PNG `relume render` wrote, over every pixel. */
async function psnrAgainst(page, png) {
  return (await pagePsnr(page, png, false)).psnr;
}

test('the Relight/OpenLIME sample opens and draws what relume render draws', { skip }, async (t) => {
  const server = await serve(HSH);
  try {
    const { context, page, errors } = await openFacePage(browser, server.url, { width: 1024, height: 1024 });
    const light = [0.3, -0.4, 0.866];
    await page.evaluate((l) => { window.viewer.setLight(...l); return window.viewer.whenIdle(); }, light);
    const reference = join(work, 'hsh.png');
    await relumeInWorker('render', HSH, '--light', ...light, '-o', reference);
    const psnr = await psnrAgainst(page, reference);
    t.diagnostic(`hsh light ${light}: ${psnr.toFixed(1)} dB`);
    assert.ok(psnr >= 45, `PSNR ${psnr.toFixed(1)} dB`);
    // it stores no normals: the modes that need them are refused, and a viewer left in one opens it in natural light
    await assert.rejects(page.evaluate(() => window.viewer.setMode('specular')), /no relight and normals layer/);
    const reopened = await page.evaluate(async () => {
      window.viewer.mode = 'shading';
      await window.viewer.open(window.viewer.face.base + 'info.json');
      await window.viewer.whenIdle();
      return window.viewer.mode;
    });
    assert.equal(reopened, 'relight');
    assert.deepEqual(errors, []);
    await context.close();
  } finally {
    server.stop();
  }
});

test('a Relight ycc face in Deep Zoom (from the HSH sample) draws what relume render draws', { skip }, async (t) => {
  const face = join(work, 'ycc');
  madeFace('ycc_face', HSH, face);
  await onFacePage(face, async ({ page }) => {
    assert.equal(await page.evaluate(() => window.viewer.face.basis), 'yhsh3');
    await drawsAsRendered(t, page, face, 'ycc');
  });
});

test('a Relight rbf face in Deep Zoom opens and draws what relume render draws', { skip }, async (t) => {
  const face = join(work, 'rbf');
  madeFace('rbf_face', BLN, face);
  await onFacePage(face, async ({ page, requests }) => {
    const rule = await page.evaluate(() => ({ name: window.viewer.face.layers.relight.rule.name, nodes: window.viewer.face.layers.relight.rule.nodes }));
    assert.deepEqual(rule, { name: 'rbf', nodes: 116 });
    await drawsAsRendered(t, page, face, 'rbf');
    assert.ok(requests.some((u) => /plane_5_files\/2\/3_3\.jpg$/.test(u)), 'the finest tiles of the last plane were not fetched');
  });
});

for (const [name, data] of [['bilinear mrgb', 'plane_0.tzb'], ['bilinear mycc', 'planes.tzb']]) {
  const sample = join(ROOT, `../shared/data/openlime-${name.endsWith('mycc') ? 'y' : ''}bln-sample`);
  test(`a Relight ${name} face in tarzoom draws its coarsest level as relume render does`, { skip }, async (t) => {
    const server = await serve(sample);
    try {
      // 256 px: the face fits the canvas at its coarsest level (256 x 256), one texel a pixel
      const { context, page, errors, requests } = await openFacePage(browser, server.url, { width: 256, height: 256 });
      const light = [0.3, -0.4, 0.866];
      await page.evaluate((l) => { window.viewer.setLight(...l); return window.viewer.whenIdle(); }, light);
      const reference = join(work, 'tarzoom.png');
      await relumeInWorker('render', sample, '--light', ...light, '--level', 0, '-o', reference);
      const psnr = await psnrAgainst(page, reference);
      t.diagnostic(`${name} light ${light}: ${psnr.toFixed(1)} dB`);
      assert.ok(psnr >= 45, `PSNR ${psnr.toFixed(1)} dB`);
      assert.ok(requests.some((u) => u.endsWith(data)), `no range of ${data} was fetched`);
      // each tile came as its own range (206), not as the whole file
      const sizes = await page.evaluate((file) => performance.getEntriesByType('resource')
        .filter((e) => e.name.split('#')[0].endsWith(file)).map((e) => e.encodedBodySize), data);
      const whole = statSync(join(sample, data)).size;
      assert.ok(sizes.length > 0 && sizes.every((n) => n > 0 && n < whole / 4), `${data} bodies ${sizes} of ${whole} bytes`);
      assert.ok(!requests.some((u) => /_files\//.test(u)), 'a Deep Zoom tile was asked for');
      assert.deepEqual(errors, []);
      await context.close();
    } finally {
      server.stop();
    }
  });
}
