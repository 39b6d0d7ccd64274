// Modes: named recipes over a face's layers, the same table as
// builder/relume/face/modes.py (tests/js/constants.test.mjs checks them equal,
// through tests/vectors/constants.json).
//
// A recipe names the layers the mode reads, in the order the shader binds
// them (u_layer0, u_layer1: texture unit = position), the fragment shader's
// branch that combines them (MODE_* in web/shaders/relight.frag), the
// defaults of its parameters and, for a mode that relights each pixel at its
// normal (atNormal), a table of the relight layer (atnormal.js); for a mode
// that looks at the neighbours, the FIELD_* branch of its first pass
// (renderer.js). A mode fetches only its layers' tiles.

export const MODES = freeze({
  relight: { layers: ['relight'], shader: 0, params: {} },
  normals: { layers: ['normals'], shader: 1, params: {} },
  specular: {
    layers: ['relight', 'normals'], shader: 2, params: { kd: 0.6, ks: 0.1, exponent: 75.0 },
    ranges: { kd: [0, 10], ks: [0, 10], exponent: [1, 1000] },
  },
  albedo: { layers: ['albedo'], shader: 3, params: {} },
  shading: { layers: ['normals'], shader: 4, params: {} },
  'diffuse-gain': {
    layers: ['relight', 'normals'], shader: 5, params: { gain: 1.5 }, ranges: { gain: [0, 10] }, atNormal: true,
  },
  'unsharp-image': { layers: ['relight'], shader: 6, params: { radius: 1, amount: 0.5 }, ranges: unsharpRanges(), field: 20 },
  'unsharp-luminance': { layers: ['relight'], shader: 7, params: { radius: 1, amount: 0.5 }, ranges: unsharpRanges(), field: 20 },
  'unsharp-coefficients': { layers: ['relight'], shader: 8, params: { radius: 1, amount: 0.5 }, ranges: unsharpRanges(), field: 21 },
  'unsharp-normals': {
    layers: ['relight', 'normals'], shader: 9, params: { radius: 1.5, amount: 1 }, ranges: unsharpRanges(), atNormal: true, field: 22,
  },
  detail: {
    layers: ['relight'], shader: 10, params: { radius: 2, amount: 0.8, follow: 0 }, ranges: { ...unsharpRanges(), follow: [0, 1] }, field: 23,
  },
  // an analysis map in false colour: its layer is the map chosen; low, high: the scale's ends in its stored range
  map: { layers: ['map'], shader: 11, params: { low: 0, high: 1 }, ranges: { low: [0, 1], high: [0, 1] } },
});

/**
 * The face's layers `mode` reads, in binding order; with a spectral `band`, that band's own (face.js names
 * them); the map mode's is the analysis map `map` (of the band, with one).
 */
export function modeLayers(mode, band = null, map = null) {
  const layers = MODES[mode].layers.map((name) => (name === 'map' ? map : name));
  return band ? layers.map((name) => (name === 'relight' ? `band:${band}` : `band:${band}:${name}`)) : layers;
}

// The detail mode's lights (neighbourhood.py's detail_lights): raking lights a third of a turn apart
// (follow 0), or the current light and the light turned 40 degrees either way (follow 1), or in between.
const DETAIL_AZIMUTHS = [90, 210, 330];
const DETAIL_ELEVATION = 30;
const DETAIL_TURN = 40;

export function detailLights([x, y, z], follow) {
  const rad = Math.PI / 180;
  const e = DETAIL_ELEVATION * rad;
  return DETAIL_AZIMUTHS.map((azimuth, k) => {
    const a = azimuth * rad;
    const turn = (k - 1) * DETAIL_TURN * rad;
    const still = [Math.cos(e) * Math.cos(a), Math.cos(e) * Math.sin(a), Math.sin(e)];
    const moving = [Math.cos(turn) * x - Math.sin(turn) * y, Math.sin(turn) * x + Math.cos(turn) * y, z];
    const mixed = still.map((v, i) => (1 - follow) * v + follow * moving[i]);
    const length = Math.max(Math.hypot(...mixed), 1e-12);
    return mixed.map((v) => v / length);
  });
}

/**
 * {key: number} of a link's 'key:value,key:value' (a mode's parameters in a
 * URL; the empty text or null: {}), or null if any pair is malformed.
 */
export function linkParams(text) {
  if (!text) return {};
  const pairs = text.split(',').map((pair) => pair.split(':'));
  const valid = pairs.every(([key, value, ...rest]) => /^[a-z]{1,32}$/.test(key) && value !== '' && Number.isFinite(Number(value)) && !rest.length);
  return valid ? Object.fromEntries(pairs.map(([key, value]) => [key, Number(value)])) : null;
}

// Taps each side of a neighbourhood mode's blur: three radii, at most MAX_TAPS (neighbourhood.py, blur.frag).
export const MAX_TAPS = 30;

export function taps(radius) {
  return Math.min(MAX_TAPS, Math.ceil(3 * radius));
}

function unsharpRanges() {
  return { radius: [0.5, 10], amount: [0, 10] };
}

// RTIViewer's specular lobe by basis family: (s, d) scale ks and divide the
// exponent (modes.py's SPECULAR_LOBES; every other family takes RGB PTM's).
const SPECULAR_LOBES = { hsh: [4, 5] };
const PTM_LOBE = [2, 1];

/**
 * A mode's parameters: its defaults, then `given` ({name: number}), checked
 * as modes.py's mode_params does (known names, finite numbers in range);
 * throws Error naming the first wrong one.
 */
export function checkedParams(name, given = {}) {
  const { params, ranges = {} } = MODES[name];
  const unknown = Object.keys(given).filter((key) => !Object.hasOwn(params, key));
  if (unknown.length) throw new Error(`mode ${name} has no parameter ${unknown.join(', ')} (it takes: ${Object.keys(params).join(', ') || 'none'})`);
  for (const [key, value] of Object.entries(given)) {
    const [lo, hi] = ranges[key] ?? [-Infinity, Infinity];
    if (typeof value !== 'number' || !Number.isFinite(value) || value < lo || value > hi) {
      throw new Error(`${name}'s ${key} must be a number from ${lo} to ${hi}, not ${value}`);
    }
  }
  return { ...params, ...given };
}

/** The shader's u_params of a mode (its params complete) for a face's basis family, as modes.py's Mode.uniforms. */
export function modeUniforms(name, params, family) {
  if (name === 'diffuse-gain') return [params.gain, 0, 0, 0];
  if (name === 'detail') return [params.amount, params.radius, params.follow, 0];
  if (name === 'map') return [params.low, params.high, 0, 0];
  if (MODES[name].field) return [params.amount, params.radius, 0, 0];
  if (name !== 'specular') return [0, 0, 0, 0];
  const [s, d] = SPECULAR_LOBES[family] ?? PTM_LOBE;
  return [params.kd, params.ks * s, params.exponent / d, 0];
}

function freeze(value) {
  if (value && typeof value === 'object') Object.values(value).forEach(freeze);
  return Object.freeze(value);
}
