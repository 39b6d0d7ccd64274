// Editor benchmark: what one keystroke in a hotspot's title costs in the
// curator's editor, on the test collection grown to N coins (each a copy of
// its beta coin with ten hotspots), in headless Chromium. A keystroke splices
// the XML text, patches the DOM and redraws the texts panel; the tree and the
// outlines follow once typing pauses.
//
//   node tools/bench-editor.mjs [N ...]   (default: 40 400)
//
// Prints Markdown: per size, the collection's bytes, what parsing it and
// reading the kiosk's model from it cost (what each structural edit pays), and
// the median and largest time of 15 keystrokes.

import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { edit, launch, makeCollection } from '../tests/browser/harness.mjs';

const KEYS = 15;
const sizes = process.argv.slice(2).map(Number);
const work = mkdtempSync('/tmp/relume-bench-editor-');
const pristine = readFileSync(makeCollection(join(work, 'content')), 'utf8');
const browser = await launch();
console.log('| coins | hotspots | bytes | parse (ms) | model (ms) | keystroke, median (ms) | keystroke, max (ms) |');
console.log('| --- | --- | --- | --- | --- | --- | --- |');
for (const n of sizes.length ? sizes : [40, 400]) {
  const xml = join(work, 'content', 'collection.xml');
  writeFileSync(xml, grown(pristine, n));
  const editor = await edit(xml, join(work, `site-${n}`));
  const page = await (await browser.newContext({ viewport: { width: 1400, height: 900 } })).newPage();
  await page.goto(`${editor.url}#/coin/alpha/obverse/hotspot/alpha-centre`);
  await page.waitForSelector('.inspector [data-field=title][data-lang=en]');
  const r = await page.evaluate(measure, KEYS);
  console.log(`| ${n + 2} | ${r.hotspots} | ${r.bytes.toLocaleString('en')} | ${r.parse.toFixed(0)} | ${r.model.toFixed(0)} | ${r.median.toFixed(1)} | ${r.max.toFixed(1)} |`);
  await page.context().close();
  editor.stop();
}
await browser.close();
rmSync(work, { recursive: true, force: true });

/** The collection with `n` more coins, copies of beta with ten hotspots each. */
function grown(text, n) {
  const start = text.indexOf('    <coin id="beta"');
  const end = text.indexOf('    </coin>', start) + '    </coin>\n'.length;
  const beta = text.slice(start, end);
  const spot = beta.match(/ {8}<hotspot id="beta-poly">[\s\S]*?<\/hotspot>\n/)[0];
  const copies = Array.from({ length: n }, (_, i) => beta.replace(spot, Array.from({ length: 10 }, (_, k) => spot.replace('beta-poly', `beta-poly-${k}`)).join(''))
    .replaceAll('"beta"', `"beta${i}"`).replaceAll('beta-poly', `beta${i}-poly`)).join('');
  return text.slice(0, end) + copies + text.slice(end);
}

/** In the page: parse and model times of the draft, then KEYS keystrokes into the title field. */
async function measure(keys) {
  const { draft } = window.relumeEditor;
  const { readCollection } = await import('/kiosk/content.js');
  const t0 = performance.now();
  const doc = new DOMParser().parseFromString(draft.text, 'application/xml');
  const t1 = performance.now();
  readCollection(doc);
  const t2 = performance.now();
  const input = document.querySelector('.inspector [data-field=title][data-lang=en]');
  const times = [];
  for (let i = 0; i < keys; i++) {
    input.value += 'x';
    const t = performance.now();
    input.dispatchEvent(new Event('input'));
    times.push(performance.now() - t);
    await new Promise((resolve) => setTimeout(resolve, 30));
  }
  times.sort((a, b) => a - b);
  return { bytes: new TextEncoder().encode(draft.text).length, hotspots: doc.getElementsByTagName('hotspot').length,
    parse: t1 - t0, model: t2 - t1, median: times[keys >> 1], max: times.at(-1) };
}
