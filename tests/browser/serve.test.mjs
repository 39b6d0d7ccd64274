// `relume serve` in Debian's Chromium: a curator's SVG opened by itself runs no script, and a
// <video> seeks through byte ranges.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { PYTHON, launch, serve, tempDir } from './harness.mjs';

let work;
let browser;
let server;

// What the script would do if it ran: a title, a console line, and the same from an event handler.
const SVG = `<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64" onload="console.log('svg-handler-ran')">
  <rect width="64" height="64" fill="teal"/>
  <script>document.title = 'svg-script-ran'; console.log('svg-script-ran');</script>
</svg>`;

// Ten seconds of 64x48 VP8 at 10 frames per second, written by OpenCV (a dependency of the builder).
const VIDEO = `import sys, cv2, numpy as np
out = cv2.VideoWriter(sys.argv[1], cv2.VideoWriter_fourcc(*"VP80"), 10, (64, 48))
for i in range(100):
    out.write(np.full((48, 64, 3), (i * 2) % 256, np.uint8))
out.release()`;

before(async () => {
  work = tempDir('relume-serve-');
  writeFileSync(join(work, 'drawing.svg'), SVG);
  writeFileSync(join(work, 'gallery.html'), '<!doctype html><img src="drawing.svg" width="64" height="64">');
  writeFileSync(join(work, 'player.html'), '<!doctype html><video src="clip.webm" preload="auto" muted></video>');
  const made = spawnSync(PYTHON, ['-c', VIDEO, join(work, 'clip.webm')], { encoding: 'utf8' });
  if (made.status !== 0) throw new Error(made.stderr);
  browser = await launch();
  server = await serve(work);
});

after(async () => {
  await browser?.close();
  server?.stop();
  rmSync(work, { recursive: true, force: true });
});

/** Open `url` and report whether the SVG's script or handler ran. */
async function scriptRan(page, url) {
  const said = [];
  page.on('console', (m) => said.push(m.text()));
  await page.goto(url);
  await page.waitForTimeout(500); // the load event, and any console line after it
  const title = await page.evaluate(() => document.title);
  return title === 'svg-script-ran' || said.some((t) => t.includes('-ran'));
}

test('an SVG opened by itself runs no script, and still shows as an image in a page', async () => {
  const context = await browser.newContext();
  const page = await context.newPage();
  assert.equal(await scriptRan(page, `${server.url}drawing.svg`), false);
  // The control: the same bytes without the server's headers do run it, so the check above can see it.
  await page.route('**/unprotected.svg', (route) => route.fulfill({ contentType: 'image/svg+xml', body: SVG }));
  assert.equal(await scriptRan(page, `${server.url}unprotected.svg`), true);
  // As the kiosk shows a curator's image: an <img>, drawn (its teal square).
  await page.goto(`${server.url}gallery.html`);
  const pixel = await page.evaluate(async () => {
    const img = document.querySelector('img');
    await img.decode();
    const canvas = Object.assign(document.createElement('canvas'), { width: 64, height: 64 });
    const context2d = canvas.getContext('2d');
    context2d.drawImage(img, 0, 0, 64, 64);
    return [...context2d.getImageData(32, 32, 1, 1).data];
  });
  assert.deepEqual(pixel, [0, 128, 128, 255]);
  await context.close();
});

test('a video seeks, fetched by byte ranges', async () => {
  const context = await browser.newContext();
  const page = await context.newPage();
  const statuses = [];
  page.on('response', (r) => { if (r.url().endsWith('clip.webm')) statuses.push(r.status()); });
  await page.goto(`${server.url}player.html`);
  const seeked = await page.evaluate(() => new Promise((resolve, reject) => {
    const video = document.querySelector('video');
    const timer = setTimeout(() => reject(new Error(`no seek: readyState ${video.readyState}`)), 20000);
    const seek = () => {
      video.addEventListener('seeked', () => {
        clearTimeout(timer);
        const ranges = video.seekable;
        resolve({ time: video.currentTime, duration: video.duration, seekableEnd: ranges.length ? ranges.end(0) : 0 });
      }, { once: true });
      video.currentTime = 7;
    };
    if (video.readyState >= 1) seek(); else video.addEventListener('loadedmetadata', seek, { once: true });
    video.addEventListener('error', () => reject(new Error(`video error ${video.error?.code}`)));
  }));
  assert.ok(Math.abs(seeked.time - 7) < 0.5, JSON.stringify(seeked));
  assert.ok(seeked.seekableEnd > 9, JSON.stringify(seeked));
  assert.ok(statuses.includes(206), `responses: ${statuses}`);
  // A range asked for by the page itself: exactly those bytes.
  const part = await page.evaluate(async () => {
    const r = await fetch('clip.webm', { headers: { Range: 'bytes=10-19' } });
    return { status: r.status, range: r.headers.get('Content-Range'), bytes: [...new Uint8Array(await r.arrayBuffer())] };
  });
  const whole = readFileSync(join(work, 'clip.webm'));
  assert.equal(part.status, 206);
  assert.equal(part.range, `bytes 10-19/${whole.length}`);
  assert.deepEqual(part.bytes, [...whole.subarray(10, 20)]);
  await context.close();
});
