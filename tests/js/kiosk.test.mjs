import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

import { DOMImplementation, DOMParser } from '@xmldom/xmldom';

import { pick, readCollection, renderProse } from '../../web/kiosk/content.js';
import { MIN_TOUCH_PX, buttonRect, largestFirst, layerPlace, onScreen, regionBox } from '../../web/kiosk/hotspots.js';
import { IdleWatch } from '../../web/kiosk/idle.js';
import { formatRoute, parseRoute, pathUrl, samePlace } from '../../web/kiosk/routes.js';
import { columnsFor } from '../../web/kiosk/screens.js';
import { showMeAt } from '../../web/kiosk/show-me.js';
import { STRINGS, bandName, languageName, say } from '../../web/kiosk/strings.js';
import { Camera } from '../../web/viewer/camera.js';
import { fakeTimers } from './timers.mjs';

const xml = (path) => new DOMParser().parseFromString(readFileSync(new URL(path, import.meta.url), 'utf8'), 'text/xml');
const demo = readCollection(xml('../../kiosk-content/demo/collection.xml'));
const fixture = readCollection(xml('../fixtures/collection/collection.xml'));
const page = () => new DOMImplementation().createDocument('http://www.w3.org/1999/xhtml', 'html', null);

test('the demo collection reads into coins, faces, hotspots and languages', () => {
  assert.equal(demo.defaultLanguage, 'en');
  assert.deepEqual(demo.languages, ['en', 'fr', 'it']);
  assert.equal(demo.demo, true);
  assert.deepEqual(demo.coins.map((c) => c.id), ['aurelia', 'moneta', 'stater']);
  const aurelia = demo.coin.get('aurelia');
  assert.deepEqual(aurelia.categories, ['silver', 'relume-mint']);
  assert.deepEqual(Object.keys(aurelia.faces), ['obverse', 'reverse']);
  assert.equal(pick(aurelia.name, 'fr', 'en'), "Denier d'Aurélia");
  assert.deepEqual(aurelia.weight, { value: 3.4, unit: 'g' });
  const legend = demo.hotspot.get('aurelia-legend');
  assert.deepEqual(legend.region, { kind: 'rect', x: 150, y: 38, width: 212, height: 78 });
  assert.deepEqual(legend.show, { light: [0.1, 0.9, 0.42], zoom: 2.5, center: [256, 70], rotation: undefined, mode: 'shading', params: {}, layer: undefined, band: undefined });
  assert.equal(legend.media[0].src, 'media/legend.svg');
  assert.deepEqual(demo.hotspot.get('aurelia-reverse-field').region.points[2], [71, 315]);
  assert.deepEqual(demo.idle, { timeout: 90, countdown: 10 });
  // the museum's look, and media beyond the stories
  assert.equal(demo.theme.colours.accent, '#d9a441');
  assert.deepEqual(demo.theme.fonts.map((f) => [f.role, f.style]), [['display', 'normal'], ['text', 'normal'], ['text', 'italic']]);
  assert.equal(demo.theme.logo, 'theme/logo.svg');
  assert.equal(pick(demo.theme.attract, 'it', 'en'), 'Tocca lo schermo e illumina tu stesso una moneta');
  assert.deepEqual(demo.categories.find((c) => c.id === 'relume-mint').media.map((m) => m.src), ['media/mint.svg']);
  assert.deepEqual([demo.media, aurelia.media], [[], []]);
});

test('a collection without a theme keeps the kiosk\'s own look', () => {
  assert.deepEqual(fixture.theme, { colours: {}, fonts: [], logo: null, attract: new Map() });
});

test("a show's mode and parameters are read as numbers, and the mode rides in the route", () => {
  const doc = xml('../fixtures/collection/collection.xml');
  const show = doc.getElementsByTagName('show')[0];
  show.setAttribute('mode', 'specular');
  show.setAttribute('params', ' ks=0.2  exponent=40 ');
  const spot = readCollection(doc).hotspot.get('alpha-centre');
  assert.deepEqual([spot.show.mode, spot.show.params], ['specular', { ks: 0.2, exponent: 40 }]);
  const route = { screen: 'coin', coin: 'alpha', side: 'obverse', mode: 'shading' };
  assert.equal(formatRoute(route), '#/coin/alpha/obverse?mode=shading');
  assert.deepEqual(parseRoute(formatRoute(route)), route);
  assert.equal(formatRoute({ ...route, mode: 'relight' }), '#/coin/alpha/obverse'); // natural light is the default
  assert.equal(parseRoute('#/coin/alpha/obverse?mode=<script>').mode, undefined);
  assert.ok(samePlace(route, { ...route, mode: undefined }));
});

