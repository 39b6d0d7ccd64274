// A kiosk that runs for days, in Chromium, on the test collection: cycle after
// cycle a visitor opens a coin from a category, lets its tiles load, goes back,
// opens another, flips it and goes home; the idle countdown resets the kiosk into
// the attract loop, and a touch ends it. The test starts the countdown itself, as
// the idle timeout would (the timeout is kiosk.test.mjs's): a timeout short enough
// for a quick soak also fired between a busy machine's taps, mid-cycle.
// The page's memory (JS heap after a forced GC, DOM nodes, event listeners,
// through CDP) and the WebGL objects
// alive (counted by wrapping WebGL2's create and delete calls) must stay flat,
// the page must never make a second WebGL context, and nothing may reach the
// console as an error.
//
// RELUME_SOAK_CYCLES sets the number of cycles (default 12, about 5 s each here;
// the tracker's soak is 300: `RELUME_SOAK_CYCLES=300 node --test tests/browser/soak.test.mjs`).
// The figures are printed on every run.

import { test } from 'node:test';
import assert from 'node:assert/strict';

import { testSite } from './harness.mjs';

const site = testSite('relume-soak-');

const CYCLES = Number(process.env.RELUME_SOAK_CYCLES) || 12;
const WARM_UP = Math.min(4, CYCLES - 1); // caches, compiled code and pooled objects settle in the first cycles
const SAMPLES = 20; // measurements after the warm-up, evenly spread
// The bounds a leak would cross. A cycle opens four faces (beta, alpha, alpha's reverse, the attract loop's
// alpha); one never freed keeps a texture or more (a tile and layer each), a viewer's DOM and its face model.
const TEXTURE_SLACK = 2; // the attract loop's face, its tiles still arriving at one mark and not at the other
const NODE_SLACK = 60; // a screen rebuilt at one mark, not yet collected
const LISTENER_SLACK = 10;
// The heap's least-squares slope in bytes a cycle, from the warm-up on: a face model kept per opening makes it
// about 110 KiB; a sound kiosk's stays near 20 KiB in its first tens of cycles, as the browser compiles hot code
// and fills its bounded buffers (performance entries, the session history), then falls to a few KiB.
const HEAP_PER_CYCLE = 64 * 1024;
const LATE_HEAP_PER_CYCLE = 6 * 1024; // over the second half of a run of LONG_RUN cycles or more
const LONG_RUN = 100;

const idle = (page) => page.evaluate(() => window.relume.viewer.whenIdle());

/** Init script: the WebGL2 objects alive (created, not deleted) by kind, and the WebGL contexts made. */
function countWebgl() {
  const live = {};
  const proto = WebGL2RenderingContext.prototype;
  for (const kind of ['Texture', 'Buffer', 'Framebuffer', 'Renderbuffer', 'Program', 'Shader', 'VertexArray']) {
    const objects = new Set();
    live[kind] = objects;
    const create = proto[`create${kind}`];
    const remove = proto[`delete${kind}`];
    proto[`create${kind}`] = function (...args) {
      const made = create.apply(this, args);
      if (made) objects.add(made);
      return made;
    };
    proto[`delete${kind}`] = function (object) {
      objects.delete(object);
      return remove.call(this, object);
    };
  }
  const contexts = new WeakSet();
  let made = 0;
  const getContext = HTMLCanvasElement.prototype.getContext;
  HTMLCanvasElement.prototype.getContext = function (...args) {
    const context = getContext.apply(this, args);
    if (context && /^webgl/.test(args[0]) && !contexts.has(context)) {
      contexts.add(context);
      made += 1;
    }
    return context;
  };
  window.webglCounts = () => ({ ...Object.fromEntries(Object.entries(live).map(([kind, set]) => [kind, set.size])), contexts: made });
}

