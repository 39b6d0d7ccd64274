// The website's study view in Debian's Chromium, on a face of known pixel size
// with an outlier map (relume build --layers od --pixel-size): pick the map,
// probe two points against relume profile, measure a known length, export a
// PNG, and reopen all of it from the link.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { relume, testSite } from './harness.mjs';

const site = testSite('relume-study-');
const PIXEL_MM = 0.04;
const SHOTS = process.env.RELUME_SHOTS;

/** beta's obverse rebuilt with an od map and a pixel size; the website on it. */
async function openStudy(hash = '#/coin/beta/obverse') {
  const context = await site.browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${site.server.url}?website${hash}`);
  await page.waitForFunction(() => window.relume?.viewer?.face);
  await page.evaluate(() => window.relume.viewer.whenIdle());
  await page.locator('details.study summary').click();
  return { context, page, errors };
}

/** Click image point `p` of the face on screen (through the camera, as a visitor's click lands). */
async function clickImage(page, p) {
  const [x, y] = await page.evaluate((at) => {
    const { viewer } = window.relume;
    const box = viewer.container.getBoundingClientRect();
    const [u, v] = viewer.camera.imageToScreen(at);
    return [box.left + u, box.top + v];
  }, p);
  await page.mouse.click(x, y);
}

/** {lx,ly: [r, g, b]} of `relume profile FACE --at X Y --radius 2 --csv`. */
function profileCsv(face, [x, y]) {
  const csv = join(site.work, `profile-${x}-${y}.csv`);
  relume('profile', face, '--at', x, y, '--radius', 2, '-o', join(site.work, 'profile.png'), '--csv', csv);
  const rows = readFileSync(csv, 'utf8').trim().split('\n').slice(1).map((line) => line.split(',').map(Number));
  return rows;
}

test('the study view: pick od, probe two points as relume profile does, measure within 1 %, export, reopen from the link', async (t) => {
  const session = join(site.work, 'mapped');
  relume('synth', session, '--size', 160, '--lights', 25, '--test-lights', 0, '--bands', 'ir');
  const face = join(site.work, 'site', 'faces', 'beta-obverse');
  relume('build', session, '--out', face, '--basis', 'hsh3', '--layers', 'od,lo', '--pixel-size', PIXEL_MM,
    '--band', `ir=${join(session, 'ir')}`);
  const { context, page, errors } = await openStudy();

  // the map: picked by mode and name, its scale written in lights
  await page.locator('details.study select').first().selectOption('map');
  await page.locator('details.study select.maps').selectOption('od');
  await page.evaluate(() => window.relume.viewer.whenIdle());
  assert.deepEqual(await page.evaluate(() => [window.relume.viewer.mode, window.relume.viewer.map]), ['map', 'od']);
  const [low, high] = await page.locator('.study .legend span').allTextContents();
  assert.equal(low, '0');
  assert.ok(Number(high) >= 3 && Number(high) <= 25, `od's scale ends at ${high} lights`);
  assert.match(await page.locator('.study .legend small').textContent(), /lights/);
  assert.ok(await page.locator('.map-legend').isHidden()); // the kiosk's, on its stage: the website's is here

  // the probe: two points, each the face's own rule as relume profile computes it
  const A = [60, 80];
  const B = [100, 55];
  await page.locator('button[data-tool=probe]').click();
  await clickImage(page, A);
  await clickImage(page, B);
  await page.locator('.probe-stat').nth(1).waitFor({ timeout: 30000 });
  // the panel runs on below the fold: the result is brought into view as it comes
  const onScreen = await page.locator('.probe-stat').nth(1).evaluate((row) => {
    const r = row.getBoundingClientRect();
    return document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2)?.closest('.probe-stat') === row;
  });
  assert.ok(onScreen, 'the probe result is off screen');
  const probe = await page.evaluate(() => window.relume.coinScreen.study.marks.marks.probe);
  const shown = await page.locator('.probe-stat').evaluateAll((rows) => rows.map((r) => Number(r.dataset.peakMean)));
  for (const [k, point] of probe.entries()) {
    const expected = profileCsv(face, point);
    const luminance = expected.map(([, , r, g, b]) => 0.299 * r + 0.587 * g + 0.114 * b);
    const ratio = Math.max(...luminance) / (luminance.reduce((a, v) => a + v, 0) / luminance.length);
    t.diagnostic(`probe ${'AB'[k]} at ${point}: peak/mean ${shown[k].toFixed(3)}, relume profile ${ratio.toFixed(3)}`);
    assert.ok(Math.abs(shown[k] - ratio) < 2e-3, `${'AB'[k]}: ${shown[k]} against ${ratio}`);
  }
  assert.ok(await page.locator('canvas.profile-plot').count() === 1);

  // the ruler: 100 px of a face of 0.04 mm a pixel is 4 mm
  await page.locator('button[data-tool=measure]').click();
  await clickImage(page, [30, 120]);
  await clickImage(page, [110, 60]);
  const length = await page.evaluate(() => window.relume.coinScreen.study.marks.rulerLength());
  assert.ok(Math.abs(length - 4) / 4 < 0.01, `measured ${length} mm of 4`);
  assert.match(await page.locator('.ruler-length').textContent(), /4(\.0\d?)?\u00a0mm/);
  const bar = await page.evaluate(() => {
    const { viewer } = window.relume;
    const g = document.querySelector('.scale-bar');
    return { px: Number(g.dataset.px), label: g.textContent, scale: viewer.camera.scale() };
  });
  const barMm = Number(bar.label.replace(/[^\d.]/g, ''));
  assert.ok(Math.abs((bar.px / bar.scale) * PIXEL_MM - barMm) < 1e-6, JSON.stringify(bar)); // the bar is as long as it says
  await page.waitForFunction(() => /ruler=/.test(location.hash) && /probe=/.test(location.hash) && /map=od/.test(location.hash));
  if (SHOTS) await page.screenshot({ path: `${SHOTS}/website-study.png` });

  // the export: the view with its marks, and a caption under it
  const [download] = await Promise.all([page.waitForEvent('download'), page.locator('button[data-tool=export]').click()]);
  assert.equal(download.suggestedFilename(), 'beta-obverse-od.png');
  const png = readFileSync(await download.path());
  const [width, height] = [png.readUInt32BE(16), png.readUInt32BE(20)];
  const canvas = await page.evaluate(() => [window.relume.viewer.canvas.width, window.relume.viewer.canvas.height]);
  assert.equal(width, canvas[0]);
  assert.ok(height >= canvas[1] + 80, `${width}x${height}: the caption under the ${canvas.join('x')} view`);
  if (SHOTS) await download.saveAs(`${SHOTS}/website-study-export.png`);

  // the link reopens the map, the probe points and the ruler
  const hash = await page.evaluate(() => location.hash);
  const again = await openStudy(hash);
  await again.page.locator('.probe-stat').nth(1).waitFor({ timeout: 30000 });
  const reopened = await again.page.evaluate(() => {
    const { viewer, coinScreen } = window.relume;
    return { mode: viewer.mode, map: viewer.map, marks: coinScreen.study.marks.marks, length: coinScreen.study.marks.rulerLength() };
  });
  assert.deepEqual([reopened.mode, reopened.map], ['map', 'od']);
  assert.deepEqual(reopened.marks.probe, probe);
  assert.ok(Math.abs(reopened.length - length) < 1e-9);

  // by keys: Enter takes the point under the centre's cross, Shift+arrow moves the coin 60 px under it
  await again.page.locator('button[data-tool=measure]').click();
  await again.page.locator('.relume-viewer').focus();
  await again.page.keyboard.press('Enter');
  await again.page.keyboard.press('Shift+ArrowLeft');
  await again.page.keyboard.press('Enter');
  const keyed = await again.page.evaluate((mm) => {
    const { viewer, coinScreen } = window.relume;
    return { mm: coinScreen.study.marks.rulerLength(), expected: (60 / viewer.camera.scale()) * mm };
  }, PIXEL_MM);
  assert.ok(Math.abs(keyed.mm - keyed.expected) / keyed.expected < 0.01, JSON.stringify(keyed));

  // a false-colour composite: infrared false colour first, a channel changed, kept by the link
  await again.page.locator('details.study select.bands').selectOption('+composite');
  await again.page.locator('select[data-channel=blue]').selectOption('visible');
  await again.page.evaluate(() => window.relume.viewer.whenIdle());
  assert.deepEqual(await again.page.evaluate(() => window.relume.viewer.composite), ['ir', 'red', 'visible']);
  await again.page.waitForFunction(() => location.hash.includes('composite=ir,red,visible'));
  if (SHOTS) await again.page.screenshot({ path: `${SHOTS}/website-composite.png` });
  const third = await openStudy(await again.page.evaluate(() => location.hash));
  assert.deepEqual(await third.page.evaluate(() => window.relume.viewer.composite), ['ir', 'red', 'visible']);
  assert.equal(await third.page.locator('details.study select.bands').inputValue(), '+composite');
  await third.page.getByRole('button', { name: 'Shine' }).click(); // an enhancement ends the composite
  assert.equal(await third.page.evaluate(() => window.relume.viewer.composite), null);
  await third.context.close();
  assert.deepEqual([...errors, ...again.errors, ...third.errors], []);
  await again.context.close();
  await context.close();
});