test('a spectral band rides in the route, and a malformed name is dropped', () => {
  const route = { screen: 'coin', coin: 'alpha', side: 'obverse', mode: 'albedo', band: 'ir' };
  assert.equal(formatRoute(route), '#/coin/alpha/obverse?mode=albedo&band=ir');
  assert.deepEqual(parseRoute(formatRoute(route)), route);
  for (const bad of ['IR', '1r', 'ir uv', '<b>', 'a'.repeat(17)]) {
    assert.equal(parseRoute(`#/coin/alpha/obverse?band=${encodeURIComponent(bad)}`).band, undefined, bad);
  }
  assert.ok(samePlace(route, { ...route, band: undefined }));
});

test("a mode's parameters ride in the route beside it, and a malformed set is dropped", () => {
  const route = { screen: 'coin', coin: 'alpha', side: 'obverse', mode: 'specular', params: { ks: 0.2, exponent: 40 } };
  assert.equal(formatRoute(route), '#/coin/alpha/obverse?mode=specular&params=ks:0.2,exponent:40');
  assert.deepEqual(parseRoute(formatRoute(route)), route);
  assert.equal(formatRoute({ ...route, mode: undefined }), '#/coin/alpha/obverse'); // parameters without a mode
  for (const bad of ['ks', 'ks:', 'ks:bright', 'ks:1:2', 'KS:1', 'ks:1,,exponent:2']) {
    assert.equal(parseRoute(`#/coin/alpha/obverse?mode=specular&params=${bad}`).params, undefined, bad);
  }
  assert.equal(parseRoute('#/coin/alpha/obverse?params=ks:0.2').params, undefined);
  assert.ok(samePlace(route, { ...route, mode: undefined, params: undefined }));
});

test('a language without a text falls back to the default one', () => {
  const names = new Map([['en', 'Coin']]);
  assert.equal(pick(names, 'fr', 'en'), 'Coin');
  assert.equal(pick(names, 'en', 'en'), 'Coin');
});

test('every language the kiosk speaks has every word English has, and falls back word by word beyond them', () => {
  const words = (lang) => Object.keys(STRINGS[lang]).sort();
  for (const lang of Object.keys(STRINGS)) {
    assert.deepEqual(words(lang), words('en'), lang);
    assert.ok(words(lang).every((key) => STRINGS[lang][key].trim().length > 0), lang);
  }
  assert.deepEqual(Object.keys(STRINGS), ['en', 'fr', 'de', 'it', 'es']);
  assert.equal(say('it', 'obverse'), 'Dritto');
  assert.equal(say('es', 'idleTitle'), '¿Sigue ahí?');
  assert.equal(say('pt', 'obverse'), 'Obverse');
  assert.equal(languageName('pt'), 'pt');
  // a band by its name, in capitals, in every language; visible light in the visitor's words
  assert.deepEqual([bandName('ir', 'de'), bandName(null, 'de'), bandName(undefined, 'fr')], ['IR', 'Sichtbares Licht', STRINGS.fr.bandVisible]);
});

test('prose keeps its small markup and turns links into elements the app makes', () => {
  const doc = page();
  const links = [];
  const fragment = renderProse(demo.coin.get('aurelia').description.get('en'), doc, (target) => {
    links.push(target);
    return doc.createElement('a');
  });
  const p = fragment.firstChild;
  assert.equal(p.tagName, 'p');
  assert.deepEqual(links, [{ coin: 'moneta', hotspot: undefined }]);
  assert.equal(p.getElementsByTagName('br').length, 1);
  assert.match(p.textContent, /Compare it with the bronze as\./);
});

