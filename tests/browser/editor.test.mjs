// The curator's editor (`relume edit`) in Debian's Chromium, driven as a
// curator drives it: real pointer drags on the coin, real typing, the save
// button; then the file on disk, `relume validate`, and the kiosk built from it.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { cpSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { edit, launch, makeCollection, relume, serve, tempDir } from './harness.mjs';

const SHOTS = process.env.RELUME_SHOTS; // a folder: the editor's screenshots are written there, to look at
const work = {};

before(async () => {
  work.dir = tempDir('relume-editor-');
  work.pristine = makeCollection(join(work.dir, 'pristine'));
  work.browser = await launch();
});

after(async () => {
  await work.browser?.close();
  rmSync(work.dir, { recursive: true, force: true });
});

/** A fresh copy of the test collection (changed by `prepare(xml, folder)`), its editor started and open in a page at the route `hash`. */
async function opened(name, hash = '', prepare = () => {}) {
  const folder = join(work.dir, name);
  cpSync(join(work.dir, 'pristine'), folder, { recursive: true });
  const xml = join(folder, 'collection.xml');
  prepare(xml, folder);
  const editor = await edit(xml, join(work.dir, `${name}-site`));
  const context = await work.browser.newContext({ viewport: { width: 1400, height: 900 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('dialog', (d) => d.accept());
  await page.goto(`${editor.url}${hash}`);
  await page.waitForFunction(() => window.relumeEditor);
  const close = async () => {
    await context.close();
    editor.stop();
  };
  return { xml, folder, editor, page, errors, close, original: readFileSync(xml) };
}

/** Wait until the faces are built and the face on screen is drawn. */
async function faceShown(page) {
  await page.waitForFunction(() => document.querySelector('.faces-state')?.dataset.state === 'ready', null, { timeout: 120000 });
  await page.waitForFunction(() => window.relumeEditor.faceShown, null, { timeout: 60000 });
  await page.evaluate(() => window.relumeEditor.viewer.whenIdle());
}

/** Press Save and wait for the server's answer. */
async function save(page) {
  const before = await page.evaluate(() => window.relumeEditor.saves);
  await page.click('button[data-action=save]');
  await page.waitForFunction((n) => window.relumeEditor.saves > n, before);
}

/** Lines of `after` that differ from `before` (same line count assumed), as [before, after] pairs. */
function changedLines(before, after) {
  const a = before.toString('utf8').split('\n');
  const b = after.toString('utf8').split('\n');
  assert.equal(a.length, b.length, 'lines were added or removed');
  return a.map((line, i) => [line, b[i]]).filter(([x, y]) => x !== y);
}

/** Drag with the mouse from image point `from` by [dx, dy] CSS px, in steps, as a hand would. */
async function drag(page, from, [dx, dy]) {
  const box = await page.locator('.editor-viewer').boundingBox();
  const [x, y] = await page.evaluate((p) => window.relumeEditor.viewer.camera.imageToScreen(p), from);
  await page.mouse.move(box.x + x, box.y + y);
  await page.mouse.down();
  await page.mouse.move(box.x + x + dx / 2, box.y + y + dy / 2, { steps: 5 });
  await page.mouse.move(box.x + x + dx, box.y + y + dy, { steps: 5 });
  await page.mouse.up();
}

test('opening and saving without an edit leaves the file byte for byte as it was', async () => {
  const e = await opened('unchanged', '#/coin/alpha/obverse');
  try {
    await faceShown(e.page);
    assert.equal(await e.page.locator('[data-hotspot="alpha-centre"]').count(), 1);
    assert.equal(await e.page.locator('[data-hotspot="alpha-rim"]').count(), 1);
    await e.page.waitForFunction(() => document.querySelector('.problem-summary')?.textContent.startsWith('Valid'));
    await save(e.page);
    assert.deepEqual(readFileSync(e.xml), e.original);
    assert.deepEqual(readFileSync(`${e.xml}.bak`), e.original, 'the backup holds the version before');
    if (SHOTS) await e.page.screenshot({ path: join(SHOTS, 'editor-face.png') });
    assert.deepEqual(e.errors, []);
  } finally {
    await e.close();
  }
});

test('a hotspot dragged at zoom 1 and at zoom 3 moves by the image pixels under the pointer, and nothing else changes', async () => {
  const e = await opened('drag', '#/coin/alpha/obverse');
  try {
    await faceShown(e.page);
    const scale = await e.page.evaluate(() => window.relumeEditor.viewer.camera.scale());
    await drag(e.page, [64, 64], [10 * scale, -5 * scale]); // 10 image px right, 5 up
    await e.page.waitForFunction(() => window.relumeEditor.draft.dirty);
    await save(e.page);
    assert.deepEqual(changedLines(e.original, readFileSync(e.xml)),
      [['          <circle x="64" y="64" r="20"/>', '          <circle x="74" y="59" r="20"/>']]);

    await e.page.evaluate(() => window.relumeEditor.viewer.setView({ zoom: 3, center: [74, 59] }));
    const zoomed = await e.page.evaluate(() => window.relumeEditor.viewer.camera.scale());
    assert.ok(Math.abs(zoomed / scale - 3) < 1e-6);
    await drag(e.page, [74, 59], [-6 * zoomed, 4 * zoomed]);
    await e.page.waitForFunction(() => window.relumeEditor.draft.dirty);
    await save(e.page);
    assert.deepEqual(changedLines(e.original, readFileSync(e.xml)),
      [['          <circle x="64" y="64" r="20"/>', '          <circle x="68" y="63" r="20"/>']]);
    assert.deepEqual(e.errors, []);
  } finally {
    await e.close();
  }
});

test('keys move, resize and delete the selected hotspot; undo and redo walk the steps back and forth', async () => {
  const e = await opened('keys', '#/coin/alpha/obverse/hotspot/alpha-rim');
  try {
    await faceShown(e.page);
    const rim = e.page.locator('[data-hotspot="alpha-rim"]');
    await rim.focus();
    await e.page.keyboard.press('ArrowRight');
    await e.page.keyboard.press('Shift+ArrowDown');
    await e.page.keyboard.press('Alt+ArrowRight');
    const rect = () => e.page.evaluate(() => window.relumeEditor.draft.model.hotspot.get('alpha-rim').region);
    assert.deepEqual(await rect(), { kind: 'rect', x: 41, y: 14, width: 49, height: 21 });
    await e.page.keyboard.press('Control+z');
    assert.deepEqual(await rect(), { kind: 'rect', x: 41, y: 14, width: 48, height: 20 });
    await e.page.keyboard.press('Control+Shift+z');
    assert.equal((await rect()).width, 49);
    await e.page.locator('[data-hotspot="alpha-rim"]').focus();
    await e.page.keyboard.press('Delete');
    await e.page.waitForFunction(() => !window.relumeEditor.draft.model.hotspot.has('alpha-rim'));
    assert.equal(await e.page.locator('[data-hotspot="alpha-rim"]').count(), 0);
    await e.page.click('button[data-action=undo]');
    assert.equal(await e.page.locator('[data-hotspot="alpha-rim"]').count(), 1);
    assert.deepEqual(e.errors, []);
  } finally {
    await e.close();
  }
});

test('a polygon drawn on the coin, titled in two languages, given its "show me", validates and shows in the kiosk', async () => {
  const e = await opened('draw', '#/coin/beta/obverse');
  try {
    await faceShown(e.page);
    await e.page.click('button[data-tool=polygon]');
    const box = await e.page.locator('.editor-viewer').boundingBox();
    const screen = (p) => e.page.evaluate((q) => window.relumeEditor.viewer.camera.imageToScreen(q), p);
    const corners = [[20, 100], [60, 96], [50, 120]];
    for (const corner of corners) {
      const [x, y] = await screen(corner);
      await e.page.mouse.click(box.x + x, box.y + y);
    }
    const [x0, y0] = await screen(corners[0]);
    await e.page.mouse.click(box.x + x0, box.y + y0); // on the first point again: closed
    await e.page.waitForFunction(() => window.relumeEditor.route.hotspot === 'beta-obverse-1');
    const region = await e.page.evaluate(() => window.relumeEditor.draft.model.hotspot.get('beta-obverse-1').region);
    assert.deepEqual(region, { kind: 'polygon', points: corners });

    const title = (lang) => e.page.locator(`.inspector [data-field=title][data-lang=${lang}]`);
    await title('en').fill('');
    await title('en').pressSequentially('The lower field');
    await title('de').pressSequentially('Das untere Feld');
    const story = e.page.locator('.inspector [data-field=story][data-lang=en]');
    await story.fill('');
    await story.pressSequentially('<p>Struck <em>off centre</em>.</p>');
    assert.equal(await e.page.locator('.inspector td[lang=en] .prose-preview em').textContent(), 'off centre', 'the kiosk\'s own rendering');
    assert.equal(await e.page.locator('.inspector td[lang=de].missing [data-field=story]').count(), 1, 'the German story is marked missing');
    assert.ok(await e.page.evaluate(() => {
      const { draft } = window.relumeEditor; // typing patches the DOM instead of parsing the whole: the same DOM
      const serial = (doc) => new XMLSerializer().serializeToString(doc);
      return serial(draft.doc) === serial(new DOMParser().parseFromString(draft.text, 'application/xml'));
    }), 'the DOM patched while typing is the DOM of the text');
    await e.page.evaluate(() => {
      window.relumeEditor.viewer.setLight(-0.5, 0.5, Math.sqrt(0.5));
      window.relumeEditor.viewer.setView({ zoom: 2.5, center: [45, 105] });
    });
    await e.page.click('button[data-action=show-use]');
    await e.page.waitForFunction(() => window.relumeEditor.draft.model.hotspot.get('beta-obverse-1').show?.zoom === 2.5);
    if (SHOTS) await e.page.screenshot({ path: join(SHOTS, 'editor-polygon.png') });
    await save(e.page);

    const text = readFileSync(e.xml, 'utf8');
    assert.match(text, /<polygon points="20,100 60,96 50,120"\/>/);
    assert.match(text, /<title xml:lang="de">Das untere Feld<\/title>/);
    assert.match(text, /<show light="-0\.5 0\.5 0\.707" zoom="2\.5" center="45 105"\/>/);
    assert.match(relume('validate', e.xml), /valid/);
    const site = join(e.folder, '..', 'draw-kiosk');
    relume('site', e.xml, '--out', site);
    const server = await serve(site);
    try {
      const kiosk = await (await work.browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
      await kiosk.goto(`${server.url}#/coin/beta/obverse`);
      await kiosk.waitForFunction(() => window.relume?.coinScreen.faceShown);
      await kiosk.locator('.relume-overlay button[aria-label="The lower field"]').waitFor();
      await kiosk.goto(`${server.url}#/coin/beta/obverse?lang=de`);
      await kiosk.locator('.relume-overlay button[aria-label="Das untere Feld"]').waitFor();
      await kiosk.context().close();
    } finally {
      server.stop();
    }
    assert.deepEqual(e.errors, []);
  } finally {
    await e.close();
  }
});

test('a change made to the file elsewhere is not overwritten: the save is refused and says so', async () => {
  const e = await opened('conflict', '#/');
  try {
    await e.page.locator('.inspector [data-field=title][data-lang=en]').pressSequentially(' (edited)');
    const external = e.original.toString('utf8').replace('Test cabinet', 'Cabinet changed elsewhere');
    writeFileSync(e.xml, external);
    await save(e.page);
    assert.match(await e.page.locator('.banner.conflict').textContent(), /changed on disk/);
    assert.equal(readFileSync(e.xml, 'utf8'), external);
    await e.page.click('.banner button[data-action=reload]');
    await e.page.waitForFunction(() => window.relumeEditor.draft.text.includes('Cabinet changed elsewhere'));
    assert.equal(await e.page.locator('.inspector [data-field=title][data-lang=en]').inputValue(), 'Cabinet changed elsewhere');
  } finally {
    await e.close();
  }
});

test('the write API refuses a request without the token (403) and changes nothing', async () => {
  const e = await opened('token');
  try {
    const origin = new URL(e.editor.url).origin;
    const status = await e.page.evaluate(async (base) => {
      const r = await fetch(`${base}/api/save`, { method: 'POST', headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ text: '<collection/>', digest: '' }) });
      return r.status;
    }, origin);
    assert.equal(status, 403);
    assert.deepEqual(readFileSync(e.xml), e.original);
  } finally {
    await e.close();
  }
});

test('a wrong value is a problem as the curator types, with its line; its button goes there; the preview shows the unsaved draft', async () => {
  const e = await opened('problems', '#/coin/beta/obverse');
  try {
    const weightLine = e.original.toString('utf8').split('\n').findIndex((l) => l.includes('<weight unit="g">9</weight>')) + 1;
    await e.page.locator('.inspector [data-field=weight]').fill('heavy');
    const problem = e.page.locator('.problem-list li.problem').first();
    await problem.waitFor();
    assert.match(await problem.textContent(), new RegExp(`^line ${weightLine} .*weight.*heavy`));
    await e.page.goto(`${e.editor.url}#/`);
    await e.page.waitForFunction(() => window.relumeEditor.route.screen === 'home');
    await problem.locator('button').click();
    await e.page.waitForFunction(() => window.relumeEditor.route.coin === 'beta');
    assert.equal(await e.page.locator('.source-view .marked').getAttribute('data-line'), String(weightLine));
    await e.page.waitForFunction(() => document.activeElement?.dataset.field === 'weight');
    await e.page.waitForFunction(() => window.relumeEditor.faceShown === 'beta-obverse');
    await e.page.waitForTimeout(100); // a frame for the outlines to follow the stage, shown again
    const outline = await e.page.locator('[data-hotspot="beta-poly"]').boundingBox();
    const centre = await e.page.evaluate(() => window.relumeEditor.viewer.camera.imageToScreen([60, 60])); // the square's
    const stage = await e.page.locator('.editor-viewer').boundingBox();
    const [x, y] = [outline.x + outline.width / 2 - stage.x, outline.y + outline.height / 2 - stage.y];
    assert.ok(Math.abs(x - centre[0]) < 1 && Math.abs(y - centre[1]) < 1,
      `the outline follows the face when its stage is shown again: ${JSON.stringify({ outline, centre, stage })}`);
    if (SHOTS) await e.page.screenshot({ path: join(SHOTS, 'editor-problem.png') });
    await e.page.locator('.inspector [data-field=weight]').fill('9');
    await e.page.waitForFunction(() => document.querySelector('.problem-summary').textContent.startsWith('Valid'));

    await e.page.goto(`${e.editor.url}#/`);
    const title = e.page.locator('.inspector [data-field=title][data-lang=en]');
    await title.fill('Preview cabinet');
    const [preview] = await Promise.all([e.page.context().waitForEvent('page'), e.page.click('button[data-action=preview-kiosk]')]);
    await preview.waitForFunction(() => document.querySelector('.collection-title')?.textContent === 'Preview cabinet');
    assert.deepEqual(readFileSync(e.xml), e.original, 'the preview saved nothing');
  } finally {
    await e.close();
  }
});

test('a new coin made from a stack beside the XML, completed and saved, validates', async () => {
  const e = await opened('coin', '#/');
  try {
    await e.page.click('button[data-action=new-coin]');
    const form = e.page.locator('form.new-coin');
    await form.locator('select[name=obverse] option[value="stack:stacks/beta-obverse"]').waitFor({ state: 'attached' });
    await form.locator('input[name=id]').fill('gamma');
    await form.locator('input[name=name]').fill('Gamma coin');
    await form.locator('select[name=category]').selectOption('second');
    await form.locator('select[name=obverse]').selectOption('stack:stacks/beta-obverse');
    await form.locator('button[type=submit]').click();
    await e.page.waitForFunction(() => window.relumeEditor.route.coin === 'gamma');
    await e.page.locator('.inspector [data-field=weight]').fill('2.5');
    await e.page.locator('.inspector [data-field=diameter]').fill('20');
    await e.page.waitForFunction(() => document.querySelector('.problem-summary').textContent.startsWith('Valid'));
    await save(e.page);
    assert.match(relume('validate', e.xml), /valid \(4 faces/);
    const text = readFileSync(e.xml, 'utf8');
    assert.match(text, /<coin id="gamma" categories="second">\n {6}<name xml:lang="en">Gamma coin<\/name>/);
    assert.match(text, /<face side="obverse">\n {8}<source stack="stacks\/beta-obverse"\/>\n {6}<\/face>\n {4}<\/coin>\n {2}<\/coins>/);
    assert.ok(text.startsWith(e.original.toString('utf8').split('  </coins>')[0]), 'everything before the new coin is as it was');
  } finally {
    await e.close();
  }
});

test('actions that must not misfire: a show removed after typing, a grazing light, Delete on a handle, arrows on a turned coin, a click while drawing', async () => {
  const e = await opened('misfire', '#/coin/alpha/obverse/hotspot/alpha-centre');
  try {
    await faceShown(e.page);
    const model = () => e.page.evaluate(() => {
      const { hotspot } = window.relumeEditor.draft.model;
      return { centre: hotspot.get('alpha-centre'), rim: hotspot.get('alpha-rim')?.region };
    });
    await e.page.locator('.inspector [data-field=title][data-lang=de]').fill(''); // the German title's element goes
    await e.page.click('button[data-action=show-remove]');
    let m = await model();
    assert.equal(m.centre.show, null, 'the show went');
    assert.ok(m.rim, 'and nothing else');

    await e.page.evaluate(() => window.relumeEditor.viewer.setLight(1, 0, 0)); // at the horizon
    await e.page.click('button[data-action=show-use]');
    await e.page.waitForFunction(() => window.relumeEditor.draft.model.hotspot.get('alpha-centre').show);
    m = await model();
    assert.deepEqual(m.centre.show.light, [1, 0, 0.01]);

    await e.page.goto(`${e.editor.url}#/coin/alpha/obverse/hotspot/alpha-rim`);
    const rim = e.page.locator('[data-hotspot="alpha-rim"]');
    await rim.focus();
    await e.page.keyboard.press('.'); // the first corner picked
    await e.page.keyboard.press('Delete');
    assert.deepEqual((await model()).rim, { kind: 'rect', x: 40, y: 4, width: 48, height: 20 }, 'Delete on a corner keeps the hotspot');
    await e.page.keyboard.press('Escape');
    await e.page.evaluate(() => window.relumeEditor.viewer.setView({ rotation: 180 }));
    await rim.focus();
    const before = await rim.boundingBox();
    await e.page.keyboard.press('Shift+ArrowRight');
    await e.page.waitForFunction(() => window.relumeEditor.draft.model.hotspot.get('alpha-rim').region.x !== 40);
    const after = await e.page.locator('[data-hotspot="alpha-rim"]').boundingBox();
    assert.ok(after.x > before.x + 5, `ArrowRight moves it right on screen, the coin turned: ${before.x} -> ${after.x}`);
    assert.equal((await model()).rim.x, 30, 'by ten image pixels');

    await e.page.evaluate(() => window.relumeEditor.viewer.setView({ rotation: 0 }));
    await e.page.click('button[data-tool=circle]');
    const box = await e.page.locator('.editor-viewer').boundingBox();
    await e.page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
    assert.equal(await e.page.locator('[data-hotspot^="alpha-obverse-"]').count(), 0, 'a click draws nothing');
    await e.page.keyboard.press('Enter'); // the keyboard's way: one placed at the centre of the view
    await e.page.waitForFunction(() => window.relumeEditor.draft.model.hotspot.has('alpha-obverse-1'));
    await e.page.click('button[data-tool=rect]');
    await e.page.keyboard.press('Escape');
    assert.equal(await e.page.evaluate(() => window.relumeEditor.faceEditor.tool), null, 'Escape stops drawing');
    assert.deepEqual(e.errors, []);
  } finally {
    await e.close();
  }
});

test('typing: markup not yet well-formed is said to be unsaved; a pasted control character is dropped; "Keep editing" is not asked again', async () => {
  const e = await opened('typing', '#/coin/alpha/obverse/hotspot/alpha-centre');
  try {
    const story = e.page.locator('.inspector [data-field=story][data-lang=de]');
    await story.fill('<p>Neuer Absatz mit <em>Betonung</p>');
    assert.match(await e.page.locator('.save-state').textContent(), /Not saved: a text holds markup/);
    await story.fill('<p>Neuer Absatz mit <em>Betonung</em></p>');
    await e.page.locator('.inspector [data-field=title][data-lang=en]').fill('The centre\u000B again');
    await save(e.page);
    const text = readFileSync(e.xml, 'utf8');
    assert.match(text, /<title xml:lang="en">The centre again<\/title>/);
    assert.match(text, /<story xml:lang="de"><p>Neuer Absatz mit <em>Betonung<\/em><\/p><\/story>/);

    writeFileSync(e.xml, text.replace('Test cabinet', 'Elsewhere'));
    await e.page.locator('.banner.conflict').waitFor({ timeout: 10000 });
    await e.page.click('.banner button[data-action=keep]');
    await e.page.waitForTimeout(4000); // past the next status poll
    assert.equal(await e.page.locator('.banner.conflict').isVisible(), false);
  } finally {
    await e.close();
  }
});

test('a collection the editor cannot show (a coin without its weight) opens on what relume validate says', async () => {
  const folder = join(work.dir, 'unreadable');
  cpSync(join(work.dir, 'pristine'), folder, { recursive: true });
  const xml = join(folder, 'collection.xml');
  writeFileSync(xml, readFileSync(xml, 'utf8').replace('      <weight unit="g">9</weight>\n', ''));
  const editor = await edit(xml, join(work.dir, 'unreadable-site'));
  const context = await work.browser.newContext();
  try {
    const page = await context.newPage();
    await page.goto(editor.url);
    await page.locator('.cannot-edit .problem-list li').first().waitFor();
    assert.match(await page.locator('.cannot-edit .problem-list').textContent(), /line 76: .*diameter.*weight/s);
  } finally {
    await context.close();
    editor.stop();
  }
});

test('an image added to a hotspot is copied beside the XML under a safe name and named in it', async () => {
  const e = await opened('media', '#/coin/alpha/obverse/hotspot/alpha-rim');
  try {
    const png = readdirSync(join(e.folder, 'stacks', 'alpha-obverse')).find((f) => f.endsWith('.png'));
    const bytes = readFileSync(join(e.folder, 'stacks', 'alpha-obverse', png));
    await e.page.locator('.inspector .add-media input[type=file]').setInputFiles({ name: 'Rim détail 1.PNG', mimeType: 'image/png', buffer: bytes });
    await e.page.waitForFunction(() => window.relumeEditor.draft.model.hotspot.get('alpha-rim').media.length === 1);
    await save(e.page);
    const text = readFileSync(e.xml, 'utf8');
    const src = text.match(/<media type="image" src="(media\/[^"]+)">\n {12}<caption xml:lang="en">Rim détail 1\.PNG<\/caption>\n {10}<\/media>/)?.[1];
    assert.ok(src, text);
    assert.match(src, /^media\/[a-z0-9_-]+\.png$/);
    assert.deepEqual(readFileSync(join(e.folder, src)), bytes);
    assert.match(relume('validate', e.xml), /valid/);
  } finally {
    await e.close();
  }
});

test('a show written in the editor names the map and the band the coin is shown in', async () => {
  const e = await opened('mapped', '#/coin/alpha/obverse/hotspot/alpha-centre', (xml, folder) => {
    relume('synth', join(folder, 'session'), '--size', 128, '--lights', 16, '--test-lights', 0, '--bands', 'ir');
    writeFileSync(xml, readFileSync(xml, 'utf8').replace('<source stack="stacks/alpha-obverse"/>',
      '<source stack="session" layers="od"><band name="ir" stack="session/ir"/></source>'));
  });
  try {
    await faceShown(e.page);
    await e.page.locator('select[data-control=band]').selectOption('ir');
    await e.page.locator('select[data-control=mode]').selectOption('map:od');
    await e.page.click('button[data-action=show-use]');
    await e.page.waitForFunction(() => window.relumeEditor.draft.model.hotspot.get('alpha-centre').show?.layer === 'od');
    await save(e.page);
    const show = readFileSync(e.xml, 'utf8').match(/<show [^>]*>/)[0];
    for (const attribute of ['mode="map"', 'layer="od"', 'band="ir"']) assert.ok(show.includes(attribute), show);
    assert.match(relume('validate', e.xml), /valid/);
    assert.deepEqual(e.errors, []);
  } finally {
    await e.close();
  }
});
