// What a frame draws: the shader branch, the face's layers each drawn tile
// binds (in binding order) and the uniforms: the viewer's mode (modes.js),
// with its table or its neighbourhood pass where it has them, or its
// false-colour composite (composite.js: a pass a source). The renderer draws
// what this says and knows no mode by name.

import { gridSize, uniformTable } from './atnormal.js';
import { PASS_COMPOSITE, compositeLayers, pick } from './composite.js';
import { layerUniforms } from './light.js';
import { MODES, detailLights, modeUniforms, taps } from './modes.js';

/** The face's layers a frame of `viewer` binds for each tile, in binding order (a composite's: one a pass). */
export function drawnLayers(viewer) {
  return viewer.composite ? compositeLayers(viewer.composite) : viewer.layersOf(viewer.mode);
}

/** {shader, shading, table, field, passes}: Renderer.draw's frame, its size and tiles aside. */
export function frameRecipe(viewer) {
  if (viewer.composite) return compositeRecipe(viewer);
  const { shader, atNormal } = MODES[viewer.mode];
  return { shader, shading: modeShading(viewer), table: atNormal ? normalTable(viewer) : null, field: field(viewer), passes: null };
}

/** The relight pass's uniforms of the mode's layers at `light` (light.js's layerUniforms), with the mode's. */
export function modeShading(viewer, light = viewer.objectLight) {
  const { face, mode } = viewer;
  const layers = viewer.layersOf(mode).map((name) => face.layers[name]);
  return { ...layerUniforms(face, layers, light), params: modeUniforms(mode, viewer.params[mode], face.family) };
}

function compositeRecipe(viewer) {
  const { face, objectLight: light, composite } = viewer;
  const layers = compositeLayers(composite);
  const passes = composite.map((source, k) => ({
    shading: { ...layerUniforms(face, [face.layers[layers[k]]], light), params: [pick(source), 0, 0, 0] },
  }));
  return { shader: PASS_COMPOSITE, shading: passes[0].shading, table: null, field: null, passes };
}

/** A neighbourhood mode's first pass: its FIELD_* branch and blur radius (device px); else null. */
function field(viewer) {
  const { mode, params, objectLight } = viewer;
  const { field: branch } = MODES[mode];
  const { radius, follow } = params[mode];
  if (!branch) return null;
  const lights = mode === 'detail' ? detailLights(objectLight, follow) : null;
  return { shader: branch, radius, taps: taps(radius), shadings: lights?.map((light) => modeShading(viewer, light)) };
}

/** The relight layer's uniforms at the nodes of a grid, for a mode that relights each pixel at its normal. */
function normalTable(viewer) {
  const { face } = viewer;
  const relight = face.layers[viewer.layersOf('relight')[0]];
  const texture = viewer.renderer.tableTexture(relight, () => uniformTable(face, relight));
  return { texture, grid: gridSize(relight) };
}
