// The kiosk and website in Debian's Chromium, on the test collection
// (tests/fixtures/collection) built by `relume site`.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';

import { relume, testSite } from './harness.mjs';

const site = testSite('relume-kiosk-');

async function open(query = '', hash = '', options = {}) {
  const context = await site.browser.newContext({ viewport: { width: 1280, height: 800 }, ...options });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const csp = await watchCsp(page);
  await page.goto(`${site.server.url}${query}${hash}`);
  await page.waitForFunction(() => window.relume);
  return { context, page, errors, csp };
}

export const POLICY = "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
  + "media-src 'self' blob:; connect-src 'self'; font-src 'self'; object-src 'none'; base-uri 'self'; form-action 'none'";

/** Content-Security-Policy violations in a page, from its events and its console; call `read()` for the list. */
async function watchCsp(page) {
  const console = [];
  page.on('console', (m) => { if (/Content.Security.Policy/i.test(m.text())) console.push(m.text()); });
  await page.addInitScript(() => {
    window.cspViolations = [];
    document.addEventListener('securitypolicyviolation', (e) => window.cspViolations.push(`${e.violatedDirective}: ${e.blockedURI}`));
  });
  return { read: async () => [...console, ...await page.evaluate(() => window.cspViolations)] };
}

const idle = (page) => page.evaluate(() => window.relume.viewer.whenIdle());
/** Whether `text` shows on screen within a few seconds (screens render on the next hash change). */
const visible = (page, text) => page.getByText(text, { exact: false }).filter({ visible: true }).first()
  .waitFor({ timeout: 5000 }).then(() => true, () => false);

test('in Italian every word the kiosk itself shows, on every screen a visitor walks, is Italian', async () => {
  const { STRINGS } = await import('../../web/kiosk/strings.js');
  const { context, page, errors } = await open('?idle=600', '#/?lang=it', { hasTouch: true });
  const screens = [];
  const read = async () => screens.push(await page.evaluate(() => document.body.innerText));
  assert.ok(await visible(page, 'Italiano'));
  await read();
  await page.getByRole('button', { name: /Second room/ }).tap();
  assert.ok(await visible(page, 'Beta coin'));
  await read();
  await page.getByRole('button', { name: /Alpha coin/ }).tap();
  await idle(page);
  await read();
  await page.locator('.relume-overlay button[aria-label="The centre"]').tap();
  assert.ok(await visible(page, 'The middle of the coin.'));
  await read();
  const text = screens.join('\n');
  // each language's own name stays as it is (the switch offers "English" on an Italian screen)
  const own = Object.keys(STRINGS.en).filter((key) => key !== 'language' && STRINGS.it[key] !== STRINGS.en[key]);
  const italian = own.filter((key) => text.includes(STRINGS.it[key]));
  const english = own.filter((key) => STRINGS.en[key].length > 3 && text.includes(STRINGS.en[key]));
  assert.ok(italian.length >= 10, `Italian words shown: ${italian}`);
  assert.deepEqual(english.map((key) => STRINGS.en[key]), [], 'English words on an Italian kiosk');
  if (process.env.RELUME_SHOTS) await page.screenshot({ path: `${process.env.RELUME_SHOTS}/kiosk-italian.png` });
  assert.deepEqual(errors, []);
  await context.close();
});