test('markup outside the allowed set is shown as text, never as elements', () => {
  const source = new DOMParser().parseFromString(
    '<story xml:lang="en"><p>Hi <script>window.hacked=1</script><img src="x" onerror="alert(1)"/> <em>ok</em></p><div>loose</div></story>',
    'text/xml',
  ).documentElement;
  const doc = page();
  const fragment = renderProse(source, doc, () => doc.createElement('a'));
  const container = doc.createElement('div');
  container.appendChild(fragment);
  assert.equal(container.getElementsByTagName('script').length, 0);
  assert.equal(container.getElementsByTagName('img').length, 0);
  assert.equal(container.getElementsByTagName('em').length, 1);
  assert.match(container.textContent, /<script>window.hacked=1<\/script>/);
  assert.match(container.textContent, /<img src="x" onerror="alert\(1\)"><\/img>/);
  assert.match(container.textContent, /<div>loose<\/div>/);
  // Escaped markup in the XML is text from the start.
  const alpha = renderProse(fixture.coin.get('alpha').description.get('en'), doc, () => doc.createElement('a'));
  assert.match(alpha.firstChild.textContent, /<script>window.hacked = 1<\/script>/);
});

test('routes round-trip, with language, light and view', () => {
  const route = { screen: 'hotspot', coin: 'aurelia', side: 'reverse', hotspot: 'h 1', lang: 'fr',
    light: [0.1, -0.2, 0.9747], view: { zoom: 2.5, center: [100.5, 20], rotation: 30 } };
  const hash = formatRoute(route);
  assert.equal(hash, '#/coin/aurelia/reverse/hotspot/h%201?lang=fr&light=0.1,-0.2,0.9747&view=2.5,100.5,20,30');
  assert.deepEqual(parseRoute(hash), route);
  assert.deepEqual(parseRoute(''), { screen: 'home' });
  assert.deepEqual(parseRoute('#/category/silver'), { screen: 'category', category: 'silver' });
  assert.deepEqual(parseRoute('#/coin/x?light=1,2'), { screen: 'coin', coin: 'x', side: 'obverse' });
});

test('two routes are the same place whatever their language, light and view', () => {
  const coin = parseRoute('#/coin/a/obverse?lang=fr&light=0,0,1&view=2,1,1,0');
  assert.ok(samePlace(coin, parseRoute('#/coin/a/obverse')));
  assert.ok(!samePlace(coin, parseRoute('#/coin/a/reverse')));
  assert.ok(!samePlace(coin, parseRoute('#/coin/a/obverse/hotspot/h')));
  assert.ok(!samePlace(parseRoute('#/category/x'), parseRoute('#/category/y')));
});

test('hotspot buttons follow the view and are never smaller than a finger', () => {
  const camera = new Camera({ width: 512, height: 512 });
  camera.setViewport(512, 512);
  camera.set({ zoom: 2, center: [256, 256], rotation: 30 });
  const anchor = [200, 180]; // the layer's origin, wherever it was put
  const { at, rotation } = layerPlace(camera, anchor);
  const a = (rotation * Math.PI) / 180;
  const onScreenAt = ([x, y]) => [at[0] + Math.cos(a) * x - Math.sin(a) * y, at[1] + Math.sin(a) * x + Math.cos(a) * y];
  for (const region of [{ kind: 'rect', x: 300, y: 256, width: 10, height: 4 }, { kind: 'circle', x: 100, y: 400, r: 80 }]) {
    const box = regionBox(region);
    const r = buttonRect(box, camera.scale(), anchor);
    const [cx, cy] = onScreenAt([r.left + r.width / 2, r.top + r.height / 2]);
    const [ex, ey] = camera.imageToScreen(box.center);
    assert.ok(Math.hypot(cx - ex, cy - ey) < 1e-9, `${region.kind} at ${cx},${cy}, not ${ex},${ey}`);
    assert.equal(r.width, Math.max(MIN_TOUCH_PX, box.size[0] * camera.scale()));
    assert.equal(r.height, Math.max(MIN_TOUCH_PX, box.size[1] * camera.scale()));
  }
  assert.deepEqual(regionBox({ kind: 'polygon', points: [[0, 0], [10, 0], [10, 30]] }), { center: [5, 15], size: [10, 30] });
});

