// The viewer in Debian's Chromium: parity with `relume render`, the tiles it
// fetches, gestures through real input events, and broken tiles.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, existsSync, readFileSync, readdirSync, rmSync, unlinkSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { canvasPixels, launch, openFacePage, relume, renderPsnr, serve, tempDir } from './harness.mjs';

const SIZE = 256;
const TILE = 32;
let work;
let face;
let browser;
let server;

before(async () => {
  work = tempDir();
  face = join(work, 'coin.face');
  relume('synth', join(work, 'coin'), '--size', SIZE, '--lights', 25, '--test-lights', 1);
  // Small tiles: several levels, seams, and corner tiles outside the coin's mask.
  relume('build', join(work, 'coin'), '--out', face, '--tile-size', TILE);
  browser = await launch();
  server = await serve(face);
});

after(async () => {
  await browser?.close();
  server?.stop();
  rmSync(work, { recursive: true, force: true });
});

/** PSNR (dB) against `relume render` (harness.mjs's renderPsnr), of the coin face by default. */
function psnrAgainstRender(page, light, mode = 'relight', target = { face, server }, ...rest) {
  return renderPsnr(page, light, mode, target, ...rest);
}

test('a light set through the API draws what relume render draws', async (t) => {
  const { context, page, errors } = await openFacePage(browser, server.url, { width: SIZE, height: SIZE });
  for (const light of [[0.5, 0.3, 0.81], [-0.7, -0.2, 0.69]]) {
    await page.evaluate((l) => { window.viewer.setLight(...l); return window.viewer.whenIdle(); }, light);
    const { psnr, pixels } = await psnrAgainstRender(page, light);
    t.diagnostic(`light ${light}: ${psnr.toFixed(1)} dB over ${pixels} pixels`);
    assert.ok(pixels > SIZE * SIZE * 0.9, `${pixels} pixels compared`);
    assert.ok(psnr >= 45, `PSNR ${psnr.toFixed(1)} dB for light ${light}`);
  }
  await page.evaluate(() => { window.viewer.setMode('normals'); return window.viewer.whenIdle(); });
  assert.ok((await psnrAgainstRender(page, [0, 0, 1], 'normals')).psnr >= 45);
  const light = [-0.7, -0.2, 0.69];
  for (const [mode, params] of [['shading', {}], ['specular', {}], ['specular', { kd: 0.9, ks: 0.3, exponent: 20 }],
    ['diffuse-gain', {}], ['diffuse-gain', { gain: 3 }], ['unsharp-image', {}], ['unsharp-image', { radius: 4, amount: 2 }],
    ['unsharp-luminance', {}], ['unsharp-coefficients', {}], ['unsharp-normals', {}], ['unsharp-normals', { radius: 3, amount: 3 }],
    ['detail', {}], ['detail', { follow: 1, amount: 2 }]]) {
    await page.evaluate(([m, p]) => { window.viewer.setMode(m, p); return window.viewer.whenIdle(); }, [mode, params]);
    const { psnr } = await psnrAgainstRender(page, light, mode, { face, server }, params);
    t.diagnostic(`${mode} ${JSON.stringify(params)}: ${psnr.toFixed(1)} dB`);
    assert.ok(psnr >= 45, `${mode} ${JSON.stringify(params)}: PSNR ${psnr.toFixed(1)} dB`);
  }
  await assert.rejects(page.evaluate(() => window.viewer.setMode('specular', { shine: 2 })), /no parameter shine/);
  assert.deepEqual(errors, []);
  await context.close();
});

