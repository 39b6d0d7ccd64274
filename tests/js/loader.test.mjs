import { test } from 'node:test';
import assert from 'node:assert/strict';

import { BACKOFF, STALL_MS, TileLoader } from '../../web/viewer/loader.js';
import { fakeTimers } from './timers.mjs';

/** A fetch whose every call waits until the test settles it. */
function controlledFetch() {
  const calls = [];
  const fetchImage = (url, signal) => new Promise((resolve, reject) => {
    calls.push({ url, signal, resolve, reject });
  });
  return { calls, fetchImage };
}

/** A fetch that fails while `down(url)` holds, else gives an image that counts its close(). */
function scriptedFetch(clock, down) {
  const calls = [];
  const closed = [];
  const fetchImage = async (url) => {
    calls.push({ url, at: clock.now() });
    if (down(url, calls.length)) throw new Error(`${url}: HTTP 503`);
    return { url, close: () => closed.push(url) };
  };
  return { calls, closed, fetchImage };
}

const jobs = (...specs) => specs.map((spec) => {
  const [key, n = 1] = spec.split('*');
  return { key, urls: Array.from({ length: Number(n) }, (_, j) => `${key}/${j}.jpg`) };
});
const settle = () => new Promise((r) => setTimeout(r, 0));
/** Advance the fake clock in steps, letting the promises of each step settle. */
async function run(timers, ms, step = 50) {
  for (let t = 0; t < ms; t += step) {
    timers.advance(step);
    await settle();
  }
}

test('at most maxInFlight images run, in the order wanted', async () => {
  const { calls, fetchImage } = controlledFetch();
  const loaded = [];
  const loader = new TileLoader({ fetchImage, maxInFlight: 3, clock: fakeTimers(), onLoad: (k, r) => loaded.push([k, r]) });
  loader.want(jobs('a*2', 'b*2', 'c'));
  await settle();
  assert.deepEqual(calls.map((c) => c.url), ['a/0.jpg', 'a/1.jpg', 'b/0.jpg']);
  calls[1].resolve('A1');
  await settle();
  assert.deepEqual(calls.map((c) => c.url), ['a/0.jpg', 'a/1.jpg', 'b/0.jpg', 'b/1.jpg']);
  assert.deepEqual(loaded, [], 'a job loads only once all its images are there');
  calls[0].resolve('A0');
  await settle();
  assert.deepEqual(loaded, [['a', ['A0', 'A1']]]);
  for (const c of calls.slice(2)) c.resolve('x');
  await settle();
  calls[4].resolve('C');
  await loader.whenIdle();
  assert.deepEqual(loaded.map(([k]) => k), ['a', 'b', 'c']);
});

test('jobs the view no longer wants are aborted, released and never reported', async () => {
  const { calls, fetchImage } = controlledFetch();
  const loaded = [];
  const closed = [];
  const loader = new TileLoader({ fetchImage, maxInFlight: 2, clock: fakeTimers(), onLoad: (k) => loaded.push(k) });
  loader.want(jobs('a*2', 'b'));
  await settle();
  calls[0].resolve({ close: () => closed.push('a0') }); // half of a arrived
  await settle();
  loader.want(jobs('c'));
  await settle();
  assert.ok(calls[1].signal.aborted);
  assert.deepEqual(closed, ['a0'], 'the image a dropped job had is released');
  calls[1].resolve({ close: () => closed.push('a1 late') });
  calls.at(-1).resolve('C');
  await loader.whenIdle();
  await settle();
  assert.deepEqual(loaded, ['c']);
  assert.deepEqual(closed, ['a0', 'a1 late']);
});

test('only the missing image of a tile is fetched again, and the error is reported once', async () => {
  const timers = fakeTimers();
  const { calls, fetchImage } = scriptedFetch(timers, (url, n) => url === 't/1.jpg' && n <= 5);
  const loaded = [];
  const errors = [];
  const loader = new TileLoader({ fetchImage, clock: timers, random: () => 1, onLoad: (k, r) => loaded.push(r.map((x) => x.url)), onError: (k, e) => errors.push([k, e.message]) });
  loader.want(jobs('t*3'));
  await run(timers, 5000); // t/1.jpg fails at 0, 0.5 and 1.5 s, then loads at 3.5 s
  assert.deepEqual(calls.slice(0, 3).map((c) => c.url), ['t/0.jpg', 't/1.jpg', 't/2.jpg']);
  assert.ok(calls.slice(3).every((c) => c.url === 't/1.jpg'), JSON.stringify(calls));
  assert.deepEqual(loaded, [['t/0.jpg', 't/1.jpg', 't/2.jpg']]);
  assert.deepEqual(errors, [['t', 't/1.jpg: HTTP 503']]);
});

