// The editor's hotspot geometry and its undo history (web/editor/shapes.js, history.js).

import assert from 'node:assert/strict';
import { test } from 'node:test';

import { History } from '../../web/editor/history.js';
import {
  bounds, dragged, drawn, handles, moved, nearestEdge, placed, resized, shapeElement, withoutPoint, withPoint,
} from '../../web/editor/shapes.js';

const FACE = { width: 512, height: 400 };

test('a move shifts a region by whole image pixels and stops at the face edge', () => {
  assert.deepEqual(moved({ kind: 'circle', x: 100, y: 100, r: 20 }, [10.4, -3.6], FACE), { kind: 'circle', x: 110, y: 96, r: 20 });
  assert.deepEqual(moved({ kind: 'circle', x: 100, y: 100, r: 20 }, [-500, 0], FACE).x, 20);
  const rect = moved({ kind: 'rect', x: 400, y: 300, width: 100, height: 50 }, [50, 80], FACE);
  assert.deepEqual([rect.x, rect.y], [412, 350]);
  const poly = moved({ kind: 'polygon', points: [[10, 10], [50, 10], [30, 40]] }, [-20, 5], FACE);
  assert.deepEqual(poly.points, [[0, 15], [40, 15], [20, 45]]);
});

test('handles: a circle has its radius, a rectangle its corners, a polygon its points', () => {
  assert.deepEqual(handles({ kind: 'circle', x: 10, y: 20, r: 5 }), [{ name: 'radius', at: [15, 20] }]);
  assert.deepEqual(handles({ kind: 'rect', x: 1, y: 2, width: 3, height: 4 }).map((h) => h.at), [[1, 2], [4, 2], [4, 6], [1, 6]]);
  assert.deepEqual(handles({ kind: 'polygon', points: [[1, 1], [2, 2], [3, 1]] }).map((h) => h.name), ['point-0', 'point-1', 'point-2']);
});

test('dragging a handle resizes: the radius follows, the opposite corner stays, one point moves', () => {
  assert.equal(dragged({ kind: 'circle', x: 100, y: 100, r: 20 }, 'radius', [100, 140], FACE).r, 40);
  assert.equal(dragged({ kind: 'circle', x: 100, y: 100, r: 20 }, 'radius', [100, 390], FACE).r, 100, 'no further than the face allows');
  assert.deepEqual(dragged({ kind: 'rect', x: 10, y: 10, width: 20, height: 20 }, 'nw', [40, 50], FACE),
    { kind: 'rect', x: 30, y: 30, width: 10, height: 20 }, 'dragged past the opposite corner, it turns over');
  assert.deepEqual(dragged({ kind: 'polygon', points: [[1, 1], [9, 1], [5, 9]] }, 'point-2', [5.6, 600], FACE).points[2], [6, 400]);
});

test('resizing by keys grows a circle, a rectangle from a corner, a polygon about its centre', () => {
  assert.equal(resized({ kind: 'circle', x: 100, y: 100, r: 20 }, 10, FACE).r, 30);
  assert.deepEqual(resized({ kind: 'rect', x: 10, y: 10, width: 20, height: 20 }, 5, FACE), { kind: 'rect', x: 10, y: 10, width: 25, height: 25 });
  assert.deepEqual(resized({ kind: 'rect', x: 10, y: 10, width: 20, height: 20 }, 5, FACE, 'nw'), { kind: 'rect', x: 5, y: 5, width: 25, height: 25 });
  const b = bounds(resized({ kind: 'polygon', points: [[100, 100], [200, 100], [150, 200]] }, 50, FACE)); // its half-size grows by 50, as a radius would
  assert.deepEqual([b.x0, b.x1, b.y0, b.y1], [50, 250, 50, 250]);
});

test('drawn and placed regions: a circle from its centre, a rectangle corner to corner, inside the face', () => {
  assert.deepEqual(drawn('circle', [50, 50], [80, 90], FACE), { kind: 'circle', x: 50, y: 50, r: 50 });
  assert.deepEqual(drawn('rect', [80, 90], [-20, 30], FACE), { kind: 'rect', x: 0, y: 30, width: 80, height: 60 });
  assert.deepEqual(placed('circle', [5, 5], 40, FACE), { kind: 'circle', x: 20, y: 20, r: 20 });
  assert.equal(placed('polygon', [256, 200], 40, FACE).points.length, 3);
});

test('polygon points: one added half way along an edge, one removed while three remain', () => {
  const tri = { kind: 'polygon', points: [[0, 0], [10, 0], [10, 10]] };
  assert.deepEqual(withPoint(tri, 2).points, [[0, 0], [10, 0], [10, 10], [5, 5]]);
  assert.deepEqual(withoutPoint(withPoint(tri, 0), 1).points, tri.points);
  assert.equal(withoutPoint(tri, 0), tri, 'a triangle keeps its three points');
  assert.equal(nearestEdge(tri, [5, -1]), 0);
  assert.equal(nearestEdge(tri, [11, 5]), 1);
});

test('regions are written as the schema says, with no float noise', () => {
  assert.deepEqual(shapeElement({ kind: 'circle', x: 1, y: 2.5, r: 0.1 + 0.2 }), { tag: 'circle', attributes: { x: '1', y: '2.5', r: '0.3' } });
  assert.deepEqual(shapeElement({ kind: 'polygon', points: [[1, 2], [3, 4], [5, 6]] }).attributes, { points: '1,2 3,4 5,6' });
});

test('history: undo and redo walk the states; typing in one field merges; a new edit drops the redo', () => {
  const history = new History('a');
  assert.equal(history.push('b', 'one', { key: 'title', time: 0 }), true);
  history.push('bc', 'one', { key: 'title', time: 500 });
  history.push('bcd', 'one', { key: 'title', time: 3000 });
  assert.equal(history.undo(), 'bc', 'typing within the merge time was one step, the pause started another');
  assert.equal(history.undo(), 'a');
  assert.equal(history.undoLabel, null);
  assert.equal(history.redo(), 'bc');
  history.push('x', 'two');
  assert.equal(history.redoLabel, null);
  assert.equal(history.push('x', 'same'), false, 'no step for no change');
});
