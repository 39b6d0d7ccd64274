// Relight's table of a data-driven basis (type rbf or bilinear, colorspace
// mrgb or mycc) read from its manifest's top level into the rule object of
// tablerule.js, as builder/relume/face/relighttable.py reads it (the
// reference; tests/js/relighttable.test.mjs checks it against its vectors,
// tests/vectors/relight.json). The fields are checked first (checks.js).
//
// `basis` holds bytes, plane (the mean first) by node by channel: offset
// (p * nodes + l) * 3 + k, the mean byte / 255 and plane p
// (byte - 127) / materials[0].range[p - 1]. An 'mycc' table weighs Y, C1, C2:
// plane p (image j = p / 3, channel c = p % 3) is masked to channel c when
// j < yccplanes[0] and to Y otherwise (OpenLIME's MYCC shader), then every row
// is converted to RGB, so that the rule is an RGB table like any other.

// Rows r, g, b over columns Y, C1, C2: OpenLIME's toRgb.
export const YCC_TO_RGB = [[1, 0.5, -0.5], [1, 0, 0.5], [1, -0.5, -0.5]];

/** How many coefficient planes a Relight manifest holds: the sum of yccplanes for 'mycc', else nplanes. */
export function relightPlanes(info) {
  return info.colorspace === 'mycc' ? info.yccplanes.reduce((a, b) => a + b, 0) : info.nplanes;
}

/** The spec tableRule takes: {name: 'rbf' | 'bln', table (nodes x (planes + 1) x RGB), lights, sigma | resolution}. */
export function relightRuleSpec(info) {
  const planes = relightPlanes(info);
  const rbf = info.type === 'rbf';
  const nodes = rbf ? info.lights.length / 3 : info.resolution ** 2;
  const range = info.materials[0].range;
  const split = info.colorspace === 'mycc' ? info.yccplanes[0] : null;
  const table = [];
  for (let l = 0; l < nodes; l++) {
    const rows = [];
    for (let p = 0; p <= planes; p++) {
      const at = (p * nodes + l) * 3;
      const row = info.basis.slice(at, at + 3).map((b) => (p ? (b - 127) / range[p - 1] : b / 255));
      rows.push(split === null ? row : yccToRgb(row, p ? (Math.floor((p - 1) / 3) < split ? (p - 1) % 3 : 0) : -1));
    }
    table.push(rows);
  }
  if (!rbf) return { name: 'bln', table, resolution: info.resolution };
  const lights = Array.from({ length: nodes }, (_, l) => info.lights.slice(3 * l, 3 * l + 3));
  return { name: 'rbf', table, lights, sigma: info.sigma };
}

/** An YCC row in RGB, keeping only channel `keep` (all three for -1: the mean). */
function yccToRgb(row, keep) {
  const masked = row.map((v, c) => (keep < 0 || c === keep ? v : 0));
  return YCC_TO_RGB.map((m) => m[0] * masked[0] + m[1] * masked[1] + m[2] * masked[2]);
}
