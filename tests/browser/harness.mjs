// Shared set-up of the browser tests: Debian's Chromium through
// playwright-core (WebGL2 on SwiftShader), and `relume serve` in a child process.

import { spawn, spawnSync } from 'node:child_process';
import { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, unlinkSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

import { chromium } from 'playwright-core';

export const ROOT = new URL('../../', import.meta.url).pathname;
export const PYTHON = process.env.RELUME_PYTHON ?? join(ROOT, '.venv/bin/python');

export function launch() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--no-sandbox'],
  });
}

/** Run the relume command line; throws with its stderr if it fails. */
export function relume(...args) {
  const result = spawnSync(PYTHON, ['-m', 'relume', ...args.map(String)], { encoding: 'utf8', cwd: ROOT });
  if (result.status !== 0) throw new Error(`relume ${args.join(' ')}: ${result.stderr}`);
  return result.stdout;
}

/** The test collection (tests/conftest.py's make_collection) in `folder`; returns its XML's path. */
export function makeCollection(folder) {
  const made = spawnSync(PYTHON, ['-c',
    'import sys; sys.path.insert(0, "tests"); from conftest import make_collection; print(make_collection(sys.argv[1]))',
    folder], { cwd: ROOT, encoding: 'utf8' });
  if (made.status !== 0) throw new Error(made.stderr);
  return made.stdout.trim();
}

export function tempDir(prefix = 'relume-browser-') {
  return mkdtempSync(join(tmpdir(), prefix));
}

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
 */
export function testSite(prefix) {
  const site = {};
  before(async () => {
    site.work = tempDir(prefix);
    relume('site', makeCollection(join(site.work, 'content')), '--out', join(site.work, 'site'));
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
  relume('render', target.face, '--light', ...light, '--mode', mode, ...given, ...extra, ...(band ? ['--band', band] : []),
    '-o', reference);
  const ours = await canvasPixels(page);
  const theirs = await page.evaluate(async (url) => {
    const bitmap = await createImageBitmap(await (await fetch(url)).blob(),
      { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const context = canvas.getContext('2d');
    context.drawImage(bitmap, 0, 0);
    return Array.from(context.getImageData(0, 0, bitmap.width, bitmap.height).data);
  }, `${target.server.url}face/${reference.split('/').pop()}`);
  unlinkSync(reference);
  let sum = 0;
  let count = 0;
  for (let i = 0; i < theirs.length; i += 4) {
    if (theirs[i + 3] !== 255) continue;
    assert.equal(ours.data[i + 3], 255, `pixel ${i / 4} covered by the face but not drawn`);
    for (let c = 0; c < 3; c++) sum += (ours.data[i + c] - theirs[i + c]) ** 2;
    count += 3;
  }
  const mse = sum / count;
  return { psnr: mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse), pixels: count / 3 };
}