test("the face page draws the link's mode at its parameters, and says on the page when it cannot", async () => {
  const shown = await openFacePage(browser, server.url, { width: 128, height: 128, query: '?mode=unsharp-image&params=amount:2,radius:3' });
  await shown.page.waitForFunction(() => window.viewer.mode === 'unsharp-image');
  assert.deepEqual(await shown.page.evaluate(() => window.viewer.params['unsharp-image']), { radius: 3, amount: 2 });
  assert.equal(await shown.page.locator('.mode-problem').count(), 0);
  await shown.context.close();
  for (const [query, words] of [['?mode=glow', /Mode glow cannot be shown: unknown mode glow/],
    ['?mode=detail&params=amount:99', /amount must be a number from 0 to 10/], ['?mode=detail&params=amount', /not key:value/]]) {
    const { context, page } = await openFacePage(browser, server.url, { width: 128, height: 128, query });
    await page.locator('.mode-problem').waitFor();
    assert.match(await page.locator('.mode-problem').textContent(), words);
    assert.equal(await page.evaluate(() => window.viewer.mode), 'relight'); // the face still drawn, in natural light
    await context.close();
  }
});

test('zoomed out, a neighbourhood mode draws the coarser level as relume render does', async (t) => {
  // a 128 px canvas shows the 256 px face at half size: one level down, its blur in screen pixels
  const { context, page, errors } = await openFacePage(browser, server.url, { width: SIZE / 2, height: SIZE / 2 });
  const light = [0.5, 0.3, 0.81];
  const level = ['--level', JSON.parse(readFileSync(join(face, 'info.json'))).relume.levels.length - 2];
  for (const mode of ['unsharp-image', 'unsharp-normals', 'detail']) {
    await page.evaluate(([m, l]) => { window.viewer.setLight(...l); window.viewer.setMode(m); return window.viewer.whenIdle(); }, [mode, light]);
    const { psnr, pixels } = await psnrAgainstRender(page, light, mode, { face, server }, {}, level);
    t.diagnostic(`${mode} zoomed out: ${psnr.toFixed(1)} dB over ${pixels} pixels`);
    assert.ok(pixels > (SIZE / 2) ** 2 * 0.9 && psnr >= 45, `${mode} zoomed out: PSNR ${psnr.toFixed(1)} dB`);
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('faces of the other bases (rbf, bln, lptm) draw the modes as relume render does', async (t) => {
  for (const basis of ['rbf', 'bln', 'lptm']) {
    const table = join(work, `${basis}.face`);
    relume('build', join(work, 'coin'), '--out', table, '--tile-size', TILE, '--basis', basis);
    const tableServer = await serve(table);
    try {
      const { context, page, errors } = await openFacePage(browser, tableServer.url, { width: SIZE, height: SIZE });
      assert.equal(await page.evaluate(() => window.viewer.face.layers.relight.rule.name ?? window.viewer.face.layers.relight.rule), basis);
      for (const light of [[0.5, 0.3, 0.81], [-0.7, -0.2, 0.69]]) {
        await page.evaluate((l) => { window.viewer.setLight(...l); return window.viewer.whenIdle(); }, light);
        const { psnr, pixels } = await psnrAgainstRender(page, light, 'relight', { face: table, server: tableServer });
        t.diagnostic(`${basis} light ${light}: ${psnr.toFixed(1)} dB over ${pixels} pixels`);
        assert.ok(pixels > SIZE * SIZE * 0.9, `${pixels} pixels compared`);
        assert.ok(psnr >= 45, `${basis}: PSNR ${psnr.toFixed(1)} dB for light ${light}`);
      }
      const light = [-0.7, -0.2, 0.69];
      // every mode where the basis takes its own path through the shader (a table: rbf; a product: lptm);
      // bln's own grid through the modes that relight at other lights
      const all = await page.evaluate(async () => Object.keys((await import('./viewer/modes.js')).MODES).filter((m) => m !== 'map')); // no maps here
      const modes = ['rbf', 'lptm'].includes(basis) ? all : ['diffuse-gain', 'unsharp-normals', 'detail'];
      for (const mode of modes) {
        await page.evaluate(([l, m]) => { window.viewer.setLight(...l); window.viewer.setMode(m); return window.viewer.whenIdle(); }, [light, mode]);
        const { psnr } = await psnrAgainstRender(page, light, mode, { face: table, server: tableServer });
        t.diagnostic(`${basis} ${mode}: ${psnr.toFixed(1)} dB`);
        assert.ok(psnr >= 45, `${basis} ${mode}: PSNR ${psnr.toFixed(1)} dB`);
      }
      assert.deepEqual(errors, []);
      await context.close();
    } finally {
      tableServer.stop();
    }
  }
});

test('a spectral band, an analysis map and a false-colour composite draw what relume render draws', async (t) => {
  const stack = join(work, 'bands');
  relume('synth', stack, '--size', 128, '--lights', 25, '--test-lights', 1, '--bands', 'ir');
  const banded = join(work, 'bands.face');
  relume('build', stack, '--out', banded, '--tile-size', TILE, '--basis', 'hsh3', '--band', `ir=${join(stack, 'ir')}`,
    '--layers', 'od');
  const bandServer = await serve(banded);
  try {
    const { context, page, errors } = await openFacePage(browser, bandServer.url, { width: 128, height: 128 });
    assert.deepEqual(await page.evaluate(() => window.viewer.face.bands), ['ir']);
    for (const [mode, light] of [['relight', [0.4, -0.3, 0.87]], ['albedo', [0, 0, 1]], ['specular', [-0.5, 0.2, 0.84]]]) {
      await page.evaluate(([l, m]) => {
        window.viewer.setBand('ir');
        window.viewer.setMode(m);
        window.viewer.setLight(...l);
        return window.viewer.whenIdle();
      }, [light, mode]);
      const { psnr, pixels } = await psnrAgainstRender(page, light, mode, { face: banded, server: bandServer }, {}, [], 'ir');
      t.diagnostic(`band ir, ${mode}: ${psnr.toFixed(1)} dB over ${pixels} pixels`);
      assert.ok(pixels > 128 * 128 * 0.5 && psnr >= 45, `band ir, ${mode}: PSNR ${psnr.toFixed(1)} dB`);
    }
    for (const [band, params] of [[null, { low: 0.1, high: 0.6 }], ['ir', {}]]) { // the map in false colour, a band's own
      await page.evaluate(([b, p]) => { window.viewer.setBand(b); window.viewer.setMap('od'); window.viewer.setMode('map', p); return window.viewer.whenIdle(); }, [band, params]);
      const { psnr } = await psnrAgainstRender(page, [0, 0, 1], 'map', { face: banded, server: bandServer }, params, ['--layer', 'od'], band);
      t.diagnostic(`map od of ${band ?? 'visible light'}: ${psnr.toFixed(1)} dB`);
      assert.ok(psnr >= 45, `map od of ${band}: PSNR ${psnr.toFixed(1)} dB`);
    }
    await page.evaluate(() => { window.viewer.setBand(null); window.viewer.setMode('relight'); return window.viewer.whenIdle(); });
    const { psnr } = await psnrAgainstRender(page, [-0.5, 0.2, 0.84], 'relight', { face: banded, server: bandServer });
    assert.ok(psnr >= 45, `visible again: PSNR ${psnr.toFixed(1)} dB`);
    for (const sources of [['ir', 'red', 'green'], ['blue', 'ir', 'visible']]) { // false colour: a pass a channel
      await page.evaluate((s) => { window.viewer.setLight(0.3, 0.2, 0.93); window.viewer.setComposite(s); return window.viewer.whenIdle(); }, sources);
      const { psnr } = await psnrAgainstRender(page, [0.3, 0.2, 0.93], 'relight', { face: banded, server: bandServer }, {}, ['--composite', sources.join()]);
      t.diagnostic(`composite ${sources}: ${psnr.toFixed(1)} dB`);
      assert.ok(psnr >= 45, `composite ${sources}: PSNR ${psnr.toFixed(1)} dB`);
    }
    const refused = await page.evaluate(() => { try { window.viewer.setBand('uv'); return null; } catch (e) { return e.message; } });
    assert.match(refused, /no band uv \(bands: ir\)/);
    assert.deepEqual(errors, []);
    await context.close();
  } finally {
    bandServer.stop();
  }
});

test('images that carry nothing are neither stored nor fetched, and the face draws the same', async () => {
  const stack = join(work, 'still');
  relume('synth', stack, '--size', 64, '--lights', 16, '--test-lights', 1);
  // Every photograph the same: nothing changes with the light, so only plane_0 carries anything.
  for (const name of readdirSync(stack).filter((n) => /^image\d+\.png$/.test(n))) {
    copyFileSync(join(stack, 'image001.png'), join(stack, name));
  }
  const still = join(work, 'still.face');
  relume('build', stack, '--out', still, '--tile-size', TILE, '--basis', 'hsh3');
  const info = JSON.parse(readFileSync(join(still, 'info.json')));
  assert.deepEqual(info.relume.layers.relight.constant, Array.from({ length: 8 }, (_, j) => `plane_${j + 1}`));
  const stillServer = await serve(still);
  try {
    const { context, page, requests, errors } = await openFacePage(browser, stillServer.url, { width: 64, height: 64 });
    assert.ok(requests.some((u) => u.includes('/plane_0_files/')));
    assert.ok(!requests.some((u) => /plane_[1-8](_files\/|\.dzi)/.test(u)), 'a constant image was requested');
    for (const light of [[0.5, 0.3, 0.81], [0, 0, 1]]) {
      await page.evaluate((l) => { window.viewer.setLight(...l); return window.viewer.whenIdle(); }, light);
      const { psnr } = await psnrAgainstRender(page, light, 'relight', { face: still, server: stillServer });
      assert.ok(psnr >= 45, `PSNR ${psnr.toFixed(1)} dB for light ${light}`);
    }
    assert.deepEqual(errors, []);
    await context.close();
  } finally {
    stillServer.stop();
  }
});

test('dragging with the mouse moves the light to the point under it', async () => {
  const { context, page } = await openFacePage(browser, server.url, { width: SIZE, height: SIZE });
  await page.mouse.move(128, 128);
  await page.mouse.down();
  await page.mouse.move(200, 70, { steps: 8 });
  await page.mouse.up();
  const light = await page.evaluate(async () => { await window.viewer.whenIdle(); return window.viewer.light; });
  const dx = (200 - 128) / 128;
  const dy = -(70 - 128) / 128;
  const expected = [dx, dy, Math.sqrt(1 - dx * dx - dy * dy)];
  light.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) < 1e-9, `light ${light} != ${expected}`));
  assert.ok((await psnrAgainstRender(page, light)).psnr >= 45);
  await context.close();
});

