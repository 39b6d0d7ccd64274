// Kiosk benchmarks in headless Chromium at 1920x1080, printed as Markdown.
//
//   node tools/bench-kiosk.mjs SITE [COIN]       time and bytes from opening a coin to its
//                                                first fully drawn view (SITE from `relume site`
//                                                or `relume demo`), fresh context per run
//   node tools/bench-kiosk.mjs --hotspots SITE [CHANGES [COUNT,...]]
//                                                main-thread ms per view change (each a pan, a
//                                                zoom and a turn) on faces with 10, 1,000 and
//                                                50,000 hotspots (or the COUNTs of them; CHANGES
//                                                changes each, default 30); makes SITE first
//                                                when it does not exist
//
// The second measures the renderer's main thread (Chrome's TaskDuration
// metric: script, style, layout, paint: what keeps a kiosk from answering a
// touch) over a series of view changes, each given two frames, after a
// warm-up pass over the same views (tiles cached). Wall time is not shown: on
// a machine without a GPU it is the software WebGL frame's.

import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { launch, relume, serve } from '../tests/browser/harness.mjs';

const RUNS = 5;
const HOTSPOTS = [10, 1000, 50000];
const args = process.argv.slice(2);
const hotspots = args[0] === '--hotspots';
const [site, coin = 'aurelia'] = hotspots ? args.slice(1) : args;
const CHANGES = Number(hotspots && args[2]) || 30;
const COUNTS = hotspots && args[3] ? args[3].split(',').map(Number) : HOTSPOTS;
if (!site) {
  console.error('usage: node tools/bench-kiosk.mjs SITE [COIN] | --hotspots SITE [CHANGES [COUNT,...]]');
  process.exit(2);
}
if (hotspots && !existsSync(site)) makeHotspotSite(site);
const server = await serve(site);
const browser = await launch();
const date = new Date().toISOString().slice(0, 10);
if (hotspots) await viewChanges();
else await openCoin();
await browser.close();
server.stop();

async function openCoin() {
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
  const median = (key) => [...rows.map((r) => r[key])].sort((a, b) => a - b)[Math.floor(rows.length / 2)];
  console.log(`node tools/bench-kiosk.mjs ${site} ${coin} (${date}), 1920x1080, fresh context per run\n`);
  console.log('| run | ms to the first fully drawn view | requests | of which tiles | bytes |\n|---|---|---|---|---|');
  rows.forEach((r, i) => console.log(`| ${i + 1} | ${r.ms.toFixed(0)} | ${r.requests} | ${r.tiles} | ${r.bytes.toLocaleString('en')} |`));
  console.log(`| median | ${median('ms').toFixed(0)} | ${median('requests')} | ${median('tiles')} | ${median('bytes').toLocaleString('en')} |`);
}

async function viewChanges() {
  console.log(`node tools/bench-kiosk.mjs --hotspots ${site} ${CHANGES} ${COUNTS.join(',')} (${date}), 1920x1080\n`);
  console.log('| hotspots on the face | buttons on screen | main-thread ms per view change | of which style and layout |\n|---|---|---|---|');
  for (const count of COUNTS) {
    const context = await browser.newContext({ viewport: { width: 1920, height: 1080 }, deviceScaleFactor: 1 });
    const page = await context.newPage();
    const cdp = await context.newCDPSession(page);
    await cdp.send('Performance.enable');
    await page.goto(`${server.url}?website#/coin/c${count}/obverse`);
    await page.waitForFunction(() => window.relume?.viewer.face && document.querySelector('.hotspot'));
    await page.evaluate(() => window.relume.viewer.whenIdle());
    await page.evaluate(changeViews, CHANGES); // warm-up: the tiles of these views in the cache
    await page.evaluate(() => window.relume.viewer.whenIdle());
    const before = await metrics(cdp);
    await page.evaluate(changeViews, CHANGES);
    const after = await metrics(cdp);
    const per = (key) => (1000 * (after[key] - before[key])) / CHANGES;
    const buttons = await page.evaluate(() => document.querySelectorAll('.hotspot').length);
    console.log(`| ${count.toLocaleString('en')} | ${buttons.toLocaleString('en')} | ${per('TaskDuration').toFixed(2)} | ${(per('RecalcStyleDuration') + per('LayoutDuration')).toFixed(2)} |`);
    await context.close();
  }
}

async function metrics(cdp) {
  const { metrics: list } = await cdp.send('Performance.getMetrics');
  return Object.fromEntries(list.map((m) => [m.name, m.value]));
}

/** In the page: `n` view changes (pans, zooms, turns about the fit view), two frames each. */
async function changeViews(n) {
  const viewer = window.relume.viewer;
  const { width, height } = viewer.face;
  const frame = () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
  for (let k = 0; k < n; k++) {
    const a = (2 * Math.PI * k) / n;
    viewer.setView({
      zoom: 1.15 + 0.15 * Math.sin(3 * a),
      center: [width / 2 + 0.1 * width * Math.cos(a), height / 2 + 0.1 * height * Math.sin(a)],
      rotation: 10 * Math.sin(2 * a),
    });
    await frame();
  }
}

/** A site with one coin per count in HOTSPOTS, its face carrying that many hotspots on a grid. */
function makeHotspotSite(out) {
  const content = `${out}-content`;
  mkdirSync(content, { recursive: true });
  const size = 512;
  relume('synth', join(content, 'stack'), '--size', size, '--lights', 16, '--test-lights', 0);
  const text = (tag, value) => `<${tag} xml:lang="en">${value}</${tag}>`;
  const coins = HOTSPOTS.map((count) => {
    const side = Math.ceil(Math.sqrt(count));
    const step = (size - 8) / side;
    const spots = Array.from({ length: count }, (_, k) => {
      const [x, y] = [4 + step * ((k % side) + 0.5), 4 + step * (Math.floor(k / side) + 0.5)];
      const r = Math.max(0.5, Math.min(20, step / 3));
      return `<hotspot id="c${count}-${k}"><circle x="${x.toFixed(2)}" y="${y.toFixed(2)}" r="${r.toFixed(2)}"/>`
        + `${text('title', `Spot ${k}`)}<story xml:lang="en"><p>Spot ${k}.</p></story></hotspot>`;
    }).join('\n');
    return `<coin id="c${count}" categories="all">${text('name', `${count} hotspots`)}${text('date', 'now')}${text('mint', 'bench')}`
      + `${text('material', 'pixels')}<weight unit="g">1</weight><diameter unit="mm">20</diameter>`
      + `<description xml:lang="en"><p>A face with ${count} hotspots.</p></description>${text('credits', 'relume synth')}`
      + `<face side="obverse"><source stack="stack"/>\n${spots}\n</face></coin>`;
  });
  writeFileSync(join(content, 'collection.xml'), `<?xml version="1.0" encoding="UTF-8"?>
<collection version="1" default-language="en">
  ${text('title', 'Hotspot benchmark')}<introduction xml:lang="en"><p>Faces with many hotspots.</p></introduction>
  <settings><languages>en</languages><mode>website</mode><idle timeout="600" countdown="5"/><featured coins="c10"/></settings>
  <categories><category id="all">${text('name', 'All')}</category></categories>
  <coins>
${coins.join('\n')}
  </coins>
</collection>
`);
  relume('site', join(content, 'collection.xml'), '--out', out);
}