test('a visitor goes home -> category -> coin -> hotspot -> show me -> flip -> language, by touch, within the CSP', async () => {
  const { context, page, errors, csp } = await open('?idle=600', '', { hasTouch: true });
  assert.equal(await page.getAttribute('meta[http-equiv=Content-Security-Policy]', 'content'), POLICY);
  assert.ok(await visible(page, 'Two coins to test the kiosk.'));
  await page.getByRole('button', { name: /Second room/ }).tap();
  assert.ok(await visible(page, 'Beta coin'));
  await page.getByRole('button', { name: /Alpha coin/ }).tap();
  await idle(page);
  assert.ok(await visible(page, 'year one'));
  const spot = page.locator('.relume-overlay button[aria-label="The centre"]');
  const box = await spot.boundingBox();
  assert.ok(box.width >= 44 && box.height >= 44, JSON.stringify(box));
  await spot.tap();
  assert.ok(await visible(page, 'The middle of the coin.'));
  assert.equal(await page.locator('.story img[alt="A drawing."]').count(), 1);
  await page.waitForFunction(() => document.querySelector('.story img[alt="A drawing."]').naturalWidth > 0);
  await page.getByRole('button', { name: 'Show me' }).tap();
  const n = Math.hypot(-0.6, 0.3, 0.742);
  const target = [-0.6 / n, 0.3 / n, 0.742 / n];
  // the move takes about a second; a loaded machine draws fewer of its frames, never a different end
  await page.waitForFunction((t) => window.relume.viewer.light.every((v, i) => Math.abs(v - t[i]) < 1e-6)
    && Math.abs(window.relume.viewer.view.rotation - 30) < 1e-6, target, { timeout: 10000 }).catch(() => {});
  const { light, view } = await page.evaluate(() => ({ light: window.relume.viewer.light, view: window.relume.viewer.view }));
  target.forEach((v, i) => assert.ok(Math.abs(light[i] - v) < 1e-6, `light ${light}`));
  assert.ok(Math.abs(view.zoom - 2) < 1e-6 && Math.abs(view.rotation - 30) < 1e-6, JSON.stringify(view));
  assert.ok(Math.abs(view.center[0] - 64) < 1e-6 && Math.abs(view.center[1] - 64) < 1e-6);
  await page.getByRole('button', { name: 'Close' }).tap();
  await page.getByRole('button', { name: /Turn the coin over/ }).tap();
  await page.waitForFunction(() => window.relume.viewer.face?.base.includes('alpha-reverse'));
  await idle(page);
  assert.ok(await visible(page, 'Reverse'));
  await page.getByRole('button', { name: 'Deutsch' }).tap();
  assert.ok(await visible(page, 'Alpha-Münze'));
  assert.ok(await visible(page, 'Jahr eins'));
  assert.equal(await page.evaluate(() => document.documentElement.lang), 'de');
  assert.deepEqual(errors, []);
  assert.deepEqual(await csp.read(), []);
  // The watch sees what the policy blocks: an inline script, an inline style.
  await page.evaluate(() => {
    document.head.appendChild(Object.assign(document.createElement('script'), { textContent: 'window.ran = 1' }));
    document.head.appendChild(Object.assign(document.createElement('style'), { textContent: 'body { color: red }' }));
  });
  await page.waitForFunction(() => window.cspViolations.length >= 2);
  assert.equal(await page.evaluate(() => window.ran), undefined);
  await context.close();
});