test('only visible, existing tiles are fetched, and none twice', async () => {
  // Half size: the fit view draws the level below the finest, zoom 4 the finest.
  const { context, page, requests } = await openFacePage(browser, server.url, { width: SIZE / 2, height: SIZE / 2 });
  await page.evaluate(() => { window.viewer.setView({ zoom: 4, center: [40, 40] }); return window.viewer.whenIdle(); });
  const tiles = requests.filter((u) => u.includes('_files/'));
  assert.equal(new Set(tiles).size, tiles.length, 'a tile was fetched twice');
  const info = JSON.parse(readFileSync(join(face, 'info.json')));
  const levels = info.relume.levels;
  const finest = levels[levels.length - 1].level;
  assert.match(info.relume.revision, /^[0-9a-f]{16}$/);
  for (const url of tiles) {
    // Every tile URL carries the face's revision, so that servers may cache it for good.
    const [, image, level, col, row] = url.match(new RegExp(`/face/(\\w+)_files/(\\d+)/(\\d+)_(\\d+)\\.\\w+\\?v=${info.relume.revision}$`));
    const record = levels.find((l) => l.level === Number(level));
    assert.equal(record.tiles[Number(row)][Number(col)], '1', `${url} is not a stored tile`);
    assert.ok(existsSync(join(face, `${image}_files`, level, `${col}_${row}.${info.format}`)));
    const f = 2 ** (finest - Number(level));
    const [x0, y0] = [Number(col) * TILE * f, Number(row) * TILE * f];
    const [x1, y1] = [x0 + TILE * f, y0 + TILE * f];
    // Views: the whole face, then zoom 4 about (40, 40): image x and y in 8..72.
    const seen = (view) => x0 < view[2] && x1 > view[0] && y0 < view[3] && y1 > view[1];
    assert.ok(seen([0, 0, SIZE, SIZE]) && (Number(level) !== finest || seen([8, 8, 72, 72])), `${url} was not visible`);
  }
  const fine = tiles.filter((u) => u.includes(`_files/${finest}/`));
  // Of the 3x3 finest tiles under the view, (0, 0) lies outside the mask and is not stored.
  const images = info.relume.layers.relight.images.length;
  assert.equal(fine.length, 8 * images);
  assert.ok(!fine.some((u) => u.endsWith('/0_0.jpg')));
  await context.close();
});

