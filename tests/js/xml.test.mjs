import { test } from 'node:test';
import assert from 'node:assert/strict';

import { decodeXml, xmlEncoding } from '../../web/kiosk/xml.js';

const TEXT = 'Zoë «Écu» Ærø ß ñ';
const doc = (encoding) => `<?xml version="1.0" encoding="${encoding}"?>\n<collection><title>${TEXT}</title></collection>`;
const utf16be = (s) => Buffer.from(Buffer.from(s, 'utf16le').swap16());

test('the encoding comes from the byte order mark, then the declaration, else UTF-8', () => {
  const cases = [
    [Buffer.concat([Buffer.from([0xef, 0xbb, 0xbf]), Buffer.from(doc('ISO-8859-1'))]), 'utf-8'], // the mark wins
    [Buffer.concat([Buffer.from([0xff, 0xfe]), Buffer.from(doc('UTF-16'), 'utf16le')]), 'utf-16le'],
    [Buffer.concat([Buffer.from([0xfe, 0xff]), utf16be(doc('UTF-16'))]), 'utf-16be'],
    [Buffer.from(doc('UTF-16'), 'utf16le'), 'utf-16le'], // no mark: '<?' in UTF-16
    [utf16be(doc('UTF-16')), 'utf-16be'],
    [Buffer.from(doc('ISO-8859-1'), 'latin1'), 'ISO-8859-1'],
    [Buffer.from(doc('windows-1252').replace('"', "'").replace('"', "'"), 'latin1'), 'windows-1252'],
    [Buffer.from('<?xml version="1.0"?><a/>'), 'utf-8'],
    [Buffer.from('<a/>'), 'utf-8'],
  ];
  for (const [bytes, label] of cases) assert.equal(xmlEncoding(new Uint8Array(bytes)), label);
});

test('UTF-8, UTF-16 either way round and Latin-1 decode to the same text', () => {
  const texts = [
    Buffer.from(doc('UTF-8')),
    Buffer.concat([Buffer.from([0xff, 0xfe]), Buffer.from(doc('UTF-16'), 'utf16le')]),
    Buffer.concat([Buffer.from([0xfe, 0xff]), utf16be(doc('UTF-16'))]),
    Buffer.from(doc('ISO-8859-1'), 'latin1'),
  ].map((bytes) => decodeXml(new Uint8Array(bytes), 'c.xml'));
  for (const text of texts) assert.ok(text.includes(`<title>${TEXT}</title>`), text);
  assert.ok(!texts[1].startsWith('\uFEFF'), 'the byte order mark is not part of the text');
});

test('an encoding a browser cannot read, or bytes not in the declared one, are a clear message', () => {
  assert.throws(() => decodeXml(new Uint8Array(Buffer.from(doc('EBCDIC-XYZ'))), 'c.xml'),
    { message: 'c.xml: its XML declaration names the encoding "EBCDIC-XYZ", which a browser cannot read (save it as UTF-8)' });
  const latin1 = new Uint8Array(Buffer.from(doc('UTF-8').replace(TEXT, 'Zoë'), 'latin1')); // says UTF-8, is not
  assert.throws(() => decodeXml(latin1, 'c.xml'), /c\.xml: not valid utf-8 text/);
  assert.throws(() => decodeXml(new Uint8Array(Buffer.from(doc('UTF-16'))), 'c.xml'), /c\.xml: declares UTF-16 but is not saved as UTF-16/);
});