test('a view shows the buttons that meet it, largest first, up to a limit', () => {
  const boxes = [[10, 10, 4], [50, 50, 30], [90, 90, 8], [500, 500, 100], [12, 88, 8]]
    .map(([x, y, d]) => ({ center: [x, y], size: [d, d] }));
  const order = largestFirst(boxes);
  assert.deepEqual([order[0], order[1], order.at(-1)], [3, 1, 0]);
  assert.deepEqual(new Set(order.slice(2, 4)), new Set([2, 4])); // the same size
  const view = [[0, 0], [100, 0], [100, 100], [0, 100]];
  assert.deepEqual(onScreen(boxes, order, view, 1, 10), order.filter((i) => i !== 3));
  assert.deepEqual(onScreen(boxes, order, view, 1, 2), order.slice(1, 3));
  // Of many spots alike, those shown spread over the view, and a small pan keeps most of them.
  const grid = Array.from({ length: 10000 }, (_, i) => ({ center: [(i % 100) + 0.5, Math.floor(i / 100) + 0.5], size: [0.2, 0.2] }));
  const spread = largestFirst(grid);
  const shown = onScreen(grid, spread, view, 1, 400);
  const quadrants = [0, 0, 0, 0];
  for (const i of shown) quadrants[(grid[i].center[0] < 50 ? 0 : 1) + (grid[i].center[1] < 50 ? 0 : 2)] += 1;
  assert.ok(quadrants.every((q) => q > 60), `shown per quadrant: ${quadrants}`);
  const panned = new Set(onScreen(grid, spread, view.map(([x, y]) => [x + 5, y]), 1, 400));
  assert.ok(shown.filter((i) => panned.has(i)).length > 300, 'a pan of 5 % keeps most buttons');
  // A finger-sized button reaches into the view from a centre just outside it.
  const edge = [{ center: [-10, 50], size: [2, 2] }];
  assert.deepEqual(onScreen(edge, [0], view, 30, 10), [0]);
  assert.deepEqual(onScreen(edge, [0], view, 10, 10), []);
});

test('a content path becomes a URL segment by segment', () => {
  assert.equal(pathUrl('content/media/a #1 ?50%.svg'), 'content/media/a%20%231%20%3F50%25.svg');
  assert.equal(pathUrl('faces/münze-obverse/info.json'), 'faces/m%C3%BCnze-obverse/info.json');
  assert.equal(pathUrl('thumbs/alpha-obverse.png'), 'thumbs/alpha-obverse.png');
});

test('show me glides from the view to the curator\'s, the shorter way round', () => {
  const from = { light: [0, 0, 1], view: { zoom: 1, center: [0, 0], rotation: 350 } };
  const show = { light: [1, 0, 0], zoom: 4, rotation: 10 };
  assert.deepEqual(showMeAt(from, show, 0), { light: [0, 0, 1], view: from.view });
  const half = showMeAt(from, show, 0.5);
  assert.ok(Math.abs(half.view.zoom - 2) < 1e-12 && Math.abs(half.view.rotation - 360) < 1e-12);
  assert.deepEqual(half.view.center, [0, 0]);
  const end = showMeAt(from, show, 1);
  assert.deepEqual([end.light, end.view.zoom, end.view.rotation], [[1, 0, 0], 4, 370]);
});

test('the idle watch warns, counts down, is cancelled by a touch, and resets at zero', () => {
  const timers = fakeTimers();
  const events = [];
  const watch = new IdleWatch({
    timeout: 10, countdown: 3, timers,
    onWarn: (left) => events.push(`warn ${left}`), onTick: (left) => events.push(`tick ${left}`),
    onCancel: () => events.push('cancel'), onReset: () => events.push('reset'),
  });
  watch.restart();
  timers.advance(9000);
  watch.activity(); // a touch before the timeout: no warning
  timers.advance(9000);
  assert.deepEqual(events, []);
  timers.advance(2500); // the warning at 19 s, a tick at 20 s
  assert.deepEqual(events, ['warn 3', 'tick 2']);
  watch.activity();
  assert.deepEqual(events, ['warn 3', 'tick 2', 'cancel']);
  events.length = 0;
  timers.advance(13000);
  assert.deepEqual(events, ['warn 3', 'tick 2', 'tick 1', 'tick 0', 'reset']);
  assert.equal(watch.warning, false);
});

test('cards take the columns that make them largest for their number and the screen\'s shape', () => {
  // a wide screen puts a few cards in one row, a tall one stacks them; many cards make a near-square grid
  assert.deepEqual([1, 2, 3, 4].map((n) => columnsFor(n, 2.2)), [1, 2, 3, 4]);
  assert.deepEqual([1, 2, 3].map((n) => columnsFor(n, 0.75)), [1, 1, 2]);
  assert.equal(columnsFor(12, 2.2), 6);
  assert.equal(columnsFor(12, 0.75), 3);
  for (const n of [1, 5, 9, 30]) for (const shape of [0.5, 1, 2.2]) {
    const columns = columnsFor(n, shape);
    assert.ok(columns >= 1 && columns <= n, `${n} cards, shape ${shape}: ${columns} columns`);
  }
});