test('a two-finger pinch zooms about the point between the fingers', async () => {
  const { context, page } = await openFacePage(browser, server.url, { width: SIZE, height: SIZE, touch: true });
  const cdp = await context.newCDPSession(page);
  const touch = (type, points) => cdp.send('Input.dispatchTouchEvent', {
    type, touchPoints: points.map(([x, y], id) => ({ x, y, id })),
  });
  const before = await page.evaluate(() => window.viewer.view);
  await touch('touchStart', [[100, 80], [140, 80]]);
  for (let k = 1; k <= 10; k++) await touch('touchMove', [[100 - 4 * k, 80], [140 + 4 * k, 80]]);
  await touch('touchEnd', []);
  const view = await page.evaluate(async () => { await window.viewer.whenIdle(); return window.viewer.view; });
  assert.ok(Math.abs(view.zoom / before.zoom - 120 / 40) < 0.05, `zoom ${view.zoom}`);
  // The image point that was under (120, 80) at fit (one image px per CSS px) is still there.
  const under = await page.evaluate(() => window.viewer.camera.screenToImage([120, 80]));
  assert.ok(Math.hypot(under[0] - 120, under[1] - 80) < 1.5, `moved to ${under}`);
  assert.ok(Math.abs(view.rotation) < 1e-6 || Math.abs(view.rotation - 360) < 1e-6);
  const action = await page.evaluate(() => getComputedStyle(document.querySelector('canvas')).touchAction);
  assert.equal(action, 'none');
  await context.close();
});

