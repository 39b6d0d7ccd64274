import { test } from 'node:test';
import assert from 'node:assert/strict';

import { Camera } from '../../web/viewer/camera.js';
import { discPoint, isDoubleTap, twoFingers } from '../../web/viewer/gestures.js';

const near = (a, b, eps = 1e-9) => a.every((v, i) => Math.abs(v - b[i]) <= eps);

function camera() {
  const c = new Camera({ width: 2000, height: 1000 });
  c.setViewport(800, 600);
  return c;
}

test('a pinch apart scales by the ratio of the distances about the point between the fingers', () => {
  const g = twoFingers([100, 100], [200, 100], [50, 100], [250, 100]);
  assert.equal(g.scale, 2);
  assert.equal(g.degrees, 0);
  assert.deepEqual(g.from, [150, 100]);
  assert.deepEqual(g.to, [150, 100]);
});

test('turning two fingers a quarter turn rotates by 90 degrees clockwise on screen', () => {
  const g = twoFingers([0, 0], [100, 0], [50, -50], [50, 50]);
  assert.ok(Math.abs(g.degrees - 90) < 1e-9 && Math.abs(g.scale - 1) < 1e-12);
  const back = twoFingers([0, 0], [-100, 1], [0, 0], [-100, -1]);
  assert.ok(back.degrees > 0 && back.degrees < 2, `${back.degrees}`); // a small turn across the +-180 seam
});

test('the image point under the fingers stays under them through pinch, turn and pan', () => {
  const c = camera();
  c.set({ zoom: 2, center: [900, 400], rotation: 30 });
  const p1 = [300, 200];
  const p2 = [500, 350];
  const q1 = [320, 260];
  const q2 = [600, 300];
  const under1 = c.screenToImage(p1);
  const under2 = c.screenToImage(p2);
  c.gesture(twoFingers(p1, p2, q1, q2));
  // A similarity is fixed by two points: both fingers keep their image points.
  assert.ok(near(c.imageToScreen(under1), q1, 1e-6));
  assert.ok(near(c.imageToScreen(under2), q2, 1e-6));
});

test('the wheel zooms at the cursor', () => {
  const c = camera();
  const cursor = [700, 100];
  const under = c.screenToImage(cursor);
  c.zoomAt(1.5, cursor);
  assert.ok(near(c.screenToImage(cursor), under, 1e-9));
  assert.equal(c.view.zoom, 1.5);
});

test('screen and image coordinates invert each other, and the clip matrix agrees', () => {
  const c = camera();
  c.set({ zoom: 3, center: [1200, 300], rotation: 123 });
  const p = [1234.5, 456.25];
  const s = c.imageToScreen(p);
  assert.ok(near(c.screenToImage(s), p, 1e-9));
  const m = c.clipMatrix();
  const clip = [m[0] * p[0] + m[3] * p[1] + m[6], m[1] * p[0] + m[4] * p[1] + m[7]];
  assert.ok(near(clip, [(s[0] / 800) * 2 - 1, 1 - (s[1] / 600) * 2], 1e-5));
});

test('zoom and centre stay within limits', () => {
  const c = camera();
  c.set({ zoom: 1e6, center: [-50, 5000] });
  assert.equal(c.view.zoom, c.maxZoom());
  assert.deepEqual(c.view.center, [0, 1000]);
  c.set({ zoom: 0 });
  assert.equal(c.view.zoom, c.minZoom);
});

test('the fit view puts the whole face in the viewport, centred', () => {
  const c = camera();
  assert.deepEqual(c.imageToScreen([0, 0]), [0, 100]);
  assert.deepEqual(c.imageToScreen([2000, 1000]), [800, 500]);
});

test('disc points and double taps', () => {
  assert.ok(near(discPoint([400, 300], 800, 600), [0, 0]));
  assert.deepEqual(discPoint([700, 0], 800, 600), [1, 1]);
  assert.ok(isDoubleTap({ time: 0, at: [10, 10] }, { time: 250, at: [20, 15] }));
  assert.ok(!isDoubleTap({ time: 0, at: [10, 10] }, { time: 400, at: [10, 10] }));
  assert.ok(!isDoubleTap({ time: 0, at: [10, 10] }, { time: 100, at: [100, 10] }));
});
