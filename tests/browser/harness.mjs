// Shared set-up of the browser tests: Debian's Chromium through
// playwright-core (WebGL2 on SwiftShader), and `relume serve` in a child process.

import { spawn, spawnSync } from 'node:child_process';
import { after, afterEach, before } from 'node:test';
import assert from 'node:assert/strict';
import { cpSync, existsSync, mkdtempSync, readFileSync, renameSync, rmSync, unlinkSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

import { chromium } from 'playwright-core';

export const ROOT = new URL('../../', import.meta.url).pathname;
export const PYTHON = process.env.RELUME_PYTHON ?? join(ROOT, '.venv/bin/python');

const browsers = [];

export async function launch() {
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--no-sandbox'],
  });
  browsers.push(browser);
  return browser;
}

// A test that fails before closing its pages would leave them running (an
// attract loop drawing every frame) and starve the tests after it.
afterEach(async () => {
  for (const browser of browsers.filter((b) => b.isConnected())) {
    await Promise.all(browser.contexts().map((context) => context.close()));
  }
});

/** Run the relume command line; throws with its stderr if it fails. */
export function relume(...args) {
  const result = spawnSync(PYTHON, ['-m', 'relume', ...args.map(String)], { encoding: 'utf8', cwd: ROOT });
  if (result.status !== 0) throw new Error(`relume ${args.join(' ')}: ${result.stderr}`);
  return result.stdout;
}

/**
 * The test collection (tests/conftest.py's make_collection) in `folder`; returns its XML's path.
 * themed: with conftest's add_theme and add_media (the museum's look, media on the collection, a category, a coin).
 */
export function makeCollection(folder, { themed = false } = {}) {
  cpSync(cached(themed, 'content'), folder, { recursive: true });
  return join(folder, 'collection.xml');
}

/** The test collection in `work`/content and its site built by `relume site` in `work`/site (makeCollection's options). */
export function makeSite(work, { themed = false } = {}) {
  makeCollection(join(work, 'content'), { themed });
  cpSync(cached(themed, 'site'), join(work, 'site'), { recursive: true });
}

/**
 * The folder `part` ('content' or 'site') of the test collection, `themed` or not: made once for a run of
 * `npm test`, whose files share RELUME_TEST_SITES (package.json), and copied by each file (its tests may write
 * into theirs); made afresh in a file run on its own.
 */
function cached(themed, part) {
  const root = process.env.RELUME_TEST_SITES ?? (ownCache ??= tempDir('relume-collection-'));
  const made = join(root, themed ? 'themed' : 'plain');
  if (!existsSync(join(made, 'site'))) {
    const building = mkdtempSync(join(root, 'building-'));
    const dress = themed ? 'from conftest import add_media, add_theme; add_media(add_theme(xml)); ' : '';
    const synth = spawnSync(PYTHON, ['-c',
      `import sys; sys.path.insert(0, "tests"); from conftest import make_collection; xml = make_collection(sys.argv[1]); ${dress}`,
      join(building, 'content')], { cwd: ROOT, encoding: 'utf8' });
    if (synth.status !== 0) throw new Error(synth.stderr);
    relume('site', join(building, 'content', 'collection.xml'), '--out', join(building, 'site'));
    renameSync(building, made); // whole or not at all
  }
  return join(made, part);
}

let ownCache = null;
after(() => ownCache && rmSync(ownCache, { recursive: true, force: true }));

export function tempDir(prefix = 'relume-browser-') {
  return mkdtempSync(join(tmpdir(), prefix));
}

let worker = null;

/**
 * Run the relume command line in the file's one worker process (relume_worker.py), started on first use;
 * resolves to its stdout, rejects with its stderr if it fails. For calls made many times, such as renders.
 */
export function relumeInWorker(...args) {
  worker ??= startWorker();
  return new Promise((resolve, reject) => {
    worker.waiting.push((answer) => (answer.status === 0 ? resolve(answer.stdout)
      : reject(new Error(`relume ${args.join(' ')}: ${answer.stderr}`))));
    worker.child.stdin.write(`${JSON.stringify(args.map(String))}\n`);
  });
}

function startWorker() {
  const child = spawn(PYTHON, [join(ROOT, 'tests/browser/relume_worker.py')], { cwd: ROOT, stdio: ['pipe', 'pipe', 'inherit'] });
  const started = { child, waiting: [] };
  let buffer = '';
  child.stdout.on('data', (d) => {
    buffer += d;
    for (let end = buffer.indexOf('\n'); end >= 0; end = buffer.indexOf('\n')) {
      started.waiting.shift()(JSON.parse(buffer.slice(0, end)));
      buffer = buffer.slice(end + 1);
    }
  });
  child.on('exit', (code) => {
    for (const answer of started.waiting.splice(0)) answer({ status: code ?? 1, stdout: '', stderr: 'the worker ended' });
  });
  return started;
}

after(() => worker?.child.kill());

/** Start `relume serve PATH` on a free port; resolves to {url, stop()}. */
export function serve(path) {
  const child = spawn(PYTHON, ['-m', 'relume', 'serve', path, '--port', '0'], { cwd: ROOT });
  return new Promise((resolve, reject) => {
    let out = '';
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/at (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) resolve({ url: m[1], stop: () => child.kill() });
    });
    child.on('exit', (code) => reject(new Error(`relume serve exited ${code}: ${out}`)));
  });
}