/** {heap, nodes, listeners} after a full collection, and the WebGL counts. */
async function measure(page, cdp) {
  for (let i = 0; i < 2; i++) await cdp.send('HeapProfiler.collectGarbage'); // the second frees what the first's finalisers let go
  const { metrics } = await cdp.send('Performance.getMetrics');
  const m = Object.fromEntries(metrics.map(({ name, value }) => [name, value]));
  return { heap: m.JSHeapUsedSize, nodes: m.Nodes, listeners: m.JSEventListeners, ...await page.evaluate(() => window.webglCounts()) };
}

/** Wait until the viewer shows `face` (e.g. 'alpha-reverse') with all of its tiles drawn. */
async function faceShown(page, face) {
  await page.waitForFunction((f) => window.relume.viewer.face?.base.includes(`/${f}/`), face);
  await idle(page);
}

/** One visitor and one idle spell: category -> beta -> back -> alpha -> flip -> home; attract; a touch. */
async function cycle(page) {
  await page.getByRole('button', { name: /Second room/ }).tap();
  await page.getByRole('button', { name: /Beta coin/ }).tap();
  await faceShown(page, 'beta-obverse');
  await page.getByRole('button', { name: /Back/ }).tap();
  await page.getByRole('button', { name: /Alpha coin/ }).tap();
  await faceShown(page, 'alpha-obverse');
  await page.getByRole('button', { name: /Turn the coin over/ }).tap();
  await faceShown(page, 'alpha-reverse');
  await page.getByRole('button', { name: 'Home', exact: true }).tap();
  await page.waitForFunction(() => !document.querySelector('.home-screen').hidden);
  await leaveAttract(page);
}

/** The idle countdown, as the timeout starts it; the reset, the attract loop on the featured coin; then a touch. */
async function leaveAttract(page) {
  await page.evaluate(() => window.relume.kiosk.idle.warn());
  await page.waitForSelector('.attract:not([hidden])', { timeout: 15000 });
  // the light sweeps every frame, so the viewer is never idle for long: wait for the face's first tiles on screen
  await page.waitForFunction(() => window.relume.viewer.face?.base.includes('/alpha-obverse/')
    && !document.querySelector('.relume-viewer').classList.contains('relume-empty'));
  await page.touchscreen.tap(400, 250);
  await page.waitForFunction(() => document.querySelector('.attract').hidden && !document.querySelector('.home-screen').hidden);
}

const COLUMNS = [['cycle', 'cycle'], ['heap KiB', 'heap'], ['nodes', 'nodes'], ['listeners', 'listeners'], ['textures', 'Texture'],
  ['buffers', 'Buffer'], ['framebuffers', 'Framebuffer'], ['programs', 'Program'], ['shaders', 'Shader'], ['vaos', 'VertexArray'],
  ['contexts', 'contexts']];
const HEADER = COLUMNS.map(([title]) => title).join('  ');
/** A line of the table of measurements. */
function row(m) {
  return `soak: ${COLUMNS.map(([title, key]) => String(key === 'heap' ? Math.round(m.heap / 1024) : m[key]).padStart(title.length)).join('  ')}`;
}

/** Least-squares slope of ys over xs. */
function slope(xs, ys) {
  const mx = xs.reduce((a, b) => a + b, 0) / xs.length;
  const my = ys.reduce((a, b) => a + b, 0) / ys.length;
  const num = xs.reduce((sum, x, i) => sum + (x - mx) * (ys[i] - my), 0);
  const den = xs.reduce((sum, x) => sum + (x - mx) ** 2, 0);
  return den ? num / den : 0;
}

