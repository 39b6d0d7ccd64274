// The light: basis weights for a light direction, and the per-image uniforms
// the relight shader takes. The numbers follow builder/relume/core/bases.py (the
// reference); tests/js/light.test.mjs checks them against its test vectors.
// A data-driven rule (a table, rbf or bln) is evaluated in tablerule.js.
//
// Lights are unit vectors: x right, y up in the image, z toward the camera.

import { tableUniforms } from './tablerule.js';

// Relight's YCbCr to RGB (full range, Cb and Cr centred on one half): rows R,
// G, B, columns Cb, Cr; core/bases.py's YCC_CHROMA.
const YCC_CHROMA = [[0, 1.402], [-0.344136, -0.714136], [1.772, 0]];

/** Weights of every term of `basis` ('hsh1'..'hsh4', 'ptm', 'lptm'; Relight's ycc 'yhsh1'..'yptm') for one light. */
export function basisWeights(basis, light, thetaMax) {
  const polynomial = basis.replace(/^y/, '');
  if (polynomial.startsWith('hsh')) return hshWeights(light, Number(polynomial.slice(3)), thetaMax);
  if (polynomial === 'ptm' || polynomial === 'lptm') return ptmWeights(light);
  throw new Error(`unknown basis ${basis}`);
}

/** Hemispherical harmonics of `order` (1..4): order^2 weights, term l(l+1)+m. */
export function hshWeights([x, y, z], order, thetaMax) {
  const length = Math.hypot(x, y, z);
  const theta = Math.min(Math.acos(Math.max(-1, Math.min(1, z / length))), thetaMax);
  let phi = Math.atan2(y, x);
  if (phi < 0) phi += 2 * Math.PI;
  const c = Math.cos(theta);
  const t = 2 * c - 1;
  const sinT = 2 * Math.sqrt(Math.max(c - c * c, 0));
  const out = new Array(order * order);
  for (let l = 0; l < order; l++) {
    for (let m = -l; m <= l; m++) {
      const a = Math.abs(m);
      const norm = Math.sqrt(((2 * l + 1) / (2 * Math.PI)) * factorial(l - a) / factorial(l + a));
      let value = norm * legendre(l, a, t, sinT);
      if (a) value *= Math.SQRT2 * (m < 0 ? Math.cos(a * phi) : Math.sin(a * phi)) * (a % 2 ? 1 : -1);
      out[l * (l + 1) + m] = value;
    }
  }
  return out;
}

/** PTM in .ptm file order: lu^2, lv^2, lu lv, lu, lv, 1. */
export function ptmWeights([u, v]) {
  return [u * u, v * v, u * v, u, v, 1];
}

function factorial(n) {
  let f = 1;
  for (let k = 2; k <= n; k++) f *= k;
  return f;
}

// Associated Legendre P_l^m(x) without the Condon-Shortley phase.
function legendre(l, m, x, sinX) {
  let pmm = 1;
  for (let k = 1; k < 2 * m; k += 2) pmm *= k;
  pmm *= sinX ** m;
  if (l === m) return pmm;
  let prev = pmm;
  let cur = x * (2 * m + 1) * pmm;
  for (let n = m + 2; n <= l; n++) [prev, cur] = [cur, ((2 * n - 1) * x * cur - (n + m - 1) * prev) / (n - m)];
  return cur;
}

/**
 * Uniforms of the relight pass for one light.
 *
 * layer: {rule (its basis name, or a table rule object, as face.js gives it),
 * scale, bias} per stored plane (3 per image); face: {storage, colorspace,
 * thetaMax}. Returns {matrices: Float32Array(9 * images), bias: [r, g, b]}:
 * output = sum_j M_j * texel_j + bias (texels in 0..1, M_j column-major as
 * GLSL wants), times the colour image for 'lrgb' (see imageUniforms).
 */
