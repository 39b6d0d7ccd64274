// Faults injected into tile delivery through Playwright's request
// interception: an outage of every tile, random loss of a share of them, and
// the kiosk through an outage. The view must complete by itself once tiles
// can arrive, and the visitor is told, in words, while they cannot.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { rmSync } from 'node:fs';
import { join } from 'node:path';

import { BACKOFF } from '../../web/viewer/loader.js';
import { launch, makeSite, relume, serve, tempDir } from './harness.mjs';

const OUTAGE_MS = 5000;
const VIEW_MS = 300000; // a view not complete by then is stuck: the tests' own bounds are tighter
const SEED = 20240611; // the random loss: change it to explore, keep it to reproduce
let work;
let browser;
let face;
let site;

before(async () => {
  work = tempDir('relume-faults-');
  relume('synth', join(work, 'coin'), '--size', 256, '--lights', 25, '--test-lights', 0);
  relume('build', join(work, 'coin'), '--out', join(work, 'coin.face'), '--tile-size', 32);
  makeSite(work);
  browser = await launch();
  face = await serve(join(work, 'coin.face'));
  site = await serve(join(work, 'site'));
});

after(async () => {
  await browser?.close();
  face?.stop();
  site?.stop();
  rmSync(work, { recursive: true, force: true });
});

const TILES = /_files\//;

