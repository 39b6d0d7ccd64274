import { test } from 'node:test';
import assert from 'node:assert/strict';

import { TextureCache } from '../../web/viewer/cache.js';

test('the least recently used textures go first once the budget is passed', () => {
  const freed = [];
  const cache = new TextureCache(300, (key) => freed.push(key));
  cache.put('a', 'A', 100);
  cache.put('b', 'B', 100);
  cache.put('c', 'C', 100);
  assert.equal(cache.get('a'), 'A'); // a is now the most recent
  cache.put('d', 'D', 100);
  assert.deepEqual(freed, ['b']);
  assert.equal(cache.bytes, 300);
  assert.ok(cache.has('a') && !cache.has('b'));
});

test('textures the view needs are kept even over budget', () => {
  const freed = [];
  const cache = new TextureCache(150, (key) => freed.push(key));
  cache.put('a', 'A', 100);
  cache.put('b', 'B', 100, new Set(['a', 'b']));
  assert.deepEqual(freed, []);
  cache.put('c', 'C', 100, new Set(['c']));
  assert.deepEqual(freed, ['a', 'b']);
  assert.equal(cache.bytes, 100);
});

test('replacing a key frees the old texture once', () => {
  const freed = [];
  const cache = new TextureCache(1000, (key, value) => freed.push(value));
  cache.put('a', 'old', 10);
  cache.put('a', 'new', 20);
  assert.deepEqual(freed, ['old']);
  assert.equal(cache.bytes, 20);
  cache.clear();
  assert.deepEqual(freed, ['old', 'new']);
  assert.equal(cache.bytes, 0);
});