test('retries back off from 0.5 s doubling to 8 s, jittered to 50-100 %, for as long as the job is wanted', async () => {
  for (const [random, share] of [[0, 0.5], [1, 1]]) {
    const timers = fakeTimers();
    const { calls, fetchImage } = scriptedFetch(timers, () => true);
    const loader = new TileLoader({ fetchImage, clock: timers, random: () => random });
    loader.want(jobs('x'));
    await run(timers, 120000, 125);
    const gaps = calls.slice(1).map((c, i) => c.at - calls[i].at);
    const expected = gaps.map((_, i) => Math.min(BACKOFF.capMs, BACKOFF.firstMs * 2 ** i) * share);
    // The fake clock moves in 125 ms steps: a retry runs at the first step past its time.
    gaps.forEach((g, i) => assert.ok(g >= expected[i] && g < expected[i] + 125, `gap ${i}: ${g} ms, not ${expected[i]}`));
    assert.ok(gaps.length >= 120000 / BACKOFF.capMs - 2, `still trying: ${gaps.length} retries`);
    assert.equal(loader.idle, false);
  }
});

test('after an outage the view fills in by itself, and whenIdle waits for it', async () => {
  const timers = fakeTimers();
  let outage = true;
  const { fetchImage } = scriptedFetch(timers, () => outage);
  const loader = new TileLoader({ fetchImage, clock: timers });
  loader.want(jobs('a*3', 'b*3'));
  let idle = false;
  loader.whenIdle().then(() => { idle = true; });
  await run(timers, 5000);
  assert.equal(idle, false);
  assert.equal(loader.missing, 6);
  outage = false;
  await run(timers, BACKOFF.capMs + 100);
  assert.equal(idle, true);
  assert.equal(loader.missing, 0);
});

test('a nudge retries at once, but no sooner than the first step after the last failure; a forced one at once', async () => {
  const timers = fakeTimers();
  const { calls, fetchImage } = scriptedFetch(timers, () => true);
  const loader = new TileLoader({ fetchImage, clock: timers, random: () => 1 });
  loader.want(jobs('x'));
  await run(timers, 7600); // failures at 0, 0.5, 1.5, 3.5, 7.5 s: the next one is due at 15.5 s
  assert.equal(calls.length, 5);
  loader.nudge(); // at 7.6 s: due at 7.5 + 0.5 s
  await settle();
  assert.equal(calls.length, 5);
  await run(timers, 450);
  assert.equal(calls.length, 6);
  loader.nudge({ force: true });
  await settle();
  assert.equal(calls.length, 7);
});

test('once an image that had failed arrives, the others waiting are retried at once', async () => {
  const timers = fakeTimers();
  let outage = true;
  const { calls, fetchImage } = scriptedFetch(timers, () => outage);
  const loader = new TileLoader({ fetchImage, clock: timers, random: () => 1 });
  loader.want(jobs('a')); // a fails at 0, 0.5, 1.5, 3.5 s: next at 7.5 s
  await run(timers, 2000);
  loader.want(jobs('a', 'b')); // b fails at 2, 2.5, 3.5, 5.5 s: next at 9.5 s
  await run(timers, 5000);
  outage = false;
  await run(timers, 1000);
  const last = (url) => calls.filter((c) => c.url === url).at(-1).at;
  assert.ok(last('a/0.jpg') >= 7500 && last('a/0.jpg') <= 7550, `a retried at ${last('a/0.jpg')} ms`); // 50 ms steps
  assert.ok(last('b/0.jpg') < 8000, `b retried at ${last('b/0.jpg')} ms, not at 9.5 s`);
  assert.equal(loader.idle, true);
});

test('no progress for a while is a stall, reported until the view is complete', async () => {
  const timers = fakeTimers();
  let outage = true;
  const { fetchImage } = scriptedFetch(timers, (url) => outage && url !== 'a/0.jpg');
  const stalls = [];
  const loader = new TileLoader({ fetchImage, clock: timers, onStall: (s) => stalls.push([s, timers.now()]) });
  loader.want(jobs('a*2', 'b'));
  await run(timers, STALL_MS + 1000);
  assert.deepEqual(stalls.map(([s]) => s), [true]);
  assert.ok(stalls[0][1] >= STALL_MS && stalls[0][1] <= STALL_MS + 100, `stalled at ${stalls[0][1]} ms`);
  outage = false;
  await run(timers, BACKOFF.capMs + 100);
  assert.deepEqual(stalls.map(([s]) => s), [true, false]);
  assert.equal(loader.idle, true);
});

test('a slow load that keeps making progress never stalls', async () => {
  const timers = fakeTimers();
  const { calls, fetchImage } = controlledFetch();
  const stalls = [];
  const loader = new TileLoader({ fetchImage, maxInFlight: 1, clock: timers, onStall: (s) => stalls.push(s) });
  loader.want(jobs('a*8'));
  for (let k = 0; k < 8; k++) {
    await settle();
    await run(timers, STALL_MS - 500, 500);
    calls[k].resolve(`image ${k}`);
  }
  await loader.whenIdle();
  assert.deepEqual(stalls, []);
});
