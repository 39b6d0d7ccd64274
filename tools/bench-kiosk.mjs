// Kiosk benchmark: the time from opening a coin to its first fully drawn
// view, and the bytes transferred for it, in headless Chromium at 1920x1080.
//
//   node tools/bench-kiosk.mjs SITE [COIN]     (SITE from `relume site` or `relume demo`)
//
// Each run is a fresh browser context (nothing cached) that opens the home
// screen, then the coin; prints the runs and their medians as Markdown.

import { launch, serve } from '../tests/browser/harness.mjs';

const RUNS = 5;
const [site, coin = 'aurelia'] = process.argv.slice(2);
if (!site) {
  console.error('usage: node tools/bench-kiosk.mjs SITE [COIN]');
  process.exit(2);
}
const server = await serve(site);
const browser = await launch();
const rows = [];
for (let run = 0; run < RUNS; run++) {
  const context = await browser.newContext({ viewport: { width: 1920, height: 1080 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  await page.goto(`${server.url}?website#/`);
  await page.waitForFunction(() => window.relume);
  const responses = [];
  page.on('response', (r) => responses.push({ url: r.url(), bytes: Number(r.headers()['content-length'] ?? 0) }));
  const ms = await page.evaluate(async (id) => {
    const viewer = window.relume.viewer;
    const t0 = performance.now();
    location.hash = `#/coin/${id}/obverse`;
    while (!viewer.face?.base.includes(`/faces/${id}-obverse/`)) await new Promise((r) => setTimeout(r, 5));
    await viewer.whenIdle();
    return performance.now() - t0;
  }, coin);
  const tiles = responses.filter((r) => r.url.includes('_files/'));
  rows.push({ ms, requests: responses.length, bytes: responses.reduce((s, r) => s + r.bytes, 0), tiles: tiles.length });
  await context.close();
}
await browser.close();
server.stop();

const median = (key) => [...rows.map((r) => r[key])].sort((a, b) => a - b)[Math.floor(rows.length / 2)];
console.log(`node tools/bench-kiosk.mjs ${site} ${coin} (${new Date().toISOString().slice(0, 10)}), 1920x1080, fresh context per run\n`);
console.log('| run | ms to the first fully drawn view | requests | of which tiles | bytes |\n|---|---|---|---|---|');
rows.forEach((r, i) => console.log(`| ${i + 1} | ${r.ms.toFixed(0)} | ${r.requests} | ${r.tiles} | ${r.bytes.toLocaleString('en')} |`));
console.log(`| median | ${median('ms').toFixed(0)} | ${median('requests')} | ${median('tiles')} | ${median('bytes').toLocaleString('en')} |`);
