// The collection XML as text: the editor's single source of truth. A small
// lexer finds the spans of elements and attributes, and every edit is a splice
// of the text at those spans, so that comments, attribute order and quotes,
// indentation, line ends and every untouched element are saved byte for byte
// as the curator wrote them (a DOM serialiser keeps none of these). Pure: the
// editor re-parses each new text with DOMParser for its DOM and model.
//
// Elements are addressed by document-order index: index i is the i-th start
// tag, the order of doc.getElementsByTagName('*') (root = 0).

const NAME = /[^ \t\r\n/>=<"'&]+/y; // as loose as names go: ':', '-', '.', digits, any letter
const SPACE = /[ \t\r\n]*/y;
const ENTITIES = { amp: '&', lt: '<', gt: '>', quot: '"', apos: "'" };
const ESCAPES = { '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&apos;', '\n': '&#10;', '\r': '&#13;', '\t': '&#9;' };

/** Text the lexer cannot index, at a 1-based line and column. */
export class SourceError extends Error {
  constructor(message, line, column) {
    super(message);
    Object.assign(this, { name: 'SourceError', line, column });
  }
}

/** Every element of `text`, in document order. */
export function elementsOf(text) {
  // An edit, then the panels drawn after it, read the spans of the same text: lexed once.
  if (text !== lexed.text) Object.assign(lexed, { text, spans: lex(text, false) });
  return lexed.spans;
}

const lexed = { text: null, spans: null };

/** `text` with attributes of element `index` changed: {name: value} sets, {name: null} removes. */
export function setAttributes(text, index, changes) {
  const element = elementAt(elementsOf(text), index);
  const edits = [];
  let appended = '';
  for (const [name, value] of Object.entries(changes)) {
    if (matchAt(NAME, name, 0) !== name) throw new Error(`not an attribute name: ${JSON.stringify(name)}`);
    const attribute = element.attributes.find((a) => a.name === name);
    if (value == null) {
      if (attribute) edits.push([spaceBefore(text, attribute.start), attribute.end, '']);
    } else if (!attribute) {
      appended += ` ${name}="${escapeAttribute(String(value))}"`;
    } else if (attributeValue(text.slice(attribute.valueStart, attribute.valueEnd)) !== String(value)) {
      edits.push([attribute.valueStart, attribute.valueEnd, escapeAttribute(String(value), attribute.quote)]);
    }
  }
  if (appended) edits.push([tagBodyEnd(element), tagBodyEnd(element), appended]);
  // Right to left, so that each edit's offsets are still those of the original text.
  return edits.sort((a, b) => b[0] - a[0]).reduce((t, [from, to, insert]) => splice(t, from, to, insert), text);
}

/** `text` with the content of element `index` (everything between its tags) replaced by `markup`. */
export function setContent(text, index, markup) {
  const element = elementAt(elementsOf(text), index);
  lex(markup, true); // a fragment that does not balance would leave a text no one can index
  if (!element.selfClosing) return splice(text, element.openEnd, element.closeStart, markup);
  if (!markup) return text;
  return splice(text, tagBodyEnd(element), element.openEnd, `>${markup}</${element.name}>`);
}

/** `text` with `markup` (one element) inserted as the `position`-th element child of element `parentIndex`. */
export function insertElement(text, parentIndex, position, markup) {
  const elements = elementsOf(text);
  const parent = elementAt(elements, parentIndex);
  const siblings = elements.filter((e) => e.parent === parentIndex);
  if (!Number.isInteger(position) || position < 0 || position > siblings.length) {
    throw new RangeError(`position ${position} is not in 0..${siblings.length}`);
  }
  const [eol, unit] = [lineBreakOf(text), indentUnitOf(text)];
  const [next, last] = [siblings[position], siblings.at(-1)];
  const indent = last ? indentOf(text, (next ?? last).start) : indentOf(text, parent.start) + unit;
  const line = reindented(oneElement(markup), indent, unit, eol);
  if (!last) {
    const body = eol + indent + line + eol + indentOf(text, parent.start);
    if (parent.selfClosing) return splice(text, tagBodyEnd(parent), parent.openEnd, `>${body}</${parent.name}>`);
    // Whitespace before the end tag gives way to the new line, so the end tag sits at the parent's indentation.
    return splice(text, spaceBefore(text, parent.closeStart, parent.openEnd), parent.closeStart, body);
  }
  // After the previous sibling, so that a comment above the next one stays with it.
  const previous = siblings[position - 1];
  if (previous && endsLine(text, previous.end)) return splice(text, previous.end, previous.end, eol + indent + line);
  if (next) {
    const insert = startsLine(text, next.start) ? line + eol + indent : eol + indent + line + eol + indent;
    return splice(text, next.start, next.start, insert);
  }
  // Something after the last sibling on its line (a comment on it, say) stays on that line.
  if (!endsLine(text, last.end) && startsLine(text, parent.closeStart)) {
    const at = lineStartOf(text, parent.closeStart);
    return splice(text, at, at, indent + line + eol);
  }
  return splice(text, last.end, last.end, eol + indent + line);
}

/** `text` without element `index`; when it is alone on its line(s), those lines go too. */
export function removeElement(text, index) {
  const element = elementAt(elementsOf(text), index);
  if (element.parent < 0) throw new Error('the root element cannot be removed');
  if (!startsLine(text, element.start) || !endsLine(text, element.end)) return splice(text, element.start, element.end, '');
  // From the line break before (a child's line has one: the root's start tag is on an earlier line) to the one after.
  const lineStart = lineStartOf(text, element.start);
  const from = text[lineStart - 2] === '\r' ? lineStart - 2 : lineStart - 1;
  return splice(text, from, element.end + matchAt(/[ \t]*/y, text, element.end).length, '');
}

/** `text` with element `index` replaced by `markup` (reindented as for insertElement when multi-line). */
export function replaceElement(text, index, markup) {
  const element = elementAt(elementsOf(text), index);
  const placed = reindented(oneElement(markup), indentOf(text, element.start), indentUnitOf(text), lineBreakOf(text));
  return splice(text, element.start, element.end, placed);
}

/** `s` escaped for XML character data: & < > */
export function escapeText(s) {
  return xmlChars(s).replace(/[&<>]/g, (c) => ESCAPES[c]);
}

// Characters XML 1.0 cannot hold, even escaped: C0 controls but tab and line ends, U+FFFE, U+FFFF, lone surrogates.
const NOT_XML = /[\u0000-\u0008\u000B\u000C\u000E-\u001F\uFFFE\uFFFF]|[\uD800-\uDBFF](?![\uDC00-\uDFFF])|(?<![\uD800-\uDBFF])[\uDC00-\uDFFF]/g;

/** `s` without the characters an XML document cannot hold (pasted control characters, say). */
export function xmlChars(s) {
  return String(s).replace(NOT_XML, '');
}

/** `s` escaped for an attribute value in `quote` (default '"'): & < and the quote; \n \r \t as &#10; &#13; &#9; */
export function escapeAttribute(s, quote = '"') {
  return xmlChars(s).replace(quote === "'" ? /[&<'\n\r\t]/g : /[&<"\n\r\t]/g, (c) => ESCAPES[c]);
}

/** 1-based line of an offset. */
export function lineOf(text, offset) {
  let line = 1;
  for (let i = text.indexOf('\n'); i >= 0 && i < offset; i = text.indexOf('\n', i + 1)) line++;
  return line;
}

/** The document-order index of a DOM element (the same index elementsOf uses). */
export function indexOfElement(element) {
  const all = element.ownerDocument.getElementsByTagName('*');
  for (let i = 0; i < all.length; i++) if (all.item(i) === element) return i;
  return -1;
}

// The lexer. `fragment` allows several top-level elements (content markup).

function lex(text, fragment) {
  const elements = [];
  const open = []; // indices of the elements whose end tag is still to come
  for (let lt = text.indexOf('<'); lt >= 0; lt = text.indexOf('<', lt)) {
    if (text.startsWith('<!--', lt)) lt = past(text, lt, 4, '-->', 'comment');
    else if (text.startsWith('<![CDATA[', lt)) lt = past(text, lt, 9, ']]>', 'CDATA section');
    else if (text.startsWith('<?', lt)) lt = past(text, lt, 2, '?>', 'processing instruction');
    else if (text.startsWith('<!', lt)) lt = declarationEnd(text, lt);
    else if (text.startsWith('</', lt)) lt = endTag(text, lt, elements, open);
    else if (!fragment && !open.length && elements.length) fail(text, lt, 'a second root element');
    else lt = startTag(text, lt, elements, open);
  }
  if (open.length) fail(text, elements[open.at(-1)].start, `<${elements[open.at(-1)].name}> is never closed`);
  return elements;
}

function past(text, start, skip, terminator, what) {
  const at = text.indexOf(terminator, start + skip);
  if (at < 0) fail(text, start, `unterminated ${what}`);
  return at + terminator.length;
}

/** Just past a <!DOCTYPE ...> (or other <!...>), over its quoted strings and [internal subset]. */
function declarationEnd(text, start) {
  let [quote, depth] = [null, 0];
  for (let i = start + 2; i < text.length; i++) {
    const c = text[i];
    if (quote) quote = c === quote ? null : quote;
    else if (c === '"' || c === "'") quote = c;
    else if (text.startsWith('<!--', i)) i = past(text, i, 4, '-->', 'comment') - 1;
    else if (text.startsWith('<?', i)) i = past(text, i, 2, '?>', 'processing instruction') - 1;
    else if (c === '[') depth++;
    else if (c === ']') depth--;
    else if (c === '>' && depth <= 0) return i + 1;
  }
  return fail(text, start, 'unterminated declaration');
}

function startTag(text, start, elements, open) {
  const name = matchAt(NAME, text, start + 1);
  if (!name) fail(text, start, "expected a tag name after '<'");
  const attributes = [];
  let i = start + 1 + name.length;
  for (;;) {
    const at = matchAt(SPACE, text, i).length + i;
    if (at >= text.length) fail(text, start, `unterminated tag <${name}`);
    const selfClosing = text.startsWith('/>', at);
    if (selfClosing || text[at] === '>') {
      const openEnd = at + (selfClosing ? 2 : 1);
      const parent = open.length ? open.at(-1) : -1;
      elements.push({ name, start, openEnd, closeStart: openEnd, end: openEnd, selfClosing, parent, depth: open.length, attributes });
      if (!selfClosing) open.push(elements.length - 1);
      return openEnd;
    }
    if (at === i) fail(text, at, `expected whitespace, '>' or '/>' in <${name}>`);
    attributes.push(attributeAt(text, at));
    i = attributes.at(-1).end;
  }
}

function attributeAt(text, start) {
  const name = matchAt(NAME, text, start);
  if (!name) fail(text, start, 'expected an attribute name');
  let i = start + name.length + matchAt(SPACE, text, start + name.length).length;
  if (text[i] !== '=') fail(text, i, `expected '=' after ${name}`);
  i += 1 + matchAt(SPACE, text, i + 1).length;
  const quote = text[i];
  if (quote !== '"' && quote !== "'") fail(text, i, `expected a quoted value for ${name}`);
  const close = text.indexOf(quote, i + 1);
  // '<' cannot be in a value: meeting one first means the closing quote is missing.
  const lt = text.indexOf('<', i + 1);
  if (close < 0 || (lt >= 0 && lt < close)) fail(text, i, `unterminated value of ${name}`);
  return { name, start, end: close + 1, valueStart: i + 1, valueEnd: close, quote };
}

function endTag(text, start, elements, open) {
  const name = matchAt(NAME, text, start + 2);
  const gt = start + 2 + name.length + matchAt(SPACE, text, start + 2 + name.length).length;
  if (!name || text[gt] !== '>') fail(text, start, 'unterminated or malformed end tag');
  if (!open.length) fail(text, start, `</${name}> closes no open element`);
  const element = elements[open.pop()];
  if (element.name !== name) fail(text, start, `</${name}> does not match <${element.name}> of line ${lineOf(text, element.start)}`);
  Object.assign(element, { closeStart: start, end: gt + 1 });
  return gt + 1;
}

function fail(text, offset, message) {
  throw new SourceError(message, lineOf(text, offset), offset - lineStartOf(text, offset) + 1);
}

// Text helpers.

/** What sticky `pattern` matches at `offset` ('' for none); pattern.lastIndex is left after it. */
function matchAt(pattern, text, offset) {
  pattern.lastIndex = offset;
  return pattern.exec(text)?.[0] ?? '';
}

function splice(text, from, to, insert) {
  return text.slice(0, from) + insert + text.slice(to);
}

function elementAt(elements, index) {
  if (!elements[index]) throw new RangeError(`no element ${index} (the text has ${elements.length})`);
  return elements[index];
}

/** Just after the element's name or last attribute: where new attributes or an expansion go. */
function tagBodyEnd(element) {
  return element.attributes.at(-1)?.end ?? element.start + 1 + element.name.length;
}

/** An attribute's value as a DOM reads it: literal whitespace as spaces, references replaced. */
function attributeValue(raw) {
  return raw.replace(/\r\n|[\t\n\r]/g, ' ').replace(/&(#x[0-9a-f]+|#[0-9]+|[^\s&;]+);/gi, (ref, body) => {
    if (body[0] !== '#') return ENTITIES[body] ?? ref;
    return String.fromCodePoint(body[1] === 'x' || body[1] === 'X' ? parseInt(body.slice(2), 16) : Number(body.slice(1)));
  });
}

function spaceBefore(text, offset, floor = 0) {
  while (offset > floor && ' \t\r\n'.includes(text[offset - 1])) offset--;
  return offset;
}

function lineStartOf(text, offset) {
  return offset > 0 ? text.lastIndexOf('\n', offset - 1) + 1 : 0;
}

function indentOf(text, offset) {
  return matchAt(/[ \t]*/y, text, lineStartOf(text, offset));
}

function startsLine(text, offset) {
  return /^[ \t]*$/.test(text.slice(lineStartOf(text, offset), offset));
}

function endsLine(text, offset) {
  const rest = /[ \t]*(?:\r?\n|$)/y;
  rest.lastIndex = offset;
  return rest.test(text);
}

function lineBreakOf(text) {
  return text.includes('\r\n') ? '\r\n' : '\n';
}

/** The most common step from a tag line to the next, deeper, tag line; two spaces when there is none. */
function indentUnitOf(text) {
  const indents = text.split(/\r?\n/).filter((line) => /^[ \t]*</.test(line)).map((line) => line.match(/^[ \t]*/)[0]);
  const counts = new Map();
  for (let i = 1; i < indents.length; i++) {
    const [outer, inner] = [indents[i - 1], indents[i]];
    const step = inner.startsWith(outer) && inner.slice(outer.length);
    if (step) counts.set(step, (counts.get(step) ?? 0) + 1);
  }
  let [unit, most] = ['  ', 0];
  for (const [step, n] of counts) if (n > most) [unit, most] = [step, n];
  return unit;
}

/** `markup` trimmed, checked to be exactly one element. */
function oneElement(markup) {
  const trimmed = markup.trim();
  const [first] = lex(trimmed, true);
  if (!first || first.start !== 0 || first.end !== trimmed.length) throw new Error('markup is not one element');
  return trimmed;
}

/** Markup written with two spaces a level, its lines after the first at `indent` plus levels of `unit`. */
function reindented(markup, indent, unit, eol) {
  const [first, ...rest] = markup.split(/\r?\n/);
  const placed = (line) => line.trim() && indent + line.replace(/^(?: {2})*/, (levels) => unit.repeat(levels.length / 2));
  return [first, ...rest.map(placed)].join(eol); // a blank line stays blank, with no trailing indentation
}
