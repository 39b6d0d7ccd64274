// A face: its manifest (Relume's info.json or a Relight/OpenLIME one) read
// into one model in Relume's conventions, as builder/relume/face/manifest.py does
// (a Relight data-driven face's table as relighttable.js reads it).
//
// Model: {base, width, height, basis, storage, colorspace, thetaMax, tileSize,
// overlap, format, levels (coarse first), layers: {name: {rule, images, scale,
// bias, stored}}} where a plane's value is byte / 255 * scale + bias; `stored`
// lists the indices of the images that have tiles (the others carry nothing and
// are constants: scale 0). A layer's `rule` says how a light becomes its value:
// a basis name for the relightable layer (weights of that basis, summed over
// its planes) or, for a data-driven basis (rbf, bln), its table (tablerule.js);
// {grey, basis, storage} for a spectral band's relightable layer (`band:NAME`,
// listed in `bands`; its normals, albedo and maps are `band:NAME:normals`, ...);
// the analysis maps (relume build --layers: lo, od, ...) are listed in `maps`;
// `pixelSizeInMM` (Relight's field, relume build --pixel-size) and the mask's
// `coverage` (a fraction of the frame) let a page measure;
// null for a plain layer (normals, albedo: the dequantised texel). Every field
// is checked first (checks.js). `revision`, when the manifest has one,
// versions every tile URL (?v=): a server may cache tiles for good, and a
// rebuilt face is never served stale.

import { TABLE_RULES, checkOpenlime, checkRelume } from './checks.js';
import { relightPlanes, relightRuleSpec } from './relighttable.js';
import { tableRule } from './tablerule.js';
import { loadTarzoom } from './tarzoom.js';

// OpenLIME's viewer clamps the HSH zenith at pi/2 - 0.15: its faces are shown so.
export const OPENLIME_THETA_MAX = Math.PI / 2 - 0.15;
// The PTM term (in .ptm file order) each stored plane of a Relight face holds: plane k is term
// PTM_STORAGE[k], as builder/relume stores ptm and lptm too.
export const PTM_STORAGE = [5, 3, 4, 0, 2, 1];

/**
 * Fetch and read the face whose manifest is at `url` (a face folder or its
 * info.json). `load(url, kind)` returns the parsed JSON ('json') or text ('text').
 */