test('a visitor switches the coin between natural light, shine and relief, by touch; a show with a mode restores it', async () => {
  const { context, page, errors, csp } = await open('?idle=600', '#/coin/alpha/obverse', { hasTouch: true });
  await idle(page);
  const buttons = page.locator('.enhance button');
  assert.deepEqual(await buttons.allTextContents(), ['Natural light', 'Shine', 'Relief only']);
  for (const box of await Promise.all((await buttons.all()).map((b) => b.boundingBox()))) {
    assert.ok(box.width >= 44 && box.height >= 44, JSON.stringify(box));
  }
  const pixels = {};
  for (const [label, mode] of [['Shine', 'specular'], ['Relief only', 'shading'], ['Natural light', 'relight']]) {
    await page.getByRole('button', { name: label }).tap();
    await idle(page);
    assert.equal(await page.evaluate(() => window.relume.viewer.mode), mode);
    assert.equal(await page.getByRole('button', { name: label }).getAttribute('aria-pressed'), 'true');
    if (process.env.RELUME_SHOTS) await page.screenshot({ path: `${process.env.RELUME_SHOTS}/kiosk-${mode}.png` });
    pixels[mode] = await page.evaluate(() => window.relume.viewer.snapshot().then((b) => b.arrayBuffer()).then((a) => a.byteLength));
  }
  assert.ok(new Set(Object.values(pixels)).size === 3, `each mode draws its own image: ${JSON.stringify(pixels)}`);
  // a language switch keeps the mode; a hotspot's show with a mode restores it
  await page.getByRole('button', { name: 'Shine' }).tap();
  await page.getByRole('button', { name: 'Deutsch' }).tap();
  assert.ok(await visible(page, 'Glanz'));
  assert.equal(await page.evaluate(() => window.relume.viewer.mode), 'specular');
  await page.getByRole('button', { name: 'English' }).tap();
  await page.evaluate(() => { window.relume.model.hotspot.get('alpha-centre').show.mode = 'shading'; });
  await page.locator('.relume-overlay button[aria-label="The centre"]').tap();
  await page.getByRole('button', { name: 'Show me' }).tap();
  await page.waitForFunction(() => window.relume.viewer.mode === 'shading');
  assert.equal(await page.getByRole('button', { name: 'Relief only' }).getAttribute('aria-pressed'), 'true');
  // a curator's show may ask for a mode the kiosk's buttons do not offer
  await page.evaluate(() => Object.assign(window.relume.model.hotspot.get('alpha-centre').show, { mode: 'diffuse-gain', params: { gain: 2.5 } }));
  await page.getByRole('button', { name: 'Show me' }).tap();
  await page.waitForFunction(() => window.relume.viewer.mode === 'diffuse-gain');
  assert.equal(await page.evaluate(() => window.relume.viewer.params['diffuse-gain'].gain), 2.5);
  assert.deepEqual(errors, []);
  assert.deepEqual(await csp.read(), []);
  await context.close();
});

test("the website's study panel draws every mode the face has, its sliders move the mode's parameters, a link keeps both", async () => {
  const { context, page, errors, csp } = await open('?website', '#/coin/alpha/obverse');
  await idle(page);
  const panel = page.locator('details.study');
  await panel.locator('summary').click();
  const modes = await panel.locator('select option').evaluateAll((options) => options.map((o) => o.value));
  const every = await page.evaluate(async () => Object.keys((await import('/viewer/modes.js')).MODES));
  assert.deepEqual(new Set(modes), new Set(every.filter((m) => m !== 'map'))); // a face without analysis maps (study.test.mjs has one)
  await panel.locator('select').selectOption('diffuse-gain');
  await idle(page);
  assert.equal(await page.evaluate(() => window.relume.viewer.mode), 'diffuse-gain');
  const gain = panel.locator('input[data-param="gain"]');
  await gain.fill('3');
  await idle(page);
  assert.equal(await page.evaluate(() => window.relume.viewer.params['diffuse-gain'].gain), 3);
  assert.equal(await panel.locator('output').textContent(), '3');
  if (process.env.RELUME_SHOTS) await page.screenshot({ path: `${process.env.RELUME_SHOTS}/website-study.png` });
  await page.waitForFunction(() => location.hash.includes('params=gain:3'));
  const link = await page.evaluate(() => location.href);
  assert.match(link, /mode=diffuse-gain&params=gain:3/);
  for (const mode of ['unsharp-image', 'unsharp-normals', 'specular']) {
    await panel.locator('select').selectOption(mode);
    await idle(page);
    assert.equal(await page.evaluate(() => window.relume.viewer.mode), mode);
  }
  // a visitor who opens the link sees that mode at those parameters
  const again = await context.newPage();
  await again.goto(link);
  await again.waitForFunction(() => window.relume?.viewer?.mode === 'diffuse-gain');
  assert.equal(await again.evaluate(() => window.relume.viewer.params['diffuse-gain'].gain), 3);
  assert.equal(await again.locator('details.study input[data-param="gain"]').inputValue(), '3');
  // a link whose parameters are out of range opens the mode at its defaults (a fresh load: a goto that
  // changes only the hash does not wait for the page to read it)
  await again.goto('about:blank');
  await again.goto(link.replace('gain:3', 'gain:99'));
  await again.waitForFunction(() => window.relume?.viewer?.mode === 'diffuse-gain');
  assert.equal(await again.evaluate(() => window.relume.viewer.params['diffuse-gain'].gain), 1.5);
  assert.deepEqual(errors, []);
  assert.deepEqual(await csp.read(), []);
  await context.close();
});