test('a missing or corrupt tile leaves its ancestor drawn, raises one error, and loads once repaired', async () => {
  const broken = join(work, 'broken.face');
  relume('build', join(work, 'coin'), '--out', broken, '--tile-size', TILE);
  const level = JSON.parse(readFileSync(join(broken, 'info.json'))).relume.levels.at(-1).level;
  const missing = join(broken, 'plane_0_files', String(level), '3_3.jpg');
  const corrupt = join(broken, 'plane_4_files', String(level), '4_4.jpg');
  const good = [readFileSync(missing), readFileSync(corrupt)];
  unlinkSync(missing); // 404
  writeFileSync(corrupt, 'not a jpeg'); // garbage
  const brokenServer = await serve(broken);
  try {
    const context = await browser.newContext({ viewport: { width: SIZE, height: SIZE } });
    const page = await context.newPage();
    await page.addInitScript(() => {
      window.relumeErrors = [];
      addEventListener('DOMContentLoaded', () => {
        const wait = setInterval(() => {
          if (!window.viewer) return;
          clearInterval(wait);
          window.viewer.on('error', (e) => window.relumeErrors.push(e));
        });
      });
    });
    await page.goto(brokenServer.url);
    await page.waitForFunction(() => window.viewer?.face);
    // Everything else arrives; the two tiles are retried, so the viewer stalls rather than idles.
    await page.waitForFunction(() => window.viewer.stalled, null, { timeout: 15000 });
    const errors = await page.evaluate(() => window.relumeErrors);
    assert.equal(errors.length, 2, JSON.stringify(errors));
    // Relume's levels start at 1x1 px, so a level's index is its number.
    assert.deepEqual(errors.map((e) => e.tile).sort(), [`relight:${level}/3_3`, `relight:${level}/4_4`]);
    assert.equal(await page.isVisible('.relume-notice'), true);
    const { data } = await canvasPixels(page);
    for (const [x, y] of [[3 * TILE + 16, 3 * TILE + 16], [4 * TILE + 16, 4 * TILE + 16]]) {
      const i = 4 * (y * SIZE + x);
      assert.equal(data[i + 3], 255, `hole at ${x}, ${y}`);
      assert.ok(data[i] + data[i + 1] + data[i + 2] > 30, `black at ${x}, ${y}`);
    }
    writeFileSync(missing, good[0]);
    writeFileSync(corrupt, good[1]);
    await page.evaluate(() => window.viewer.whenIdle()); // within a back-off step (8 s), without input
    assert.equal(await page.isVisible('.relume-notice'), false);
    assert.equal((await page.evaluate(() => window.relumeErrors)).length, 2);
    await context.close();
  } finally {
    brokenServer.stop();
  }
});