test(`${CYCLES} coin openings and closings with the attract loop between them: memory and WebGL objects stay flat, no console error`, { timeout: (120 + CYCLES * 15) * 1000 }, async () => {
  const context = await site.browser.newContext({ viewport: { width: 800, height: 500 }, deviceScaleFactor: 1, hasTouch: true });
  const page = await context.newPage();
  const errors = [];
  const warnings = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
    if (m.type() === 'warning') warnings.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(e.message));
  await page.addInitScript(countWebgl);
  // no timeout of its own during the run (leaveAttract starts the countdown); the reset comes 1 s after it starts
  await page.goto(`${site.server.url}?kiosk&idle=3600&countdown=1`);
  await page.waitForFunction(() => window.relume);
  const cdp = await context.newCDPSession(page);
  await cdp.send('Performance.enable');
  const marks = [];
  const mark = async (cycle) => {
    marks.push({ cycle, ...await measure(page, cdp) });
    console.log(row(marks.at(-1)));
  };
  const every = Math.max(1, Math.floor((CYCLES - WARM_UP) / SAMPLES));
  const started = Date.now();
  // a kiosk just started goes idle: it resets into the attract loop (its first face, its shaders compiled), left by a touch
  await leaveAttract(page);
  console.log(`soak: ${HEADER}`);
  await mark(0);
  for (let n = 1; n <= CYCLES; n++) {
    await cycle(page);
    if (n === WARM_UP || (n > WARM_UP && ((n - WARM_UP) % every === 0 || n === CYCLES))) {
      await mark(n);
    }
  }
  const seconds = (Date.now() - started) / 1000;
  const measured = marks.filter((m) => m.cycle >= WARM_UP);
  const [warm, end] = [measured[0], measured.at(-1)];
  const heapSlope = (ms) => slope(ms.map((m) => m.cycle), ms.map((m) => m.heap));
  const perCycle = heapSlope(measured);
  const late = measured.filter((m) => m.cycle >= (WARM_UP + CYCLES) / 2);
  const latePerCycle = late.length > 2 ? heapSlope(late) : NaN;
  const kb = (bytes, digits = 0) => `${(bytes / 1024).toFixed(digits)} KiB`;
  console.log(`soak: ${CYCLES} cycles (4 faces opened each) in ${seconds.toFixed(0)} s, ${(seconds / CYCLES).toFixed(2)} s a cycle`);
  console.log(`soak: heap ${kb(warm.heap)} at cycle ${warm.cycle}, ${kb(end.heap)} at cycle ${end.cycle}; `
    + `${kb(perCycle, 2)} a cycle from cycle ${warm.cycle} (bound ${kb(HEAP_PER_CYCLE)}), ${kb(latePerCycle, 2)} a cycle `
    + `over the second half${CYCLES >= LONG_RUN ? ` (bound ${kb(LATE_HEAP_PER_CYCLE)})` : ''}; least squares`);
  console.log(`soak: console errors ${errors.length}, warnings ${warnings.length}${warnings.length ? `: ${warnings.slice(0, 3).join(' | ')}` : ''}`);
  assert.deepEqual(errors, [], 'console errors');
  assert.ok(end.Texture <= warm.Texture + TEXTURE_SLACK, `live textures ${warm.Texture} -> ${end.Texture}`);
  for (const kind of ['Buffer', 'Framebuffer', 'Renderbuffer', 'Program', 'Shader', 'VertexArray']) {
    assert.ok(end[kind] <= warm[kind], `live ${kind} objects ${warm[kind]} -> ${end[kind]}`);
  }
  assert.equal(end.contexts, 1, 'one WebGL context for the whole run');
  assert.ok(end.nodes <= warm.nodes + NODE_SLACK, `DOM nodes ${warm.nodes} -> ${end.nodes}`);
  assert.ok(end.listeners <= warm.listeners + LISTENER_SLACK, `event listeners ${warm.listeners} -> ${end.listeners}`);
  assert.ok(perCycle < HEAP_PER_CYCLE, `the heap grows ${kb(perCycle)} a cycle`);
  if (CYCLES >= LONG_RUN) assert.ok(latePerCycle < LATE_HEAP_PER_CYCLE, `the heap grows ${kb(latePerCycle)} a cycle late in the run`);
  await context.close();
});
