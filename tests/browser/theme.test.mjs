// A museum's own look, set in the collection XML: its colours on every screen,
// its fonts (files from the site itself) on titles and text, its logo and its
// attract call; and media on the collection, a category and a coin.

import { test } from 'node:test';
import assert from 'node:assert/strict';

import { testSite } from './harness.mjs';

const site = testSite('relume-theme-', { themed: true });
const SHOTS = process.env.RELUME_SHOTS;

async function open(query, hash, viewport = { width: 1920, height: 1080 }) {
  const context = await site.browser.newContext({ viewport, hasTouch: true });
  const page = await context.newPage();
  const errors = [];
  const outside = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('request', (r) => { if (!r.url().startsWith(site.server.url)) outside.push(r.url()); });
  await page.goto(`${site.server.url}${query}${hash}`);
  await page.waitForFunction(() => window.relume && document.fonts.status === 'loaded');
  return { context, page, errors, outside };
}

test('the theme\'s colours, fonts and logo are on the home screen, and its media under the introduction', async () => {
  const { context, page, errors, outside } = await open('?idle=600', '#/');
  await page.waitForFunction(() => [...document.images].every((i) => i.complete));
  if (SHOTS) await page.screenshot({ path: `${SHOTS}/themed-home.png` });
  const look = await page.evaluate(() => {
    const style = (selector) => getComputedStyle(document.querySelector(selector));
    const loaded = [...document.fonts].filter((f) => f.status === 'loaded').map((f) => f.family.replace(/"/g, ''));
    const logo = document.querySelector('.bar .logo');
    return {
      ground: getComputedStyle(document.body).backgroundColor, panel: style('.bar').backgroundColor,
      ink: style('h1').color, title: style('h1').fontFamily, text: style('.introduction').fontFamily,
      loaded, logo: logo && logo.naturalWidth > 0 && logo.getBoundingClientRect().height >= 40,
      media: [...document.querySelectorAll('.home-screen .media')].map((f) => [f.querySelector('img').naturalWidth > 0, f.textContent]),
    };
  });
  assert.equal(look.ground, 'rgb(15, 23, 32)');
  assert.equal(look.panel, 'rgb(23, 34, 46)');
  assert.equal(look.ink, 'rgb(242, 239, 230)');
  assert.match(look.title, /^"?Relume display"?,/);
  assert.match(look.text, /^"?Relume text"?,/);
  assert.deepEqual(look.loaded.sort(), ['Relume display', 'Relume text'], 'both of the theme\'s fonts load');
  assert.ok(look.logo, 'the logo shows in the bar');
  assert.deepEqual(look.media, [[true, 'Of the cabinet']]);
  assert.deepEqual(errors, []);
  assert.deepEqual(outside, [], 'nothing is fetched from outside the site');
  await context.close();
});

test('a category and a coin show their own media; the attract loop calls in the theme\'s words with its logo', async () => {
  // The timeout itself is kiosk.test.mjs's: here the countdown is started by hand, so a slow page load cannot run it out first.
  const { context, page, errors } = await open('?idle=600&countdown=1', '#/category/first');
  await page.waitForSelector('.category-screen .media img');
  assert.equal(await page.textContent('.category-screen .media figcaption'), 'Of the room');
  await page.click('.card');
  await page.waitForSelector('.details .media img');
  assert.equal(await page.textContent('.details .media figcaption'), 'Of the coin');
  await page.evaluate(() => window.relume.kiosk.idle.warn());
  await page.waitForSelector('.attract:not([hidden])');
  await page.waitForFunction(() => document.querySelector('.attract-logo')?.complete);
  if (SHOTS) await page.screenshot({ path: `${SHOTS}/themed-attract.png` });
  assert.equal(await page.textContent('.attract-call'), 'Touch to light a coin');
  assert.ok(await page.evaluate(() => document.querySelector('.attract-logo').naturalWidth > 0));
  assert.deepEqual(errors, []);
  await context.close();
});

test('the app\'s end takes the theme off the page: no colour, font or face of it left', async () => {
  const { context, page } = await open('?idle=600', '#/');
  const left = await page.evaluate(() => {
    window.relume.destroy();
    return { style: document.documentElement.getAttribute('style') ?? '', fonts: [...document.fonts].map((f) => f.family) };
  });
  assert.deepEqual(left, { style: '', fonts: [] });
  await context.close();
});