test('the kiosk offers its named enhancements only, never the study panel or another mode from a link', async () => {
  const { context, page, errors } = await open('?kiosk&idle=600', '#/coin/alpha/obverse?mode=unsharp-image');
  await idle(page);
  assert.equal(await page.locator('details.study').count(), 0);
  assert.equal(await page.evaluate(() => window.relume.viewer.mode), 'relight');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the face page opens a face of the site within the CSP', async () => {
  const context = await site.browser.newContext({ viewport: { width: 400, height: 400 } });
  const page = await context.newPage();
  const csp = await watchCsp(page);
  await page.goto(`${site.server.url}face.html?face=faces/alpha-reverse/info.json`);
  await page.waitForFunction(() => window.viewer?.face);
  await page.evaluate(() => window.viewer.whenIdle());
  assert.equal(await page.getAttribute('meta[http-equiv=Content-Security-Policy]', 'content'), POLICY);
  assert.equal(await page.evaluate(() => getComputedStyle(document.getElementById('viewer')).position), 'fixed'); // face.css applies
  assert.deepEqual(await csp.read(), []);
  await context.close();
});

test('after the idle timeout a countdown, then a full reset into the attract loop; a touch ends it', async () => {
  const { context, page } = await open('?idle=600&countdown=2', '#/coin/alpha/obverse/hotspot/alpha-centre?lang=de', { hasTouch: true });
  await idle(page);
  assert.ok(await visible(page, 'Die Mitte der Münze.'));
  assert.deepEqual(await page.evaluate(() => { const { timeout, countdown } = window.relume.kiosk.idle.options; return { timeout, countdown }; }),
    { timeout: 600, countdown: 2 }, 'the URL sets the idle timeout and countdown');
  // Kiosk mode: no selection, no context menu, no page zoom.
  const kiosk = await page.evaluate(() => ({
    select: getComputedStyle(document.body).userSelect,
    menu: !document.body.dispatchEvent(new MouseEvent('contextmenu', { bubbles: true, cancelable: true })),
    zoom: !document.body.dispatchEvent(new WheelEvent('wheel', { bubbles: true, cancelable: true, ctrlKey: true, deltaY: -100 })),
    viewport: document.querySelector('meta[name=viewport]').content,
  }));
  assert.deepEqual(kiosk, { select: 'none', menu: true, zoom: true,
    viewport: 'width=device-width, initial-scale=1, maximum-scale=1, user-scalable=no' });
  // The timeout shortened only now: with 2 s from the page's start, a slow load on a busy machine
  // ran it out before the story was checked.
  await page.evaluate(() => { const watch = window.relume.kiosk.idle; watch.options.timeout = 2; watch.restart(); });
  await page.waitForSelector('.idle-warning:not([hidden])', { timeout: 5000 });
  assert.match(await page.textContent('.idle-warning'), /Sind Sie noch da\?/);
  await page.waitForSelector('.attract:not([hidden])', { timeout: 5000 });
  const state = await page.evaluate(() => ({
    lang: document.documentElement.lang, story: document.querySelector('.story').hidden,
    view: window.relume.viewer.view, featured: window.relume.viewer.face.base,
  }));
  assert.equal(state.lang, 'en');
  assert.equal(state.story, true);
  assert.equal(state.view.zoom, 1);
  assert.ok(state.featured.includes('alpha-obverse'));
  const before = await page.evaluate(() => window.relume.viewer.light);
  // a loaded machine may skip frames for a while: the light must move within seconds, not by a given frame
  const swept = await page.waitForFunction((b) => window.relume.viewer.light.some((v, k) => v !== b[k]), before, { timeout: 5000 })
    .then(() => true, () => false);
  assert.ok(swept, 'the attract loop sweeps the light');
  await page.touchscreen.tap(400, 400);
  await page.waitForFunction(() => document.querySelector('.attract').hidden);
  assert.ok(await visible(page, 'Two coins to test the kiosk.'));
  await context.close();
});

