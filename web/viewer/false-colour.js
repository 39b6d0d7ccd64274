// The colour scale the map mode draws an analysis map in: viridis as 17 sRGB
// stops joined linearly, builder/relume/face/false_colour.py's (the JS tests
// check them equal). The shader reads them as u_scale; a legend draws them as
// a CSS gradient.

export const STOPS = Object.freeze([
  [0.267, 0.0049, 0.3294], [0.2823, 0.095, 0.4173], [0.2788, 0.1755, 0.4834], [0.259, 0.2515, 0.5247],
  [0.2297, 0.3224, 0.5457], [0.1994, 0.3876, 0.5546], [0.1727, 0.4488, 0.5579], [0.149, 0.5081, 0.5572],
  [0.1276, 0.5669, 0.5506], [0.1206, 0.6258, 0.5335], [0.1579, 0.6838, 0.5017], [0.2461, 0.7389, 0.452],
  [0.3692, 0.7889, 0.3829], [0.516, 0.8312, 0.2943], [0.6785, 0.8637, 0.1895], [0.8456, 0.8873, 0.0997],
  [0.9932, 0.9062, 0.1439],
].map((stop) => Object.freeze(stop)));

/** [r, g, b] in 0..1 at `t` along the scale (clamped to 0..1), as the shader's MODE_MAP branch. */
export function falseColour(t) {
  const x = Math.min(Math.max(t, 0), 1) * (STOPS.length - 1);
  const low = Math.min(Math.floor(x), STOPS.length - 2);
  const f = x - low;
  return STOPS[low].map((v, c) => v * (1 - f) + STOPS[low + 1][c] * f);
}

/** [[CSS colour, position 0..1]] of the scale's stops, for a canvas gradient. */
export function cssStops(stops = STOPS) {
  return stops.map((rgb, k) => [`rgb(${rgb.map((v) => Math.round(v * 255)).join(',')})`, k / (stops.length - 1)]);
}

/** A CSS linear-gradient of the scale, its low end first along `direction` ('to right', 'to top'). */
export function gradient(direction = 'to right') {
  return `linear-gradient(${direction}, ${cssStops().map(([colour, at]) => `${colour} ${100 * at}%`).join(', ')})`;
}
