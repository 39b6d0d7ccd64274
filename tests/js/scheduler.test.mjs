import { test } from 'node:test';
import assert from 'node:assert/strict';

import { Camera } from '../../web/viewer/camera.js';
import { relumeFace } from '../../web/viewer/face.js';
import { TileLoader } from '../../web/viewer/loader.js';
import { tileKey } from '../../web/viewer/pyramid.js';
import { drawList, plan } from '../../web/viewer/scheduler.js';
import { manifest } from './pyramid.test.mjs';

const face = relumeFace('/f/', manifest(2048, 2048, 256, (n, c, r) => n === 11 && c === 7 && r === 7));

function view(zoom, center) {
  const camera = new Camera(face);
  camera.setViewport(1024, 1024);
  camera.set({ zoom, center });
  return plan(face, camera.visiblePolygon(), camera.view.center, camera.scale());
}

test('the base tile comes first, then the view level nearest the centre first', () => {
  const { index, wanted, targets } = view(2, [1024, 1024]);
  assert.equal(face.levels[index].number, 11);
  assert.deepEqual(wanted[0], { index: 8, col: 0, row: 0 });
  assert.equal(wanted.length, 1 + targets.length);
  const centre = targets.slice(0, 4).map((t) => `${t.col},${t.row}`).sort();
  assert.deepEqual(centre, ['3,3', '3,4', '4,3', '4,4']);
  const d = targets.map((t) => Math.hypot((t.col + 0.5) * 256 - 1024, (t.row + 0.5) * 256 - 1024));
  assert.deepEqual(d, [...d].sort((a, b) => a - b));
});

test('absent tiles are not wanted', () => {
  const { wanted } = view(1, [1024, 1024]);
  assert.equal(wanted.length, 1 + 16); // level 10, 4x4
  const fine = view(8, [1900, 1900]).wanted;
  assert.ok(!fine.some((t) => t.index === 11 && t.col === 7 && t.row === 7));
});

test('a missing tile is drawn from its nearest loaded ancestor, over its own area only', () => {
  const { targets } = view(2, [1024, 1024]);
  const loaded = new Set([tileKey({ index: 8, col: 0, row: 0 }), tileKey(targets[0]), tileKey({ index: 10, col: 2, row: 2 })]);
  const list = drawList(face, targets, (t) => loaded.has(tileKey(t)));
  assert.equal(list.length, targets.length);
  const own = list.find((d) => d.tile.index === 11);
  assert.deepEqual(own.tile, targets[0]);
  const t55 = targets.find((t) => t.col === 5 && t.row === 5); // its level-10 parent (2, 2) is loaded
  const drawn = list.find((d) => d.rect[0] === 5 * 256 && d.rect[1] === 5 * 256);
  assert.deepEqual(drawn.tile, { index: 10, col: 2, row: 2 });
  assert.deepEqual(drawn.rect, [1280, 1280, 1536, 1536]);
  assert.ok(t55);
  assert.deepEqual(list.map((d) => d.tile.index), [...list.map((d) => d.tile.index)].sort((a, b) => a - b));
  assert.deepEqual(drawList(face, targets, () => false), []);
});

/** A fetch whose every call waits until the test settles it. */
function controlledFetch() {
  const calls = [];
  const fetchJob = (job, signal) => new Promise((resolve, reject) => {
    calls.push({ job, signal, resolve, reject });
  });
  return { calls, fetchJob };
}

const jobs = (...keys) => keys.map((key) => ({ key, urls: [`${key}.jpg`] }));
const settle = () => new Promise((r) => setTimeout(r, 0));

test('at most maxInFlight jobs run, in the order wanted', async () => {
  const { calls, fetchJob } = controlledFetch();
  const loaded = [];
  const loader = new TileLoader({ fetchJob, maxInFlight: 2, onLoad: (k) => loaded.push(k) });
  loader.want(jobs('a', 'b', 'c', 'd'));
  assert.deepEqual(calls.map((c) => c.job.key), ['a', 'b']);
  calls[1].resolve('B');
  await settle();
  assert.deepEqual(calls.map((c) => c.job.key), ['a', 'b', 'c']);
  assert.deepEqual(loaded, ['b']);
  for (const c of calls.slice(0)) c.resolve('x');
  await settle();
  calls[3].resolve('D');
  await loader.whenIdle();
  assert.deepEqual(loaded.sort(), ['a', 'b', 'c', 'd']);
});

test('jobs the view no longer wants are dropped or aborted, and never reported', async () => {
  const { calls, fetchJob } = controlledFetch();
  const loaded = [];
  const loader = new TileLoader({ fetchJob, maxInFlight: 1, onLoad: (k) => loaded.push(k) });
  loader.want(jobs('a', 'b'));
  loader.want(jobs('c'));
  assert.ok(calls[0].signal.aborted);
  assert.deepEqual(calls.map((c) => c.job.key), ['a', 'c']);
  calls[0].resolve('late');
  calls[1].resolve('C');
  await loader.whenIdle();
  assert.deepEqual(loaded, ['c']);
});

test('a failing job is retried with back-off, then reported once and not fetched again', async () => {
  const waits = [];
  const errors = [];
  let tries = 0;
  const loader = new TileLoader({
    fetchJob: async () => { tries += 1; throw new Error('HTTP 404'); },
    retries: 3, backoffMs: 100, wait: async (ms) => { waits.push(ms); },
    onError: (key, e) => errors.push([key, e.message]),
  });
  loader.want(jobs('x'));
  await loader.whenIdle();
  await settle();
  assert.equal(tries, 4);
  assert.deepEqual(waits, [100, 200, 400]);
  assert.deepEqual(errors, [['x', 'HTTP 404']]);
  loader.want(jobs('x'));
  await loader.whenIdle();
  assert.equal(tries, 4);
});

test('a job that succeeds on a retry loads without an error', async () => {
  let tries = 0;
  const loaded = [];
  const errors = [];
  const loader = new TileLoader({
    fetchJob: async () => { tries += 1; if (tries < 3) throw new Error('network'); return 'ok'; },
    wait: async () => {}, onLoad: (k, v) => loaded.push([k, v]), onError: (k) => errors.push(k),
  });
  loader.want(jobs('y'));
  await loader.whenIdle();
  assert.deepEqual(loaded, [['y', 'ok']]);
  assert.deepEqual(errors, []);
});
