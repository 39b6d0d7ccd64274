import { test } from 'node:test';
import assert from 'node:assert/strict';

import { Lifetime } from '../../web/kiosk/lifetime.js';
import { fakeTimers } from './timers.mjs';

/** A fake event target that records what listens (a listener is its type, handler and phase, as in the DOM). */
function target() {
  const listening = new Set();
  const key = (type, handler, options) => [type, handler, Boolean(typeof options === 'object' ? options.capture : options)];
  const find = (k) => [...listening].find((l) => l.every((v, i) => v === k[i]));
  return {
    listening,
    addEventListener(...args) { if (!find(key(...args))) listening.add(key(...args)); },
    removeEventListener(...args) { listening.delete(find(key(...args))); },
  };
}

/** fakeTimers with animation frames (each one a 16 ms timeout). */
function host() {
  const timers = fakeTimers();
  return { ...timers, requestAnimationFrame: (fn) => timers.setTimeout(() => fn(timers.now()), 16), cancelAnimationFrame: (id) => timers.clearTimeout(id) };
}

test('end() removes every listener and clears every timer, interval and frame; nothing is added after', () => {
  const clock = host();
  const life = new Lifetime(clock);
  const doc = target();
  const win = target();
  const fired = [];
  life.listen(doc, 'keydown', () => {}, { capture: true });
  life.listen(doc, 'keydown', () => {});
  life.listen(win, 'hashchange', () => {});
  const early = life.listen(win, 'online', () => {});
  early();
  assert.equal(doc.listening.size + win.listening.size, 3);
  life.setTimeout(() => fired.push('timeout'), 1000);
  life.setInterval(() => fired.push('tick'), 300);
  life.requestAnimationFrame(() => fired.push('frame'));
  const cleared = life.setTimeout(() => fired.push('cleared'), 10);
  life.clearTimeout(cleared);
  clock.advance(20);
  assert.deepEqual(fired, ['frame']);
  life.end();
  assert.equal(doc.listening.size + win.listening.size, 0);
  assert.deepEqual([life.timeouts.size, life.intervals.size, life.frames.size], [0, 0, 0]);
  assert.equal(life.setTimeout(() => fired.push('late'), 1), null);
  life.listen(doc, 'click', () => {});
  assert.equal(doc.listening.size, 0);
  clock.advance(5000);
  assert.deepEqual(fired, ['frame'], 'nothing fires after end()');
});
