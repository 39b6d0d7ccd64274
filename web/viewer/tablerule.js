// Data-driven weight rules: a table of per-node plane weights in the manifest
// (relume.layers.relight.rule = {name: 'rbf' | 'bln', table, ...}),
// interpolated at the light on the CPU. The numbers follow TableBasis in
// builder/relume/core/bases.py (the reference); tests/js/tablerule.test.mjs
// checks them against its test vectors (tests/vectors/tables.json).
//
// table: per node, row 0 a constant RGB colour (the mean) and row 1 + p the
// RGB weight of coefficient plane p. 'rbf': the nodes are the capture lights,
// weighted by OpenLIME's rule; 'bln': a resolution x resolution grid over the
// octahedral map rotated 45 degrees (node x + y * resolution), bilinear.

// OpenLIME drops the normalised RBF weights at or below this and renormalises the rest.
export const RBF_CUT = 0.001;

/**
 * The rule of a manifest's rule object (checked by checks.js first):
 * {name, nodes, planes, table: Float64Array(nodes * (planes + 1) * 3),
 * lights: Float64Array(3 * nodes) (rbf), sigma (rbf), resolution (bln)}.
 */
export function tableRule(spec) {
  const nodes = spec.table.length;
  const planes = spec.table[0].length - 1;
  const rule = { name: spec.name, nodes, planes, table: Float64Array.from(spec.table.flat(2)) };
  if (spec.name === 'rbf') Object.assign(rule, { lights: Float64Array.from(spec.lights.flat()), sigma: spec.sigma });
  else rule.resolution = spec.resolution;
  return rule;
}

/** Interpolation weights of the rule's nodes at one light: Float64Array(nodes). */
export function nodeWeights(rule, light) {
  return rule.name === 'rbf' ? rbfNodeWeights(rule.lights, light, rule.sigma) : bilinearNodeWeights(light, rule.resolution);
}

/**
 * OpenLIME's RBF weights of the nodes (flat x, y, z per node) at one light:
 * exp(-|l - l_i|^2 / sigma^2), normalised, those at or under RBF_CUT dropped,
 * renormalised. Distances are shifted by the nearest node's before the
 * exponential (the normalised weights stay, a far light does not underflow).
 */
export function rbfNodeWeights(nodes, [x, y, z], sigma) {
  const count = nodes.length / 3;
  const d2 = new Float64Array(count);
  let nearest = Infinity;
  for (let i = 0; i < count; i++) {
    d2[i] = (x - nodes[3 * i]) ** 2 + (y - nodes[3 * i + 1]) ** 2 + (z - nodes[3 * i + 2]) ** 2;
    nearest = Math.min(nearest, d2[i]);
  }
  const w = d2.map((d) => Math.exp(-(d - nearest) / sigma ** 2));
  const total = sum(w);
  for (let i = 0; i < count; i++) w[i] = w[i] / total > RBF_CUT ? w[i] / total : 0;
  const kept = sum(w);
  return w.map((v) => v / kept);
}

/** [x, y] in [0, resolution - 1] of a light on the octahedral map rotated 45 degrees. */
export function octahedral([lx, ly, lz], resolution) {
  const s = Math.abs(lx) + Math.abs(ly) + Math.abs(lz);
  return [(((lx + ly) / s + 1) / 2) * (resolution - 1), (((ly - lx) / s + 1) / 2) * (resolution - 1)];
}

/** Bilinear weights of the grid nodes around one light: Float64Array(resolution^2). */
export function bilinearNodeWeights(light, resolution) {
  const [x, y] = octahedral(light, resolution);
  const cx = Math.min(Math.max(Math.floor(x), 0), resolution - 2);
  const cy = Math.min(Math.max(Math.floor(y), 0), resolution - 2);
  const dx = x - cx;
  const dy = y - cy;
  const out = new Float64Array(resolution * resolution);
  out[cx + cy * resolution] += (1 - dx) * (1 - dy);
  out[cx + 1 + cy * resolution] += dx * (1 - dy);
  out[cx + (cy + 1) * resolution] += (1 - dx) * dy;
  out[cx + 1 + (cy + 1) * resolution] += dx * dy;
  return out;
}

/** The table interpolated at one light: Float64Array((planes + 1) * 3), row 0 the constant colour. */
export function tableAt(rule, light) {
  const w = nodeWeights(rule, light);
  const row = (rule.planes + 1) * 3;
  const out = new Float64Array(row);
  for (let m = 0; m < rule.nodes; m++) {
    if (!w[m]) continue;
    for (let k = 0; k < row; k++) out[k] += w[m] * rule.table[m * row + k];
  }
  return out;
}

const last = new WeakMap(); // layer -> {light, uniforms}: a frame drawn for a tile, not a light, reuses them

/**
 * Uniforms of the relight pass for a layer whose rule is a table, as
 * builder/relume/face/render.py's shader_uniforms: plane p of image j feeds
 * M_j[c_in = p % 3][c_out] = weight(c_out, p) * scale[p]; the bias is the
 * weighted plane biases plus the table's constant colour. Planes past the
 * table's (padding to whole images) weigh nothing.
 */
export function tableUniforms(layer, light) {
  const memo = last.get(layer);
  if (memo && memo.light.every((v, i) => v === light[i])) return memo.uniforms;
  const { rule, scale } = layer;
  const t = tableAt(rule, light);
  const images = scale.length / 3;
  const matrices = new Float32Array(9 * images);
  const bias = [0, 0, 0];
  for (let p = 0; p < Math.min(rule.planes, 3 * images); p++) {
    for (let out = 0; out < 3; out++) {
      const weight = t[3 * (1 + p) + out];
      matrices[9 * Math.floor(p / 3) + 3 * (p % 3) + out] = weight * scale[p];
      bias[out] += weight * layer.bias[p];
    }
  }
  for (let out = 0; out < 3; out++) bias[out] += t[out];
  const uniforms = { matrices, bias };
  last.set(layer, { light: [...light], uniforms });
  return uniforms;
}

function sum(values) {
  let total = 0;
  for (const v of values) total += v;
  return total;
}
