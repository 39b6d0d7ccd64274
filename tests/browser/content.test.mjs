// The collection as curators save it: in UTF-16 or ISO-8859-1 with accented
// text in every kind of field, and media files whose names need encoding in
// a URL. Built by `relume site` from the test collection, shown in Chromium.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';

import { launch, makeCollection, relume, serve, tempDir } from './harness.mjs';

const ODD_MEDIA = 'media/a #1 ?50% é.svg';
const ENCODINGS = {
  'UTF-16': (text) => Buffer.concat([Buffer.from([0xff, 0xfe]), Buffer.from(text, 'utf16le')]),
  'ISO-8859-1': (text) => Buffer.from(text, 'latin1'),
};
let work;
let browser;
const sites = {}; // encoding -> {server, bytes}
let expected; // every accented string the collection holds, as shown

/**
 * The test collection with accented text (all of it in Latin-1's range) in
 * every kind of field, a category description and a transcript added, and its
 * image renamed. Returns {text, accented: the strings to find on screen}.
 */
function accentedCollection(source) {
  const accented = [];
  const mark = () => {
    const s = `Ça été «${accented.length}» Ærøñß`;
    accented.push(s);
    return s;
  };
  const lines = 'title|name|date|mint|material|credits|caption';
  let text = source
    .replace(/<category id="first">\s*<name xml:lang="en">First room<\/name>\s*<name xml:lang="de">Erster Raum<\/name>/,
      (m) => `${m}<description xml:lang="en"><p>A room.</p></description>`)
    .replace(/(<caption xml:lang="de">[^<]*<\/caption>)/, '$1<transcript xml:lang="en"><p>Spoken.</p></transcript>')
    .replace(new RegExp(`(<(${lines}) xml:lang="en">)([^<]*)(</\\2>)`, 'g'), (_, open, tag, inner, close) => `${open}${inner} ${mark()}${close}`)
    .replace(/(<(introduction|description|story|transcript) xml:lang="en"><p>)/g, (m) => `${m}${mark()} `)
    .replaceAll('src="media/legend.svg"', `src="${ODD_MEDIA}"`);
  assert.ok(accented.length >= 15, `${accented.length} fields marked`);
  text = text.replace('<?xml version="1.0" encoding="UTF-8"?>', '<?xml version="1.0" encoding="ENCODING"?>');
  return { text, accented };
}

before(async () => {
  work = tempDir('relume-content-');
  const xml = makeCollection(join(work, 'content'));
  copyFileSync(join(dirname(xml), 'media/legend.svg'), join(dirname(xml), ODD_MEDIA));
  const { text, accented } = accentedCollection(readFileSync(xml, 'utf8'));
  expected = accented;
  browser = await launch();
  for (const [encoding, encode] of Object.entries(ENCODINGS)) {
    const bytes = encode(text.replace('ENCODING', encoding));
    const path = join(dirname(xml), `collection-${encoding}.xml`);
    writeFileSync(path, bytes);
    const site = join(work, `site-${encoding}`);
    relume('site', path, '--out', site);
    sites[encoding] = { server: await serve(site), bytes };
  }
});

after(async () => {
  await browser?.close();
  for (const { server } of Object.values(sites)) server.stop();
  rmSync(work, { recursive: true, force: true });
});

// Every screen that shows curator text, the image's story last.
const SCREENS = ['#/', '#/category/first', '#/category/second', '#/coin/alpha/obverse', '#/coin/beta/obverse',
  '#/coin/beta/obverse/hotspot/beta-poly', '#/coin/alpha/obverse/hotspot/alpha-rim', '#/coin/alpha/obverse/hotspot/alpha-centre'];

/**
 * The text shown on every screen a visitor passes,
 * with the page's errors and the failed requests of content and thumbnails. `raw` serves the collection's
 * bytes exactly as encoded (whatever `relume site` made of them).
 */
async function visit(encoding, raw) {
  const { server, bytes } = sites[encoding];
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const errors = [];
  const failed = [];
  page.on('pageerror', (e) => errors.push(e.message));
  // Content and thumbnails (tiles may be cancelled as the test moves on).
  const ours = (url) => /\/(content|thumbs)\//.test(url);
  page.on('requestfailed', (r) => { if (ours(r.url())) failed.push(r.url()); });
  page.on('response', (r) => { if (r.status() >= 400) failed.push(`${r.status()} ${r.url()}`); });
  if (raw) await page.route('**/content/collection.xml', (route) => route.fulfill({ body: bytes, contentType: 'application/xml' }));
  const texts = [];
  for (const hash of SCREENS) {
    await page.goto(`${server.url}?website${hash}`);
    await page.waitForFunction((h) => window.relume && location.hash === h, hash);
    texts.push(await page.evaluate(() => {
      for (const d of document.querySelectorAll('details')) d.open = true; // a transcript, as a visitor opens it
      return document.body.innerText;
    }));
  }
  await page.waitForFunction(() => document.querySelector('.story img')?.complete);
  const image = await page.evaluate(() => {
    const img = document.querySelector('.story img');
    return { width: img.naturalWidth, src: img.getAttribute('src') };
  });
  await context.close();
  return { text: texts.join('\n'), errors, failed, image };
}

for (const encoding of Object.keys(ENCODINGS)) {
  for (const raw of [false, true]) {
    test(`a collection in ${encoding}${raw ? ' (its bytes as saved)' : ' (as relume site wrote it)'} shows every accented text exactly`, async () => {
      const { text, errors, failed, image } = await visit(encoding, raw);
      const missing = expected.filter((s) => !text.includes(s));
      assert.deepEqual(missing, [], `not on screen: ${missing.join(' | ')}`);
      assert.ok(!text.includes('\uFFFD') && !text.includes('Ã'), 'garbled text on screen');
      assert.deepEqual(errors, []);
      assert.deepEqual(failed, []);
      // The image named 'a #1 ?50% é.svg' loads.
      assert.ok(image.width > 0, JSON.stringify(image));
      assert.equal(image.src, 'content/media/a%20%231%20%3F50%25%20%C3%A9.svg');
    });
  }
}