export async function openFace(url, load) {
  const manifest = url.endsWith('.json') ? url : `${url.replace(/\/?$/, '/')}info.json`;
  const base = manifest.slice(0, manifest.lastIndexOf('/') + 1);
  const file = manifest.split(/[?#]/)[0].split('/').pop(); // messages name the file, as a curator sees it
  const info = await load(manifest, 'json');
  if (info?.relume !== undefined) return relumeFace(base, info, file);
  const dzi = await load(`${base}plane_0.dzi`, 'text').then((text) => parseDzi(text, 'plane_0.dzi'), (e) => e);
  if (!(dzi instanceof Error)) return openlimeFace(base, info, dzi, file);
  checkOpenlime(info, null, file); // a face with no plane_0.dzi may be in Relight's tarzoom layout
  const images = range(Math.ceil(relightPlanes(info) / 3)).map((j) => `plane_${j}`);
  const tarzoom = await loadTarzoom(base, images, load);
  if (!tarzoom) throw dzi;
  return openlimeFace(base, info, tarzoom, file);
}

export function relumeFace(base, info, file = 'info.json') {
  checkRelume(info, file);
  const r = info.relume;
  const layers = {};
  for (const [name, spec] of Object.entries(r.layers)) {
    const constant = new Set(spec.constant ?? []);
    const stored = spec.images.flatMap((image, j) => (constant.has(image) ? [] : [j]));
    // Relume's manifest: the relight layer's weights come from relume.basis (a
    // polynomial) or its rule's table (data-driven); a band's by its own rule; the others are plain.
    const table = TABLE_RULES.includes(r.basis); // its rule checked by checkRelume
    const rule = name === 'relight' ? (table ? tableRule(spec.rule) : r.basis) : bandRule(spec.rule);
    layers[name] = { rule, images: spec.images, scale: spec.scale, bias: spec.bias, stored };
  }
  const bands = Object.keys(layers).filter((name) => /^band:[^:]+$/.test(name)).map((name) => name.slice(5));
  const maps = Object.keys(layers).filter((name) => !layers[name].rule && !/^(band:|normals$|albedo$)/.test(name));
  const levels = r.levels.map((l) => level(l.level, l.width, l.height, r.tile_size, (col, row) => l.tiles[row]?.[col] === '1'));
  return {
    base, width: info.width, height: info.height, format: info.format,
    basis: r.basis, family: info.type, storage: r.storage, colorspace: info.colorspace, thetaMax: r.theta_max,
    tileSize: r.tile_size, overlap: r.overlap, levels, layers, bands, maps, revision: r.revision,
    pixelSizeInMM: info.pixelSizeInMM ?? null, coverage: r.mask?.coverage ?? null,
  };
}

/** A spectral band's rule (a polynomial fitted to a grey band, one plane a term: checkRelume checked it), or null. */
function bandRule(spec) {
  return spec ? { grey: true, basis: spec.name, storage: spec.storage } : null;
}

/** pyramid: plane_0.dzi parsed (parseDzi), or a tarzoom layout (tarzoom.js: its own level sizes, tile URLs and tiles present). */
export function openlimeFace(base, info, pyramid, file = 'info.json') {
  checkOpenlime(info, pyramid, file);
  const nplanes = relightPlanes(info);
  const basis = openlimeBasis(info);
  // a data-driven basis (rbf, bln) weighs its planes one by one through its table; the last image's spare channels hold nothing
  const table = TABLE_RULES.includes(basis);
  const storage = table ? range(nplanes) : info.type === 'hsh' ? range(nplanes / 3) : PTM_STORAGE;
  const { scale: s, bias: b } = info.materials[0];
  const images = Array.from({ length: Math.ceil(nplanes / 3) }, (_, j) => `plane_${j}`);
  const spare = new Array(3 * images.length - nplanes).fill(0);
  const scale = [...s.slice(0, nplanes), ...spare];
  const bias = [...b.slice(0, nplanes).map((v, p) => -v * s[p]), ...spare];
  const tarzoom = pyramid.tileUrl ? pyramid : undefined; // Deep Zoom has every tile, at OpenLIME's level sizes
  const levels = (tarzoom?.levels ?? openlimeLevels(info.width, info.height, pyramid.tileSize))
    .map(([width, height], n) => level(n, width, height, pyramid.tileSize, tarzoom && ((col, row) => tarzoom.present(n, col, row))));
  return {
    base, width: info.width, height: info.height, format: info.format ?? pyramid.format,
    basis, family: info.type, storage,
    colorspace: info.colorspace ?? 'rgb', thetaMax: OPENLIME_THETA_MAX,
    tileSize: pyramid.tileSize, overlap: pyramid.overlap, levels,
    layers: { relight: { rule: table ? tableRule(relightRuleSpec(info)) : basis, images, scale, bias, stored: range(images.length) } },
    bands: [], maps: [], tarzoom, pixelSizeInMM: info.pixelSizeInMM ?? null, coverage: null,
  };
}

/**
 * [[width, height], ...] of a Relight/OpenLIME pyramid's levels, coarse first:
 * they start at the level that fits one tile (not at 1x1 px) and halve,
 * rounding up, from full size. builder/relume/face/manifest.py's openlime_levels is
 * the same rule (tests/js/constants.test.mjs checks its cases).
 */
export function openlimeLevels(width, height, tileSize) {
  const finest = Math.max(0, Math.ceil(Math.log2(Math.max(width, height) / tileSize)));
  return range(finest + 1).map((n) => {
    const f = 2 ** (finest - n);
    return [Math.ceil(width / f), Math.ceil(height / f)];
  });
}

function openlimeBasis(info) {
  const colorspace = info.colorspace ?? 'rgb';
  const prefix = colorspace === 'ycc' ? 'y' : '';
  if (info.type === 'hsh' && colorspace !== 'lrgb') return `${prefix}hsh${Math.round(Math.sqrt(info.nplanes / 3))}`;
  if (info.type === 'ptm') return colorspace === 'lrgb' ? 'lptm' : `${prefix}ptm`;
  if (info.type === 'rbf') return 'rbf';
  if (info.type === 'bilinear') return 'bln';
  throw new Error(`type ${info.type} with colorspace ${colorspace} is not supported`);
}

function range(n) {
  return Array.from({ length: n }, (_, k) => k);
}

/** One level: the tiles `present(col, row)` says it holds, or all. */
function level(number, width, height, tileSize, present = () => true) {
  const cols = Math.ceil(width / tileSize);
  const rows = Math.ceil(height / tileSize);
  return { number, width, height, cols, rows, present };
}

/**
 * {format, overlap, tileSize, width, height} of a Deep Zoom descriptor:
 * numbers where the attributes are whole numbers, else their text (for
 * checkOpenlime to name).
 */
export function parseDzi(text, name = 'descriptor') {
  const attr = (key) => {
    const m = String(text).match(new RegExp(`${key}="([^"]*)"`));
    if (!m) throw new Error(`${name}: Deep Zoom descriptor lacks ${key}`);
    return m[1];
  };
  const whole = (key) => (/^\d{1,9}$/.test(attr(key)) ? Number(attr(key)) : attr(key));
  return {
    format: attr('Format'), overlap: whole('Overlap'), tileSize: whole('TileSize'), width: whole('Width'), height: whole('Height'),
  };
}

/** URL of one tile image (versioned by the face's revision, when it has one). */
export function tileUrl(face, image, number, col, row) {
  if (face.tarzoom) return face.tarzoom.tileUrl(image, number, col, row);
  const url = `${face.base}${image}_files/${number}/${col}_${row}.${face.format}`;
  return face.revision ? `${url}?v=${face.revision}` : url;
}
