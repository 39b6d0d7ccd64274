// The manifest's fields, checked before the viewer uses any of them: a face
// comes from a URL anyone can craft (face.html?face=URL), so a broken or
// hostile manifest must end in a message naming the field, never in a hung
// tab (tile_size 0 walked an endless loop), a TypeError or a blank view.
//
//   checkRelume(info, 'info.json')                  Relume's manifest
//   checkOpenlime(info, dzi, 'info.json', 'plane_0.dzi')   Relight/OpenLIME's
//
// Each throws Error('FILE: FIELD must be RULE, got VALUE') at the first bad field.

export const MAX_SIDE = 2 ** 20; // px: a face past a million pixels a side is not a coin
export const FORMATS = ['jpg', 'png', 'webp'];
const POLYNOMIAL_TERMS = { hsh1: 1, hsh2: 4, hsh3: 9, hsh4: 16, ptm: 6 };
// The polynomials, LRGB PTM, and Relight's ycc faces of each (y-named: core/bases.py's YCC_BASES).
export const TERMS = {
  ...POLYNOMIAL_TERMS, lptm: 6,
  ...Object.fromEntries(Object.entries(POLYNOMIAL_TERMS).map(([name, terms]) => [`y${name}`, terms])),
};
// The data-driven bases, whose rule is a table in the manifest (tablerule.js).
export const TABLE_RULES = ['rbf', 'bln'];
// Their types in a Relight/OpenLIME manifest (its table at the top level: relighttable.js).
const RELIGHT_TABLES = ['rbf', 'bilinear'];
const MAX_RELIGHT_IMAGES = 16; // the shader's MAX_IMAGES
const MAX_NODES = 10000;
const MAX_RESOLUTION = 64;
const TILE_SIZE = [16, 4096];
const MAX_OVERLAP = 16;
const MAX_LEVELS = 32;
const MAX_IMAGES = 64;
const MAX_COEFFICIENT = 1e6; // a dequantisation scale or bias past this is garbage
const NAME = /^[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}$/; // an image's folder name: no slash, no '..'
const REVISION = /^[0-9a-f]{1,64}$/i;

/** Checks Relume's info.json; returns nothing, throws at the first bad field. */
export function checkRelume(info, file = 'info.json') {
  const f = new Fields(file);
  f.object('the manifest', info);
  const width = f.whole('width', info.width, 1, MAX_SIDE);
  const height = f.whole('height', info.height, 1, MAX_SIDE);
  f.oneOf('format', info.format, FORMATS);
  const colorspace = f.oneOf('colorspace', info.colorspace, ['rgb', 'lrgb', 'ycc', 'mrgb']);
  const r = f.object('relume', info.relume);
  const basis = f.oneOf('relume.basis', r.basis, [...Object.keys(TERMS), ...TABLE_RULES]);
  const table = TABLE_RULES.includes(basis);
  const wanted = basis === 'lptm' ? 'lrgb' : table ? 'mrgb' : basis.startsWith('y') ? 'ycc' : 'rgb';
  if (colorspace !== wanted) f.fail('colorspace', `${wanted} for basis ${basis}`, colorspace);
  const terms = table ? f.whole('relume.terms', r.terms, 1, 3 * MAX_RELIGHT_IMAGES) : TERMS[basis];
  f.permutation('relume.storage', r.storage, terms);
  f.number('relume.theta_max', r.theta_max, 0.01, Math.PI / 2);
  const tileSize = f.whole('relume.tile_size', r.tile_size, ...TILE_SIZE);
  f.whole('relume.overlap', r.overlap, 0, MAX_OVERLAP);
  if (r.revision !== undefined) f.match('relume.revision', r.revision, REVISION, 'a hex string of 1 to 64 digits');
  checkLevels(f, r.levels, width, height, tileSize);
  f.object('relume.layers', r.layers);
  f.object('relume.layers.relight', r.layers.relight);
  for (const [name, layer] of Object.entries(r.layers)) checkLayer(f, `relume.layers.${name}`, layer);
  for (const [name, layer] of Object.entries(r.layers)) {
    if (name !== 'relight' && layer.rule !== undefined) checkBandRule(f, `relume.layers.${name}`, layer);
  }
  if (table) checkTableRule(f, 'relume.layers.relight.rule', r.layers.relight.rule, basis, terms);
  const images = basis === 'lptm' ? terms / 3 + 1 : table ? Math.ceil(terms / 3) : terms;
  f.list('relume.layers.relight.images', r.layers.relight.images, images, images, `images for ${basis}`);
  checkMeasure(f, info);
  if (r.mask?.coverage !== undefined) f.number('relume.mask.coverage', r.mask.coverage, 0, 1);
}

