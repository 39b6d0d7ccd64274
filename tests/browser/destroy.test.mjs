// The kiosk app's destroy(): the page is left as it was before start(). The
// listeners on window, document, <html>, <body> and the app's root are read
// through CDP (DOMDebugger.getEventListeners) before start, after start and
// after destroy; every setTimeout, setInterval and requestAnimationFrame of the
// page is counted, so that a timer, interval or frame left behind, or one the
// app schedules after its end (an idle reset, a countdown tick, an address
// update, a tile fetch), fails the test.

import { test } from 'node:test';
import assert from 'node:assert/strict';

import { testSite } from './harness.mjs';

const site = testSite('relume-destroy-');

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** Timers, intervals and frames of the page's own world: those pending (where each was set) and a count of all set. */
function countTimers() {
  const kinds = {
    timeout: ['setTimeout', 'clearTimeout', true],
    interval: ['setInterval', 'clearInterval', false],
    frame: ['requestAnimationFrame', 'cancelAnimationFrame', true],
  };
  const live = {};
  let scheduled = 0;
  for (const [kind, [set, clear, once]] of Object.entries(kinds)) {
    const pending = new Map();
    live[kind] = pending;
    const realSet = window[set].bind(window);
    const realClear = window[clear].bind(window);
    window[set] = (fn, ...rest) => {
      scheduled += 1;
      const where = (new Error().stack.split('\n')[2] ?? '').trim();
      const id = realSet(typeof fn === 'function' ? (...args) => { if (once) pending.delete(id); return fn(...args); } : fn, ...rest);
      pending.set(id, where);
      return id;
    };
    window[clear] = (id) => {
      pending.delete(id);
      return realClear(id);
    };
  }
  window.timers = {
    pending: () => Object.fromEntries(Object.entries(live).map(([kind, m]) => [kind, [...m.values()]])),
    scheduled: () => scheduled,
  };
}

/** The site's page with the app not started (main.js answered empty), timers counted. */
async function openUnstarted(query, hash) {
  const context = await site.browser.newContext({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));
  await page.route('**/kiosk/main.js', (route) => route.fulfill({ contentType: 'text/javascript', body: '' }));
  await page.addInitScript(countTimers);
  await page.goto(`${site.server.url}${query}${hash}`);
  const cdp = await context.newCDPSession(page);
  return { context, page, cdp, errors, requests };
}

/** The event listeners on window, document, <html>, <body> and #app, as sorted "type (phase)" lists. */
async function listeners(cdp) {
  const targets = {
    window: 'window', document: 'document', html: 'document.documentElement', body: 'document.body',
    root: "document.getElementById('app')",
  };
  const out = {};
  for (const [name, expression] of Object.entries(targets)) {
    const { result } = await cdp.send('Runtime.evaluate', { expression });
    const { listeners: found } = await cdp.send('DOMDebugger.getEventListeners', { objectId: result.objectId });
    out[name] = found.map((l) => `${l.type} (${l.useCapture ? 'capture' : 'bubble'})`).sort();
    await cdp.send('Runtime.releaseObject', { objectId: result.objectId });
  }
  return out;
}

const startApp = (page) => page.evaluate(async () => {
  const { start } = await import(new URL('kiosk/app.js', document.baseURI).href);
  window.app = await start(document.getElementById('app'));
});

/** destroy(), then what is still pending and how many were ever set, read in the same task. */
const destroyApp = (page) => page.evaluate(() => {
  window.app.destroy();
  return { pending: window.timers.pending(), scheduled: window.timers.scheduled() };
});

const NOTHING_PENDING = { timeout: [], interval: [], frame: [] };

async function until(page, predicate, what, ms = 8000) {
  const end = Date.now() + ms;
  while (!(await page.evaluate(predicate))) {
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await sleep(50); // polled from here: no timer of the test's in the page
  }
}