/** A page whose viewer's 'stalled' events are logged in window.stalls ({stalled, at: Date.now()}). */
async function pageWithStalls(width, height) {
  const context = await browser.newContext({ viewport: { width, height }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.addInitScript(() => {
    window.stalls = [];
    const wait = setInterval(() => {
      const viewer = window.relume?.viewer ?? window.viewer; // (window.viewer is the face page's div until its script runs)
      if (!viewer?.on) return;
      clearInterval(wait);
      viewer.on('stalled', (e) => window.stalls.push({ stalled: e.stalled, at: Date.now() }));
    });
  });
  return { context, page, errors };
}

/** Milliseconds (Date.now) at which the page's viewer (the kiosk's, for `kiosk`) completes its view; rejects after `ms`. */
function completion(page, ms, kiosk = false) {
  const done = page.evaluate(async (inKiosk) => {
    await (inKiosk ? window.relume.viewer : window.viewer).whenIdle();
    return Date.now();
  }, kiosk);
  let timer;
  const late = new Promise((_, reject) => { timer = setTimeout(() => reject(new Error(`the view did not complete within ${ms} ms`)), ms); });
  return Promise.race([done, late]).finally(() => clearTimeout(timer)); // a timer left would hold the file open till it ran
}

/** Date.now() at which `page`, opening the face page, completes its view. */
async function loaded(page) {
  await page.goto(face.url);
  await page.waitForFunction(() => window.viewer?.face);
  return completion(page, VIEW_MS);
}

/** The loader's back-off, without its jitter, summed over `failures` failed attempts of one image. */
const backoffMs = (failures) => Array.from({ length: failures }, (_, k) => Math.min(BACKOFF.capMs, BACKOFF.firstMs * 2 ** k))
  .reduce((a, b) => a + b, 0);

/** A deterministic coin toss per URL and attempt: mulberry32 seeded by both. */
function lost(url, attempt, share) {
  let h = SEED ^ attempt;
  for (let i = 0; i < url.length; i++) h = Math.imul(h ^ url.charCodeAt(i), 16777619);
  let t = (h += 0x6d2b79f5);
  t = Math.imul(t ^ (t >>> 15), t | 1);
  t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296 < share;
}

test('after a 5 s outage of every tile, the view completes within one back-off and a whole load of the server\'s return, without input; the notice comes and goes', async (t) => {
  const { context, page, errors } = await pageWithStalls(256, 256);
  let down = true;
  let firstRefused = null;
  let firstServed = null;
  await page.route(TILES, (route) => {
    if (!down) {
      firstServed ??= Date.now();
      return route.continue();
    }
    firstRefused ??= Date.now();
    return route.abort('connectionrefused');
  });
  await page.goto(face.url);
  await page.waitForFunction(() => window.viewer?.face);
  await page.waitForFunction(() => document.querySelector('.relume-notice:not([hidden])'), null, { timeout: OUTAGE_MS + 5000 });
  assert.equal(await page.textContent('.relume-notice'), 'Part of the image is still loading');
  const wait = firstRefused + OUTAGE_MS - Date.now();
  if (wait > 0) await page.waitForTimeout(wait);
  down = false;
  const back = Date.now();
  // the next retry is due within the back-off's cap; from the first tile that comes, the others are brought forward.
  // A whole load from the server's return, beside it, is what loading costs on this machine as it is loaded now.
  const whole = await pageWithStalls(256, 256);
  const [wholeDone, done] = await Promise.all([loaded(whole.page), completion(page, VIEW_MS)]);
  t.diagnostic(`outage ${back - firstRefused} ms; after the server came back: first tile asked for ${firstServed - back} ms, view complete ${done - back} ms; a whole load beside it ${wholeDone - back} ms`);
  assert.ok(done - back <= BACKOFF.capMs + wholeDone - back, `${done - back} ms: more than ${BACKOFF.capMs} + ${wholeDone - back} ms`);
  await whole.context.close();
  assert.equal(await page.isVisible('.relume-notice'), false);
  const stalls = await page.evaluate(() => window.stalls);
  assert.deepEqual(stalls.map((s) => s.stalled), [true, false]);
  assert.ok(stalls[0].at < back, 'the notice came during the outage');
  assert.ok(stalls[1].at >= back, 'and went after it');
  assert.deepEqual(errors, []);
  await context.close();
});

test('with 30 % of tile requests lost at random, the view completes within a whole load beside it and the back-off of its most failed image', async (t) => {
  // The reference loads in the same browser at the same time, every tile served:
  // on a machine loaded by other work, both pay the same for it.
  const whole = await pageWithStalls(512, 512);
  await whole.page.route(TILES, (route) => route.continue());
  const { context, page, errors } = await pageWithStalls(512, 512); // 2 px per image px: every tile of the finest level
  const attempts = new Map();
  let refused = 0;
  await page.route(TILES, (route) => {
    const url = route.request().url();
    const attempt = (attempts.get(url) ?? 0) + 1;
    attempts.set(url, attempt);
    if (!lost(url, attempt, 0.3)) return route.continue();
    refused += 1;
    return attempt % 2 ? route.abort('failed') : route.fulfill({ status: 503, body: 'busy' });
  });
  const start = Date.now();
  const [wholeDone, done] = await Promise.all([loaded(whole.page), loaded(page)]);
  const failures = Math.max(...attempts.values()) - 1;
  const wholeMs = wholeDone - start;
  t.diagnostic(`${attempts.size} tile images, ${refused} requests lost (seed ${SEED}), at most ${failures} of one image; `
    + `view complete after ${done - start} ms; the whole load beside it ${wholeMs} ms`);
  assert.ok(refused > 0.2 * attempts.size, `only ${refused} of ${attempts.size} lost`);
  assert.ok(done - start <= wholeMs + backoffMs(failures), `${done - start} ms: more than ${wholeMs} + ${backoffMs(failures)} ms`);
  assert.equal(await page.isVisible('.relume-notice'), false);
  assert.deepEqual(errors, []);
  assert.deepEqual(whole.errors, []);
  await Promise.all([context.close(), whole.context.close()]);
});

test('the kiosk through an outage: the notice in the visitor\'s language, a face that cannot open said in words, and back by itself', async (t) => {
  const { context, page, errors } = await pageWithStalls(1280, 800);
  const logged = [];
  page.on('console', (m) => logged.push(`${m.type()}: ${m.text()}`));
  let down = true;
  await page.route(TILES, (route) => (down ? route.fulfill({ status: 503, body: 'down' }) : route.continue()));
  await page.goto(`${site.url}?idle=600#/coin/alpha/obverse?lang=de`);
  await page.waitForFunction(() => window.relume?.viewer.face);
  await page.waitForFunction(() => document.querySelector('.relume-notice:not([hidden])'), null, { timeout: 10000 });
  assert.equal(await page.textContent('.relume-notice'), 'Ein Teil des Bildes wird noch geladen');
  // No tile has come: no hotspot rings over an empty stage.
  assert.equal(await page.isVisible('.relume-overlay [data-hotspot="alpha-centre"]'), false);
  await page.getByRole('button', { name: 'English' }).click();
  assert.equal(await page.textContent('.relume-notice'), 'Part of the image is still loading');
  // The other coin's manifest cannot be fetched either: the visitor reads why the coin is missing.
  await page.route('**/faces/beta-obverse/info.json', (route) => (down ? route.abort('connectionrefused') : route.continue()));
  await page.getByRole('button', { name: 'Home' }).click();
  await page.getByRole('button', { name: /Second room/ }).click();
  await page.getByRole('button', { name: /Beta coin/ }).click();
  await page.waitForFunction(() => document.querySelector('.relume-message')?.textContent);
  assert.equal(await page.textContent('.relume-message'), "This coin's image cannot be shown right now.");
  assert.equal(await page.isVisible('.relume-notice'), false);
  down = false;
  const back = Date.now();
  await page.waitForFunction(() => window.relume.viewer.face?.base.includes('/faces/beta-obverse/'), null, { timeout: 10000 });
  const done = await completion(page, 10000, true);
  t.diagnostic(`the kiosk reopened the face and completed its view ${done - back} ms after the server came back`);
  assert.equal(await page.isVisible('.relume-overlay [data-hotspot="beta-poly"]'), true);
  assert.equal(await page.textContent('.relume-message'), '');
  assert.ok(logged.some((l) => /^error: Relume: cannot open .*beta-obverse\/info\.json/.test(l)), logged.join('\n'));
  assert.ok(logged.some((l) => /^warning: Relume: tile relight:\S+ failed, retrying: .*HTTP 503/.test(l)), logged.join('\n'));
  assert.deepEqual(errors, []);
  await context.close();
});