export function relightUniforms(face, layer, light) {
  const grey = layer.rule?.grey; // a spectral band's rule: a polynomial, its own storage, one plane a term
  if (layer.rule && typeof layer.rule === 'object' && !grey) return tableUniforms(layer, light);
  const colorspace = grey ? 'grey' : face.colorspace;
  const w = basisWeights(grey ? layer.rule.basis : layer.rule, light, face.thetaMax);
  const stored = (grey ? layer.rule.storage : face.storage).map((k) => w[k]);
  const images = layer.scale.length / 3;
  const matrices = new Float32Array(9 * images);
  const ycc = colorspace === 'ycc';
  const bias = ycc ? YCC_CHROMA.map(([cb, cr]) => -0.5 * (cb + cr)) : [0, 0, 0];
  const weigh = planeWeight(colorspace, stored);
  for (let p = 0; p < 3 * images; p++) {
    const j = Math.floor(p / 3);
    const channel = p % 3;
    for (let out = 0; out < 3; out++) {
      const weight = weigh(p, out);
      matrices[9 * j + 3 * channel + out] = weight * layer.scale[p];
      bias[out] += weight * layer.bias[p];
    }
  }
  return { matrices, bias };
}

// (plane, output channel) -> weight. rgb: plane p feeds output p % 3; lrgb:
// every output gets the luminance planes (the colour image, planes 0-2, is
// multiplied, not summed); ycc: every output gets each image's first plane,
// image 0's other two are Cb and Cr, the rest hold nothing; grey (a spectral
// band, bases.py's GreyBasis): every output gets plane p's term, the padding nothing.
function planeWeight(colorspace, stored) {
  if (colorspace === 'grey') return (p) => stored[p] ?? 0;
  if (colorspace === 'lrgb') return (p) => (p < 3 ? 0 : stored[p - 3]);
  if (colorspace === 'ycc') return (p, out) => (p % 3 === 0 ? stored[p / 3] : p < 3 ? YCC_CHROMA[out][p - 1] : 0);
  return (p, out) => (p % 3 === out ? stored[Math.floor(p / 3)] : 0);
}

/**
 * The relight pass's uniforms of a mode's layers at `light`, each by its rule: the layer with a
 * rule is relit (the shader's one dot product), a plain one (rule null) only dequantised.
 */
export function layerUniforms(face, layers, light) {
  const relit = layers.find((l) => l.rule !== null);
  const plain = layers.find((l) => l.rule === null);
  const { matrices, bias } = relit ? relightUniforms(face, relit, light) : { matrices: new Float32Array(0), bias: [0, 0, 0] };
  const colour = relit ? imageUniforms(relit, 0) : { scale: [1, 1, 1], bias: [0, 0, 0] };
  const layer = plain ? imageUniforms(plain, 0) : { scale: [1, 1, 1], bias: [0, 0, 0] };
  return {
    images: relit ? relit.images.length : 0, matrices, bias, lrgb: face.colorspace === 'lrgb' && !relit?.rule?.grey,
    colourScale: colour.scale, colourBias: colour.bias, layerScale: layer.scale, layerBias: layer.bias, light,
  };
}

/** Dequantisation of one image (3 planes) as a vec3 scale and bias. */
export function imageUniforms(layer, image = 0) {
  return {
    scale: layer.scale.slice(3 * image, 3 * image + 3),
    bias: layer.bias.slice(3 * image, 3 * image + 3),
  };
}

/** A vector of length one in the direction of [x, y, z] (a zero vector stays as it is). */
export function normalise([x, y, z]) {
  const n = Math.hypot(x, y, z) || 1;
  return [x / n, y / n, z / n];
}

/** The unit light for a point (dx, dy) of the unit disc (y up); outside it, on the rim. */
export function lightFromDisc(dx, dy) {
  const r = Math.hypot(dx, dy);
  if (r >= 1) return [dx / r, dy / r, 0];
  return [dx, dy, Math.sqrt(1 - r * r)];
}

/** A light turned by `radians` about the view axis (counter-clockwise, y up). */
export function rotateLight([x, y, z], radians) {
  const c = Math.cos(radians);
  const s = Math.sin(radians);
  return [c * x - s * y, s * x + c * y, z];
}