test('kiosk mode: destroy during a countdown and a "show me" removes every listener and stops every timer', async () => {
  const { context, page, cdp, errors } = await openUnstarted('?kiosk&idle=1&countdown=30', '#/coin/alpha/obverse/hotspot/alpha-centre');
  const page0 = await page.evaluate(() => ({
    viewport: document.querySelector('meta[name=viewport]').content, lang: document.documentElement.lang, classes: document.documentElement.className,
  }));
  const before = await listeners(cdp);
  await startApp(page);
  await page.evaluate(() => window.app.viewer.whenIdle());
  const started = await listeners(cdp);
  // The count sees the app: hashchange and online on window, the lockdown and the idle watch on document.
  assert.ok(started.window.includes('hashchange (bubble)') && started.window.includes('online (bubble)'), JSON.stringify(started.window));
  for (const type of ['contextmenu (bubble)', 'wheel (bubble)', 'pointerdown (capture)', 'keydown (capture)']) {
    assert.ok(started.document.includes(type), `${type} in ${started.document}`);
  }
  await page.evaluate(() => document.querySelector('.story .show-me').click()); // a glide, frame by frame
  await until(page, () => !document.querySelector('.idle-warning').hidden, 'the idle warning');
  const running = await page.evaluate(() => window.timers.pending());
  assert.ok(running.interval.length >= 1, `the countdown ticks: ${JSON.stringify(running)}`);
  const hash = await page.evaluate(() => location.hash);

  const ended = await destroyApp(page);
  assert.deepEqual(ended.pending, NOTHING_PENDING, 'nothing pending after destroy');
  assert.deepEqual(await listeners(cdp), before, 'the listeners of before start');
  await sleep(2500); // a countdown tick, a reset, an attract frame would all fall in here
  const later = await page.evaluate(() => ({
    scheduled: window.timers.scheduled(), pending: window.timers.pending(), hash: location.hash, app: document.getElementById('app').childElementCount,
    relume: 'relume' in window, viewport: document.querySelector('meta[name=viewport]').content,
    lang: document.documentElement.lang, classes: document.documentElement.className,
  }));
  assert.equal(later.scheduled, ended.scheduled, 'nothing scheduled after destroy');
  assert.deepEqual(later.pending, NOTHING_PENDING);
  assert.equal(later.hash, hash, 'no reset to home after destroy');
  assert.deepEqual([later.app, later.relume], [0, false], 'the app is off the page');
  assert.deepEqual({ viewport: later.viewport, lang: later.lang, classes: later.classes }, page0, 'the page zooms again, as it was');
  assert.deepEqual(await listeners(cdp), before);
  assert.deepEqual(errors, []);
  await context.close();
});

test('website: destroy just after the light moved writes no address, and leaves no listener', async () => {
  const { context, page, cdp, errors } = await openUnstarted('?website', '#/coin/beta/obverse');
  const before = await listeners(cdp);
  await startApp(page);
  await page.evaluate(() => window.app.viewer.whenIdle());
  assert.notDeepEqual(await listeners(cdp), before, 'the count sees the app');
  await page.evaluate(() => window.app.viewer.setLight(0.1, 0.2)); // the address follows in 250 ms
  const running = await page.evaluate(() => window.timers.pending());
  assert.ok(running.timeout.length >= 1, `the address update is pending: ${JSON.stringify(running)}`);
  const ended = await destroyApp(page);
  assert.deepEqual(ended.pending, NOTHING_PENDING);
  await sleep(700);
  const later = await page.evaluate(() => ({ scheduled: window.timers.scheduled(), hash: location.hash }));
  assert.equal(later.scheduled, ended.scheduled, 'nothing scheduled after destroy');
  assert.equal(later.hash, '#/coin/beta/obverse', 'the address is not written after destroy');
  assert.deepEqual(await listeners(cdp), before);
  assert.deepEqual(errors, []);
  await context.close();
});

test('destroy while the face still opens: no tile is fetched and nothing is scheduled after it', async () => {
  const { context, page, cdp, errors, requests } = await openUnstarted('?kiosk&idle=1&countdown=1', '#/coin/alpha/obverse');
  const before = await listeners(cdp);
  const ended = await page.evaluate(async () => {
    const { start } = await import(new URL('kiosk/app.js', document.baseURI).href);
    const app = await start(document.getElementById('app'));
    app.destroy(); // the face's manifest and shaders are still on their way
    return { pending: window.timers.pending(), scheduled: window.timers.scheduled() };
  });
  const asked = requests.length;
  assert.deepEqual(ended.pending, NOTHING_PENDING);
  await sleep(2500); // past the idle timeout and the countdown
  const later = await page.evaluate(() => ({ scheduled: window.timers.scheduled(), app: document.getElementById('app').childElementCount }));
  assert.equal(later.scheduled, ended.scheduled, 'nothing scheduled after destroy');
  assert.equal(later.app, 0);
  const tiles = requests.slice(asked).filter((url) => /_files\//.test(url));
  assert.deepEqual(tiles, [], 'no tile fetched after destroy');
  assert.deepEqual(await listeners(cdp), before);
  assert.deepEqual(errors, []);
  await context.close();
});
