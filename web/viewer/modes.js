// Modes: named recipes over a face's layers, the same table as
// builder/relume/face/modes.py (tests/js/constants.test.mjs checks them equal,
// through tests/vectors/constants.json).
//
// A recipe names the layers the mode reads, in the order the shader binds
// them (u_layer0, u_layer1: texture unit = position), the fragment shader's
// branch that combines them (MODE_* in web/shaders/relight.frag), and the
// defaults of its parameters. A mode fetches only its layers' tiles.

export const MODES = freeze({
  relight: { layers: ['relight'], shader: 0, params: {} },
  normals: { layers: ['normals'], shader: 1, params: {} },
  specular: { layers: ['relight', 'normals'], shader: 2, params: { kd: 1.0, ks: 0.35, exponent: 30.0 } },
  albedo: { layers: ['albedo'], shader: 3, params: {} },
});

function freeze(value) {
  if (value && typeof value === 'object') Object.values(value).forEach(freeze);
  return Object.freeze(value);
}