test('a probe whose tiles fail to load says so, not that no surface is there, and the next click probes again', async () => {
  const { context, page, errors } = await openStudy();
  let down = true;
  await page.route('**/faces/beta-obverse/plane_*_files/**', (route) => (down ? route.fulfill({ status: 503, body: 'down' }) : route.continue()));
  await page.locator('button[data-tool=probe]').click();
  await clickImage(page, [60, 80]);
  const said = page.locator('.probe-failed');
  await said.waitFor({ timeout: 30000 });
  assert.match(await said.textContent(), /^A \(60, 80\): its tiles did not load/);
  assert.equal(await page.locator('.probe-stat').count(), 0);
  down = false;
  await clickImage(page, [100, 55]);
  await page.locator('.probe-stat').nth(1).waitFor({ timeout: 30000 });
  assert.equal(await said.count(), 0);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the kiosk shows none of it: a study link draws natural light, with no panel and no marks but the scale bar', async () => {
  const context = await site.browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  await page.goto(`${site.server.url}#/coin/alpha/obverse?mode=map&map=od&probe=10,10&ruler=1,1;50,50`);
  await page.waitForFunction(() => window.relume?.viewer?.face);
  await page.evaluate(() => window.relume.viewer.whenIdle());
  assert.equal(await page.evaluate(() => window.relume.viewer.mode), 'relight');
  assert.equal(await page.locator('details.study, .probe-mark, .ruler-mark').count(), 0);
  assert.equal(await page.locator('.study-marks .scale-bar').count(), 1);
  await context.close();
});