/** Start `relume edit XML --site SITE` on a free port; resolves to {url (with its token), stop()}. */
export function edit(xml, site) {
  const child = spawn(PYTHON, ['-m', 'relume', 'edit', xml, '--port', '0', '--site', site], { cwd: ROOT });
  return new Promise((resolve, reject) => {
    let out = '';
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/^(http:\/\/127\.0\.0\.1:\d+\/editor\/\?token=[\w-]+)$/m);
      if (m) resolve({ url: m[1], stop: () => child.kill() });
    });
    child.stderr.on('data', (d) => { out += d; });
    child.on('exit', (code) => reject(new Error(`relume edit exited ${code}: ${out}`)));
  });
}

/** Open the face page at a given CSS size; resolves once the viewer is idle. */
export async function openFacePage(browser, url, { width = 512, height = 512, query = '', touch = false } = {}) {
  const context = await browser.newContext({ viewport: { width, height }, deviceScaleFactor: 1, hasTouch: touch });
  const page = await context.newPage();
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${url}${query}`);
  await page.waitForFunction(() => window.viewer?.face);
  await page.evaluate(() => window.viewer.whenIdle());
  return { context, page, requests, errors };
}

/** The canvas pixels as {width, height, data (RGBA bytes)}. */
export async function canvasPixels(page) {
  const { width, height, data } = await page.evaluate(() => {
    const canvas = document.querySelector('canvas');
    const gl = canvas.getContext('webgl2');
    const pixels = new Uint8Array(canvas.width * canvas.height * 4);
    gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    return { width: canvas.width, height: canvas.height, data: Array.from(pixels) };
  });
  // readPixels is bottom-up: flip to rows top to bottom, as images are.
  const flipped = new Uint8Array(data.length);
  const row = width * 4;
  for (let y = 0; y < height; y++) flipped.set(data.slice((height - 1 - y) * row, (height - y) * row), y * row);
  return { width, height, data: flipped };
}


/**
 * The test collection built by `relume site`, served, and a browser, for the
 * tests of one file: made before they run and removed after. Returns an
 * object whose `work`, `browser` and `server` ({url, stop}) are set by then.
 * options: makeCollection's.
 */
export function testSite(prefix, options = {}) {
  const site = {};
  before(async () => {
    site.work = tempDir(prefix);
    makeSite(site.work, options);
    site.browser = await launch();
    site.server = await serve(join(site.work, 'site'));
  });
  after(async () => {
    await site.browser?.close();
    site.server?.stop();
    rmSync(site.work, { recursive: true, force: true });
  });
  return site;
}

/**
 * PSNR (dB) of the page's canvas against `relume render` of `target.face` (served by `target.server`) at
 * `light` in `mode` (`extra`: more of its arguments, e.g. --level N, --layer NAME), over the pixels both
 * cover, and how many those are.
 */
export async function renderPsnr(page, light, mode, target, params = {}, extra = [], band = null) {
  const reference = join(target.face, `reference-${Date.now()}.png`);
  const given = Object.entries(params).flatMap(([key, value]) => ['--param', `${key}=${value}`]);
  await relumeInWorker('render', target.face, '--light', ...light, '--mode', mode, ...given, ...extra,
    ...(band ? ['--band', band] : []), '-o', reference);
  try {
    const result = await pagePsnr(page, reference, true);
    assert.equal(result.uncovered, -1, `pixel ${result.uncovered} covered by the face but not drawn`);
    return result;
  } finally {
    unlinkSync(reference);
  }
}

/**
 * PSNR (dB) of the canvas against the PNG at `png`, computed in the page (millions of samples never
 * cross to node): over the pixels the PNG covers (alpha 255) when `covered`, else over every pixel.
 * Returns {psnr, pixels, uncovered: the first covered pixel the canvas left undrawn, or -1}.
 */
export async function pagePsnr(page, png, covered) {
  const result = await page.evaluate(async ({ base64, covered }) => {
    const canvas = document.querySelector('canvas');
    const gl = canvas.getContext('webgl2');
    const { width, height } = canvas;
    const ours = new Uint8Array(width * height * 4);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, ours);
    const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
    const bitmap = await createImageBitmap(new Blob([bytes]), { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });
    if (bitmap.width !== width || bitmap.height !== height) return { size: `${bitmap.width}x${bitmap.height} against ${width}x${height}` };
    const drawn = new OffscreenCanvas(width, height).getContext('2d');
    drawn.drawImage(bitmap, 0, 0);
    const theirs = drawn.getImageData(0, 0, width, height).data;
    let sum = 0;
    let count = 0;
    let uncovered = -1;
    for (let y = 0; y < height; y++) {
      for (let x = 0; x < width; x++) {
        const i = (y * width + x) * 4;
        const j = ((height - 1 - y) * width + x) * 4; // readPixels is bottom-up
        if (covered && theirs[i + 3] !== 255) continue;
        if (covered && ours[j + 3] !== 255 && uncovered < 0) uncovered = i / 4;
        for (let c = 0; c < 3; c++) sum += (ours[j + c] - theirs[i + c]) ** 2;
        count += 3;
      }
    }
    const mse = sum / count;
    return { psnr: mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse), pixels: count / 3, uncovered };
  }, { base64: readFileSync(png).toString('base64'), covered });
  assert.equal(result.size, undefined, `canvas and ${png} differ in size`);
  return result;
}