test('on the website a deep link restores light and view, and back and forward work', async () => {
  const { context, page, errors } = await open('?website', '#/coin/beta/obverse?light=-0.5,0.5,0.7071&view=2,60,50,15');
  await idle(page);
  const state = await page.evaluate(() => ({ light: window.relume.viewer.light, view: window.relume.viewer.view }));
  assert.ok(Math.abs(state.light[0] + 0.5) < 1e-3 && Math.abs(state.light[1] - 0.5) < 1e-3);
  assert.deepEqual(state.view, { zoom: 2, center: [60, 50], rotation: 15 });
  await page.locator('.hotspot-list').getByRole('button', { name: 'A square' }).click();
  assert.match(await page.evaluate(() => location.hash), /#\/coin\/beta\/obverse\/hotspot\/beta-poly/);
  await page.getByRole('link', { name: 'the centre of alpha' }).click();
  await page.waitForFunction(() => window.relume.viewer.face?.base.includes('alpha-obverse'));
  assert.ok(await visible(page, 'The middle of the coin.'));
  await page.goBack();
  assert.ok(await visible(page, 'Back to'));
  await page.goBack();
  await page.waitForFunction(() => document.querySelector('.story').hidden);
  assert.match(await page.evaluate(() => location.hash), /^#\/coin\/beta\/obverse(\?|$)/);
  await page.goForward();
  await page.waitForFunction(() => !document.querySelector('.story').hidden);
  // The keyboard alone reaches the coin's controls.
  await page.keyboard.press('Tab');
  assert.notEqual(await page.evaluate(() => document.activeElement.tagName), 'BODY');
  assert.deepEqual(errors, []);
  await context.close();
});

test('on the website a back press just after the light moved is not undone by the address update', async () => {
  // The app writes light and view into the address 250 ms after they change;
  // a back press landing in that window, before its hashchange, was undone.
  const { context, page, errors } = await open('?website', '#/coin/beta/obverse');
  await idle(page);
  for (const delay of [200, 235, 240, 245, 250, 255, 300]) {
    await page.evaluate(() => { location.hash = '#/coin/beta/obverse/hotspot/beta-poly'; });
    await page.waitForFunction(() => !document.querySelector('.story').hidden);
    await page.evaluate((ms) => {
      window.relume.viewer.setLight(0.1, 0.2);
      const start = performance.now();
      while (performance.now() - start < ms); // the write falls due around the back press
      history.back();
    }, delay);
    // the back press handled (however loaded the machine), then past the address write that was due
    await page.waitForFunction(() => !/hotspot/.test(location.hash) && document.querySelector('.story').hidden, null, { timeout: 10000 })
      .catch(() => {});
    await page.waitForTimeout(500);
    const state = await page.evaluate(() => ({ hash: location.hash, story: !document.querySelector('.story').hidden }));
    assert.deepEqual([state.story, /hotspot/.test(state.hash)], [false, false], `${delay} ms: ${JSON.stringify(state)}`);
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('curator text that looks like markup is shown as text and never runs', async () => {
  const { context, page } = await open('?website', '#/coin/alpha/obverse');
  await idle(page);
  const text = await page.textContent('.details .description');
  assert.match(text, /<script>window.hacked = 1<\/script>/);
  assert.match(text, /<img src=x onerror="window.hacked = 2">/);
  assert.equal(await page.evaluate(() => window.hacked), undefined);
  assert.equal(await page.locator('.details img').count(), 0);
  await context.close();
});

test('a pinch that starts on a hotspot moves the coin, and hotspots stay finger-sized when zoomed out', async () => {
  const { context, page } = await open('?idle=600', '#/coin/alpha/obverse', { hasTouch: true });
  await idle(page);
  const spot = page.locator('.relume-overlay button[aria-label="The rim"]');
  const box = await spot.boundingBox();
  const cdp = await context.newCDPSession(page);
  const touch = (type, points) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: points.map(([x, y], id) => ({ x, y, id })) });
  const a = [box.x + box.width / 2, box.y + box.height / 2];
  const b = [a[0] + 60, a[1] + 120];
  await touch('touchStart', [a, b]);
  for (let k = 1; k <= 8; k++) await touch('touchMove', [[a[0] - 5 * k, a[1] - 10 * k], [b[0] + 5 * k, b[1] + 10 * k]]);
  await touch('touchEnd', []);
  const view = await page.evaluate(() => window.relume.viewer.view);
  assert.ok(view.zoom > 1.5, `zoom ${view.zoom}`);
  assert.match(await page.evaluate(() => location.hash), /^#\/coin\/alpha\/obverse/);
  assert.equal(await page.locator('.story').isHidden(), true);
  await page.evaluate(() => window.relume.viewer.setView({ zoom: 0.5 }));
  for (const b2 of await page.locator('.relume-overlay button').all()) {
    const size = await b2.boundingBox();
    assert.ok(size.width >= 44 && size.height >= 44, JSON.stringify(size));
  }
  await context.close();
});

test('a face with 2,000 hotspots: at most 400 finger-sized buttons on the coin and in the list, where their regions are', async () => {
  const { context, page, errors } = await open('?website', '#/coin/beta/obverse');
  await idle(page);
  const frames = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await page.evaluate(() => {
    const app = window.relume;
    const spots = Array.from({ length: 2000 }, (_, k) => ({
      id: `many-${k}`, coin: 'beta', side: 'obverse', region: { kind: 'circle', x: 4 + (k % 45) * 2.7, y: 4 + Math.floor(k / 45) * 2.7, r: 1 },
      title: new Map([['en', `Spot ${k}`]]), story: new Map(), media: [], show: null,
    }));
    app.model.coin.get('beta').faces.obverse.hotspots = spots;
    for (const spot of spots) app.model.hotspot.set(spot.id, spot);
    app.render(app.route);
  });
  await frames();
  const state = await page.evaluate(() => {
    const camera = window.relume.viewer.camera;
    const buttons = [...document.querySelectorAll('.relume-overlay .hotspot')];
    const index = (b) => Number(b.dataset.hotspot.slice(5));
    const misplaced = buttons.filter((b) => {
      const k = index(b);
      const [x, y] = camera.imageToScreen([4 + (k % 45) * 2.7, 4 + Math.floor(k / 45) * 2.7]);
      const r = b.getBoundingClientRect();
      const v = document.querySelector('.coin-viewer').getBoundingClientRect();
      return Math.hypot(r.x + r.width / 2 - v.x - x, r.y + r.height / 2 - v.y - y) > 1 || r.width < 44 || r.height < 44;
    });
    for (const b of buttons) b.seen = true;
    return {
      buttons: buttons.length, misplaced: misplaced.length, ordered: buttons.every((b, i) => i === 0 || index(buttons[i - 1]) < index(b)),
      listed: document.querySelectorAll('.hotspot-list button').length, more: document.querySelector('.more-hotspots')?.textContent,
    };
  });
  assert.deepEqual(state, { buttons: 400, misplaced: 0, ordered: true, listed: 400, more: 'and 1,600 more on the coin: zoom in to find them' });
  await page.evaluate(() => window.relume.viewer.setView({ center: [66, 64], rotation: 5 }));
  await frames();
  const kept = await page.evaluate(() => [...document.querySelectorAll('.relume-overlay .hotspot')].filter((b) => b.seen).length);
  assert.ok(kept > 300, `${kept} of 400 buttons kept through a small pan`);
  await page.locator('.relume-overlay .hotspot').first().click();
  assert.match(await page.evaluate(() => location.hash), /#\/coin\/beta\/obverse\/hotspot\/many-\d+/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a story takes the focus, Escape closes it, and reduced motion skips the animation', async () => {
  const { context, page } = await open('?website', '#/coin/alpha/obverse', { reducedMotion: 'reduce' });
  await idle(page);
  await page.locator('.hotspot-list').getByRole('button', { name: 'The centre' }).press('Enter');
  await page.waitForFunction(() => document.activeElement?.textContent === 'The centre');
  // every zoom set from the click on: reduced motion jumps from 1 to the show's 2, none between, however slow the frames come
  await page.evaluate(() => {
    const { viewer } = window.relume;
    const setView = viewer.setView.bind(viewer);
    window.zooms = [];
    viewer.setView = (view) => { window.zooms.push(view.zoom); return setView(view); };
  });
  await page.getByRole('button', { name: 'Show me' }).click();
  await page.waitForFunction(() => Math.abs(window.relume.viewer.view.zoom - 2) < 1e-6);
  const zooms = await page.evaluate(() => window.zooms);
  assert.ok(zooms.length > 0 && zooms.every((z) => z === 1 || Math.abs(z - 2) < 1e-6), JSON.stringify(zooms));
  await page.keyboard.press('Escape');
  await page.waitForFunction(() => document.querySelector('.story').hidden);
  await context.close();
});

test("the website's study panel switches a face's spectral bands, a link keeps the band, and the kiosk draws visible light", async () => {
  // beta's obverse rebuilt with an infrared band (a session of the same size), last: the other tests see it as built
  const session = join(site.work, 'banded');
  relume('synth', session, '--size', 128, '--lights', 16, '--test-lights', 0, '--bands', 'ir');
  const face = join(site.work, 'site', 'faces', 'beta-obverse');
  relume('build', session, '--out', face, '--basis', 'hsh3', '--band', `ir=${join(session, 'ir')}`);
  const { context, page, errors } = await open('?website', '#/coin/beta/obverse');
  await idle(page);
  await page.locator('details.study summary').click();
  const bands = page.locator('details.study select.bands');
  assert.deepEqual(await bands.locator('option').allTextContents(), ['Visible light', 'IR', 'False-colour composite']);
  await bands.selectOption('ir');
  await idle(page);
  assert.equal(await page.evaluate(() => window.relume.viewer.band), 'ir');
  if (process.env.RELUME_SHOTS) await page.screenshot({ path: `${process.env.RELUME_SHOTS}/website-band.png` });
  await page.waitForFunction(() => location.hash.includes('band=ir'));
  const link = await page.evaluate(() => location.href);
  const again = await context.newPage();
  await again.goto(link);
  await again.waitForFunction(() => window.relume?.viewer?.band === 'ir');
  assert.equal(await again.locator('details.study select.bands').inputValue(), 'ir');
  await page.locator('details.study select.bands').selectOption('');
  await idle(page);
  assert.equal(await page.evaluate(() => window.relume.viewer.band), null);
  await page.waitForFunction(() => !location.hash.includes('band='));
  const kiosk = await context.newPage();
  await kiosk.goto(`${site.server.url}#/coin/beta/obverse?band=ir`);
  await kiosk.waitForFunction(() => window.relume?.viewer?.face);
  await kiosk.evaluate(() => window.relume.viewer.whenIdle());
  assert.equal(await kiosk.evaluate(() => window.relume.viewer.band), null);
  assert.equal(await kiosk.locator('select.bands').count(), 0);
  assert.deepEqual(errors, []);
  await context.close();
});
