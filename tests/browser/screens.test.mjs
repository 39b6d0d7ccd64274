// The kiosk on the screens museums mount, in Debian's Chromium: on each, the coin is the hero
// (at least 60 % of the screen's shorter side across), its details beside it in landscape and
// below it in portrait, nothing runs off the screen or over another part, and text and buttons
// grow with the screen.

import { test } from 'node:test';
import assert from 'node:assert/strict';

import { testSite } from './harness.mjs';

const site = testSite('relume-screens-');
const SHOTS = process.env.RELUME_SHOTS;

/** The boxes of the stage (where the coin is drawn) and of the details, on the coin screen at `width` x `height`. */
async function coinScreen(width, height) {
  const context = await site.browser.newContext({ viewport: { width, height } });
  const page = await context.newPage();
  await page.goto(`${site.server.url}#/coin/alpha/obverse`);
  await page.waitForFunction(() => window.relume?.viewer?.face);
  await page.evaluate(() => window.relume.viewer.whenIdle());
  if (SHOTS) await page.screenshot({ path: `${SHOTS}/coin-${width}x${height}.png` });
  const boxes = await page.evaluate(() => {
    const box = (selector) => {
      const r = document.querySelector(selector).getBoundingClientRect();
      return { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width, height: r.height };
    };
    const sizes = (selector) => [...document.querySelectorAll(selector)].filter((b) => b.offsetParent)
      .map((b) => b.getBoundingClientRect()).map((r) => Math.min(r.width, r.height));
    return { stage: box('.coin-screen .stage'), details: box('.coin-screen .details'),
      scroll: [document.documentElement.scrollWidth, document.documentElement.scrollHeight],
      text: parseFloat(getComputedStyle(document.querySelector('.facts dd')).fontSize),
      smallestButton: Math.min(...sizes('.bar button, .enhance button, .flip, .hotspot-list button')),
      smallestHotspot: Math.min(...sizes('.hotspot')) };
  });
  await context.close();
  return boxes;
}

for (const [width, height] of [[1920, 1080], [3840, 2160], [1080, 1920], [2160, 3840]]) {
  test(`on a ${width}x${height} kiosk the coin takes most of the screen and its details sit ${width > height ? 'beside' : 'below'} it`, async () => {
    const { stage, details, scroll, text, smallestButton, smallestHotspot } = await coinScreen(width, height);
    const coin = Math.min(stage.width, stage.height); // the face is fitted to the stage
    assert.ok(coin >= 0.6 * Math.min(width, height), `the coin is ${coin} px across on ${width}x${height}`);
    if (width > height) assert.ok(details.left >= stage.right - 1, JSON.stringify({ stage, details }));
    else assert.ok(details.top >= stage.bottom - 1, JSON.stringify({ stage, details }));
    for (const b of [stage, details]) assert.ok(b.right <= width + 1 && b.bottom <= height + 1, JSON.stringify(b));
    assert.deepEqual(scroll, [width, height], 'the page itself scrolls');
    // text grows with the screen (20 px on a 1080 px one): a 4K kiosk is read from as far as a 1080p one
    assert.ok(text >= Math.min(width, height) / 54 - 0.5, `details text ${text} px on ${width}x${height}`);
    assert.ok(smallestButton >= 44 * Math.min(width, height) / 1080 - 1, `a button of ${smallestButton} px`);
    assert.ok(smallestHotspot >= 44, `a hotspot of ${smallestHotspot} px`);
  });
}