/** The pixel size a page measures by (Relight/OpenLIME's field), where the manifest has one. */
function checkMeasure(f, info) {
  if (info.pixelSizeInMM !== undefined) f.number('pixelSizeInMM', info.pixelSizeInMM, 1e-6, 1e3);
}

/** Checks Relight/OpenLIME's info.json and the plane_0.dzi read by parseDzi. */
export function checkOpenlime(info, dzi, file = 'info.json', dziFile = 'plane_0.dzi') {
  const f = new Fields(file);
  f.object('the manifest', info);
  const width = f.whole('width', info.width, 1, MAX_SIDE);
  const height = f.whole('height', info.height, 1, MAX_SIDE);
  const type = f.oneOf('type', info.type, ['hsh', 'ptm', ...RELIGHT_TABLES]);
  const table = RELIGHT_TABLES.includes(type);
  const colorspaces = table ? ['mrgb', 'mycc'] : type === 'ptm' ? ['rgb', 'lrgb', 'ycc'] : ['rgb', 'ycc'];
  const colorspace = f.oneOf('colorspace', info.colorspace ?? 'rgb', colorspaces);
  const planes = type === 'hsh' ? [3, 12, 27, 48] : [colorspace === 'lrgb' ? 9 : 18];
  const nplanes = table ? relightPlanes(f, info, colorspace) : f.oneOf('nplanes', info.nplanes, planes);
  if (info.format !== undefined) f.oneOf('format', info.format, FORMATS);
  f.list('materials', info.materials, 1, Infinity, 'materials');
  const material = f.object('materials[0]', info.materials[0]);
  for (const key of ['scale', 'bias']) f.numbers(`materials[0].${key}`, material[key], nplanes, Infinity, -MAX_COEFFICIENT, MAX_COEFFICIENT);
  if (info.lights !== undefined || type === 'rbf') {
    const lights = f.numbers('lights', info.lights, 3, 3 * MAX_NODES, -2, 2); // unit vectors, give or take rounding
    if (lights.length % 3) f.fail('lights', 'x, y, z for each light (a multiple of 3 numbers)', lights);
  }
  if (table) checkRelightTable(f, info, type, nplanes);
  checkMeasure(f, info);
  if (!dzi) return; // its tiles' layout is checked once read (a tarzoom face's: checkTarzoom)
  const d = new Fields(dziFile);
  d.whole('TileSize', dzi.tileSize, ...TILE_SIZE);
  d.whole('Overlap', dzi.overlap, 0, MAX_OVERLAP);
  d.oneOf('Width', dzi.width, [width], `${file}'s width`);
  d.oneOf('Height', dzi.height, [height], `${file}'s height`);
  d.oneOf('Format', info.format ?? dzi.format, FORMATS);
}

/** nplanes of a Relight data-driven face: the sum of its yccplanes (mycc), or its nplanes (mrgb). */
function relightPlanes(f, info, colorspace) {
  const most = 3 * MAX_RELIGHT_IMAGES;
  if (colorspace === 'mrgb') return f.whole('nplanes', info.nplanes, 1, most);
  f.list('yccplanes', info.yccplanes, 3, 3, 'plane counts (Y, C1, C2)');
  info.yccplanes.forEach((n, k) => f.whole(`yccplanes[${k}]`, n, 0, most));
  const sum = info.yccplanes.reduce((a, b) => a + b, 0);
  if (sum < 1 || sum > most) f.fail('yccplanes', `counts that sum to 1 to ${most}`, info.yccplanes);
  return sum;
}

/** The table of a Relight data-driven face: its nodes (lights and sigma, or a grid), ranges and basis bytes. */
function checkRelightTable(f, info, type, nplanes) {
  let nodes;
  if (type === 'rbf') {
    nodes = info.lights.length / 3;
    f.number('sigma', info.sigma, 1e-6, 10);
  } else {
    nodes = f.whole('resolution', info.resolution, 2, MAX_RESOLUTION) ** 2;
  }
  const range = f.numbers('materials[0].range', info.materials[0].range, nplanes, Infinity, -MAX_COEFFICIENT, MAX_COEFFICIENT);
  range.slice(0, nplanes).forEach((v, p) => { if (v === 0) f.fail(`materials[0].range[${p}]`, 'a non-zero number', v); });
  const size = (nplanes + 1) * nodes * 3;
  f.list('basis', info.basis, size, size, `bytes (${nplanes} planes and the mean, ${nodes} nodes, RGB)`);
  info.basis.forEach((v, i) => { if (!Number.isInteger(v) || v < 0 || v > 255) f.fail(`basis[${i}]`, 'a whole number from 0 to 255', v); });
}