test('a manifest with any numeric field broken shows a message within 2 s of a sound one\'s opening, names the field, and the page answers', async () => {
  const info = JSON.parse(readFileSync(join(face, 'info.json')));
  const fields = {
    width: (i, v) => { i.width = v; }, height: (i, v) => { i.height = v; },
    'relume.tile_size': (i, v) => { i.relume.tile_size = v; }, 'relume.overlap': (i, v) => { i.relume.overlap = v; },
    'relume.theta_max': (i, v) => { i.relume.theta_max = v; },
    'relume.levels[3].level': (i, v) => { i.relume.levels[3].level = v; },
    'relume.levels[7].width': (i, v) => { i.relume.levels[7].width = v; },
    'relume.layers.relight.scale[2]': (i, v) => { i.relume.layers.relight.scale[2] = v; },
  };
  const values = { zero: 0, negative: -5, huge: 1e300, text: '32' };
  const fine = { 'relume.overlap': ['zero'], 'relume.layers.relight.scale[2]': ['zero', 'negative'] }; // no overlap, a constant plane
  const context = await browser.newContext({ viewport: { width: 200, height: 200 } });
  const page = await context.newPage();
  await page.goto(server.url); // the viewer's modules and shaders in the cache: what follows times the manifest
  await page.waitForFunction(() => window.viewer?.face);
  const opening = Date.now(); // the bound: 2 s beyond a sound manifest's opening, timed the same way
  await page.goto(server.url, { waitUntil: 'commit' }).then(() => page.waitForFunction(() => window.viewer?.face));
  const limit = 2000 + (Date.now() - opening);
  const logged = [];
  page.on('console', (m) => logged.push(m.text()));
  let cases = 0;
  for (const [field, set] of Object.entries(fields)) {
    for (const [kind, value] of Object.entries(values)) {
      if (fine[field]?.includes(kind)) continue;
      const broken = structuredClone(info);
      set(broken, value);
      const name = `broken-${cases++}.json`;
      writeFileSync(join(face, name), JSON.stringify(broken));
      logged.length = 0;
      const start = Date.now();
      await page.goto(`${server.url}?face=face/${name}`, { waitUntil: 'commit' });
      await page.waitForFunction(() => document.querySelector('.relume-message')?.textContent, null, { timeout: limit });
      assert.ok(Date.now() - start < limit, `${field} ${kind}: ${Date.now() - start} ms (limit ${limit} ms)`);
      assert.equal(await page.textContent('.relume-message'), 'This image cannot be shown right now.');
      const answer = await Promise.race([page.evaluate(() => 1), new Promise((r) => setTimeout(() => r('no answer'), 1000))]);
      assert.equal(answer, 1, `${field} ${kind}: the page does not answer`);
      await page.waitForFunction(() => true); // the console message of the failure has been delivered
      assert.ok(logged.some((t) => t.includes(`${name}: ${field} must be`)), `${field} ${kind}: ${logged.join(' | ')}`);
    }
  }
  assert.equal(cases, Object.keys(fields).length * 4 - 3);
  await context.close();
});

test('without WebGL2 the viewer says so on screen', async () => {
  const context = await browser.newContext({ viewport: { width: SIZE, height: SIZE } });
  const page = await context.newPage();
  await page.addInitScript(() => {
    const original = HTMLCanvasElement.prototype.getContext;
    HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
      return kind === 'webgl2' ? null : original.call(this, kind, ...rest);
    };
  });
  await page.goto(server.url);
  await page.waitForFunction(() => document.querySelector('.relume-message')?.textContent);
  assert.match(await page.textContent('.relume-message'), /needs WebGL2/);
  await context.close();
});