test("a curator's show asks the kiosk for a map of a band, and natural light brings visible light back", async () => {
  // beta's obverse has od and an infrared band (the test above built it); its hotspot's show asks for both
  const xml = join(site.work, 'site', 'content', 'collection.xml');
  writeFileSync(xml, readFileSync(xml, 'utf8').replace('<polygon points="30,30 90,30 90,90 30,90"/>',
    '<polygon points="30,30 90,30 90,90 30,90"/><show zoom="1.5" mode="map" layer="od" band="ir"/>'));
  const context = await site.browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${site.server.url}#/coin/beta/obverse/hotspot/beta-poly`);
  await page.waitForFunction(() => window.relume?.viewer?.face);
  await page.getByRole('button', { name: 'Show me' }).click();
  await page.waitForFunction(() => window.relume.viewer.mode === 'map');
  assert.deepEqual(await page.evaluate(() => [window.relume.viewer.map, window.relume.viewer.band]), ['od', 'ir']);
  assert.match(await page.locator('.map-legend').textContent(), /Outlier directions \(IR\)0.*lights/); // what the colours count, of which band
  await page.evaluate(() => window.relume.viewer.whenIdle());
  if (SHOTS) await page.screenshot({ path: `${SHOTS}/kiosk-show-map.png` });
  await page.getByRole('button', { name: 'Close' }).click();
  await page.getByRole('button', { name: 'Natural light' }).click();
  assert.deepEqual(await page.evaluate(() => [window.relume.viewer.mode, window.relume.viewer.band]), ['relight', null]);
  assert.ok(await page.locator('.map-legend').isHidden());
  assert.deepEqual(errors, []);
  await context.close();
});