/**
 * Checks a tarzoom index (tarzoom.js) holding `images` plane images per tile;
 * `first`, the face's first index, describes the same pyramid.
 */
export function checkTarzoom(index, file, images, first = index) {
  const f = new Fields(file);
  f.object('the index', index);
  const width = f.whole('width', index.width, 1, MAX_SIDE);
  const height = f.whole('height', index.height, 1, MAX_SIDE);
  const size = f.whole('tilesize', index.tilesize, ...TILE_SIZE);
  f.whole('overlap', index.overlap, 0, MAX_OVERLAP);
  const nlevels = f.whole('nlevels', index.nlevels, 1, MAX_LEVELS);
  if (Math.min(width, height) >> (nlevels - 1) < 1) f.fail('nlevels', `at most ${Math.floor(Math.log2(Math.min(width, height))) + 1} levels (each halves the size)`, nlevels);
  if (index.format !== undefined) f.oneOf('format', index.format, FORMATS);
  for (const key of ['width', 'height', 'tilesize', 'nlevels']) f.oneOf(key, index[key], [first[key]], `the same as the first index's (${first[key]})`);
  const stride = index.mode === 'interleaved' ? f.whole('stride', index.stride, images, MAX_IMAGES) : 1;
  let tiles = 0;
  for (let n = 0; n < nlevels; n++) tiles += Math.ceil((width >> (nlevels - 1 - n)) / size) * Math.ceil((height >> (nlevels - 1 - n)) / size);
  const offsets = f.list('offsets', index.offsets, tiles * stride + 1, tiles * stride + 1, `offsets (${tiles} tiles of ${stride} images, and the end)`);
  offsets.forEach((v, i) => f.whole(`offsets[${i}]`, v, i ? offsets[i - 1] : 0, Number.MAX_SAFE_INTEGER));
}

function checkLevels(f, levels, width, height, tileSize) {
  f.list('relume.levels', levels, 1, MAX_LEVELS, 'levels');
  levels.forEach((l, k) => {
    f.object(`relume.levels[${k}]`, l);
    f.whole(`relume.levels[${k}].level`, l.level, k ? levels[k - 1].level + 1 : 0, 64);
  });
  const finest = levels.at(-1).level;
  levels.forEach((l, k) => {
    const at = `relume.levels[${k}]`;
    const halved = finest - l.level;
    const w = Math.ceil(width / 2 ** halved);
    const h = Math.ceil(height / 2 ** halved);
    f.oneOf(`${at}.width`, l.width, [w], `${w} (the width halved ${halved} times)`);
    f.oneOf(`${at}.height`, l.height, [h], `${h} (the height halved ${halved} times)`);
    const cols = Math.ceil(w / tileSize);
    const rows = Math.ceil(h / tileSize);
    f.list(`${at}.tiles`, l.tiles, rows, rows, 'rows');
    l.tiles.forEach((row, j) => {
      if (typeof row !== 'string' || row.length !== cols || !/^[01]*$/.test(row)) {
        f.fail(`${at}.tiles[${j}]`, `${cols} characters 0 or 1`, row);
      }
    });
  });
}

function checkLayer(f, at, layer) {
  f.object(at, layer);
  const images = f.list(`${at}.images`, layer.images, 1, MAX_IMAGES, 'images');
  images.forEach((name, j) => f.match(`${at}.images[${j}]`, name, NAME, 'a plain file name'));
  for (const key of ['scale', 'bias']) {
    f.numbers(`${at}.${key}`, layer[key], 3 * images.length, 3 * images.length, -MAX_COEFFICIENT, MAX_COEFFICIENT);
  }
  if (layer.constant !== undefined) {
    f.list(`${at}.constant`, layer.constant, 0, images.length, 'images');
    layer.constant.forEach((name, j) => f.oneOf(`${at}.constant[${j}]`, name, images, `one of ${at}.images`));
  }
}