test('the keyboard moves the light, zooms, rotates with the light fixed on screen, and resets', async () => {
  const { context, page } = await openFacePage(browser, server.url, { width: SIZE, height: SIZE });
  await page.focus('.relume-viewer');
  const state = () => page.evaluate(() => ({ light: window.viewer.light, view: window.viewer.view }));
  const start = await state();
  await page.keyboard.press('ArrowRight');
  const moved = await state();
  assert.ok(moved.light[0] > start.light[0] + 0.02, `${moved.light} after ArrowRight from ${start.light}`);
  await page.keyboard.press('+');
  assert.ok((await state()).view.zoom > 1.2);
  await page.keyboard.press('r');
  const turned = await state();
  assert.equal(turned.view.rotation, 15);
  // The object-space light turned with the coin, so on screen it did not move.
  const a = (15 * Math.PI) / 180;
  const screen = [Math.cos(-a) * turned.light[0] - Math.sin(-a) * turned.light[1],
    Math.sin(-a) * turned.light[0] + Math.cos(-a) * turned.light[1]];
  assert.ok(Math.abs(screen[0] - moved.light[0]) < 1e-9 && Math.abs(screen[1] - moved.light[1]) < 1e-9);
  await page.keyboard.press('0');
  const reset = await state();
  assert.deepEqual(reset.view, start.view);
  reset.light.forEach((v, i) => assert.ok(Math.abs(v - start.light[i]) < 1e-12));
  await context.close();
});

test('the wheel zooms at the cursor, and an idle viewer draws nothing', async () => {
  const { context, page } = await openFacePage(browser, server.url, { width: SIZE, height: SIZE });
  const before = await page.evaluate(() => window.viewer.camera.screenToImage([60, 190]));
  await page.mouse.move(60, 190);
  await page.mouse.wheel(0, -300);
  const after = await page.evaluate(async () => {
    await window.viewer.whenIdle();
    return { under: window.viewer.camera.screenToImage([60, 190]), zoom: window.viewer.view.zoom };
  });
  assert.ok(after.zoom > 1.2, `zoom ${after.zoom}`);
  assert.ok(Math.hypot(after.under[0] - before[0], after.under[1] - before[1]) < 1e-6);
  const frames = await page.evaluate(async () => {
    let count = 0;
    const draw = window.viewer.renderer.draw.bind(window.viewer.renderer);
    window.viewer.renderer.draw = (frame) => { count += 1; draw(frame); };
    await new Promise((r) => setTimeout(r, 500));
    return count;
  });
  assert.equal(frames, 0);
  await context.close();
});

test('a drag that starts on an overlay moves the light; a double tap zooms in', async () => {
  const { context, page } = await openFacePage(browser, server.url, { width: SIZE, height: SIZE, touch: true });
  await page.evaluate(() => {
    const button = document.createElement('button');
    button.textContent = 'hotspot';
    Object.assign(button.style, { position: 'absolute', left: '100px', top: '100px', width: '56px', height: '56px' });
    window.viewer.overlay.appendChild(button);
  });
  const start = await page.evaluate(() => window.viewer.light);
  await page.mouse.move(128, 128);
  await page.mouse.down();
  await page.mouse.move(40, 200, { steps: 6 });
  await page.mouse.up();
  const light = await page.evaluate(() => window.viewer.light);
  assert.ok(light[0] < -0.5 && light[1] < -0.4, `light ${light} (from ${start})`);
  const cdp = await context.newCDPSession(page);
  // the taps' own times, 0.1 s apart: on a loaded machine two dispatches can land past the 300 ms a double tap allows
  for (const t of [0, 0.1].map((d) => Date.now() / 1000 + d)) {
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x: 200, y: 60, id: 0 }], timestamp: t });
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [], timestamp: t + 0.02 });
  }
  const view = await page.evaluate(() => window.viewer.view);
  assert.ok(Math.abs(view.zoom - 2) < 1e-9, `zoom ${view.zoom}`);
  await context.close();
});
