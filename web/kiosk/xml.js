// The collection's bytes read as XML reads them (XML 1.0, appendix F): the
// byte order mark first, then the encoding its XML declaration names, else
// UTF-8. A collection saved in UTF-16 or ISO-8859-1 shows as its curator wrote it.

/** The encoding label of an XML document's bytes (a Uint8Array). */
export function xmlEncoding(bytes) {
  const [a, b, c, d] = bytes;
  if (a === 0xef && b === 0xbb && c === 0xbf) return 'utf-8';
  if (a === 0xfe && b === 0xff) return 'utf-16be';
  if (a === 0xff && b === 0xfe) return 'utf-16le';
  if (a === 0x3c && b === 0 && c === 0x3f && d === 0) return 'utf-16le'; // '<?' without a mark
  if (a === 0 && b === 0x3c && c === 0 && d === 0x3f) return 'utf-16be';
  return declaredEncoding(bytes) ?? 'utf-8';
}

/** The encoding named by the XML declaration at the start of ASCII-compatible bytes, or null. */
export function declaredEncoding(bytes) {
  const head = String.fromCharCode(...bytes.subarray(0, 256));
  const m = head.match(/^<\?xml\s[^>]*?\bencoding\s*=\s*(["'])([^"']*)\1/);
  return m ? m[2] : null;
}

/** The text of an XML document's bytes; `name` (the file) starts every error message. */
export function decodeXml(bytes, name) {
  const label = xmlEncoding(bytes);
  let decoder;
  try {
    decoder = new TextDecoder(label, { fatal: true });
  } catch {
    throw new Error(`${name}: its XML declaration names the encoding "${label}", which a browser cannot read (save it as UTF-8)`);
  }
  if (decoder.encoding.startsWith('utf-16') && declaredEncoding(bytes)) {
    // An ASCII declaration cannot start a UTF-16 document: one needs its byte order mark.
    throw new Error(`${name}: declares ${label} but is not saved as UTF-16 (no byte order mark)`);
  }
  try {
    return decoder.decode(bytes);
  } catch {
    throw new Error(`${name}: not valid ${decoder.encoding} text (does its XML declaration name the encoding it is saved in?)`);
  }
}

/** Fetch and parse the XML document at `url`. */
export async function loadXml(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  const text = decodeXml(new Uint8Array(await response.arrayBuffer()), url);
  const doc = new DOMParser().parseFromString(text, 'application/xml');
  const error = doc.querySelector('parsererror');
  if (error) throw new Error(`${url}: not well-formed XML (${error.textContent.split('\n')[0]})`);
  return doc;
}