/** A spectral band's rule: a polynomial fitted to a grey band, one plane a term in its storage order. */
function checkBandRule(f, at, layer) {
  const rule = f.object(`${at}.rule`, layer.rule);
  const basis = f.oneOf(`${at}.rule.name`, rule.name, Object.keys(POLYNOMIAL_TERMS));
  f.oneOf(`${at}.rule.colorspace`, rule.colorspace, ['grey']);
  const terms = POLYNOMIAL_TERMS[basis];
  f.permutation(`${at}.rule.storage`, rule.storage, terms);
  const images = Math.ceil(terms / 3);
  f.list(`${at}.images`, layer.images, images, images, `images for a grey ${basis} band`);
}

/** A data-driven rule: its table (nodes of terms + 1 RGB rows), and its nodes' lights (rbf) or grid (bln). */
function checkTableRule(f, at, rule, basis, terms) {
  f.object(at, rule);
  f.oneOf(`${at}.name`, rule.name, [basis], `relume.basis (${basis})`);
  const nodes = f.list(`${at}.table`, rule.table, 1, MAX_NODES, 'nodes');
  nodes.forEach((node, m) => {
    f.list(`${at}.table[${m}]`, node, terms + 1, terms + 1, `rows (a colour and ${terms} plane weights)`);
    node.forEach((row, p) => f.numbers(`${at}.table[${m}][${p}]`, row, 3, 3, -MAX_COEFFICIENT, MAX_COEFFICIENT));
  });
  if (basis === 'rbf') {
    f.number(`${at}.sigma`, rule.sigma, 1e-6, 10);
    f.list(`${at}.lights`, rule.lights, nodes.length, nodes.length, 'lights (one per node)');
    rule.lights.forEach((light, m) => f.numbers(`${at}.lights[${m}]`, light, 3, 3, -2, 2));
  } else {
    const resolution = f.whole(`${at}.resolution`, rule.resolution, 2, MAX_RESOLUTION);
    if (nodes.length !== resolution ** 2) f.fail(`${at}.table`, `a list of ${resolution ** 2} nodes (resolution^2)`, nodes);
  }
}

/** The checks of one file, each naming the field in its message. */
class Fields {
  constructor(file) {
    this.file = file;
  }

  fail(field, rule, value) {
    throw new Error(`${this.file}: ${field} must be ${rule}, got ${shown(value)}`);
  }

  whole(field, value, min, max) {
    if (!Number.isInteger(value) || value < min || value > max) this.fail(field, `a whole number from ${min} to ${max}`, value);
    return value;
  }

  number(field, value, min, max) {
    if (typeof value !== 'number' || !(value >= min && value <= max)) this.fail(field, `a number from ${min} to ${round(max)}`, value);
    return value;
  }

  oneOf(field, value, options, rule = `one of ${options.join(', ')}`) {
    if (!options.includes(value)) this.fail(field, rule, value);
    return value;
  }

  match(field, value, pattern, rule) {
    if (typeof value !== 'string' || !pattern.test(value)) this.fail(field, rule, value);
    return value;
  }

  object(field, value) {
    if (!value || typeof value !== 'object' || Array.isArray(value)) this.fail(field, 'an object', value);
    return value;
  }

  list(field, value, min, max, noun = 'items') {
    if (!Array.isArray(value) || value.length < min || value.length > max) {
      const count = min === max ? `${min}` : max === Infinity ? `at least ${min}` : `${min} to ${max}`;
      this.fail(field, `a list of ${count} ${noun}`, value);
    }
    return value;
  }

  numbers(field, value, min, max, low, high) {
    this.list(field, value, min, max, 'numbers');
    value.forEach((v, i) => this.number(`${field}[${i}]`, v, low, high));
    return value;
  }

  permutation(field, value, n) {
    this.list(field, value, n, n, 'term numbers');
    value.forEach((v, i) => this.whole(`${field}[${i}]`, v, 0, n - 1));
    if (new Set(value).size !== n) this.fail(field, `each term from 0 to ${n - 1} once`, value);
  }
}

/** A value as a message shows it: short, and telling text from numbers. */
function shown(value) {
  if (value === undefined) return 'nothing';
  if (Array.isArray(value)) return `a list of ${value.length}`;
  if (typeof value === 'string') return JSON.stringify(value.length > 40 ? `${value.slice(0, 40)}…` : value);
  if (typeof value === 'object' && value) return 'an object';
  return String(value);
}

function round(x) {
  return Number(x.toFixed(4));
}
