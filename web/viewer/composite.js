// False-colour composites: three relit images of a face, one in each of the
// red, green and blue channels (builder/relume/face/composite.py, the same
// rule). A source is a spectral band by name, 'visible' (the visible light's
// relit luminance) or 'red', 'green', 'blue' (one channel of it). The frame
// draws each source in a pass of its own through relight.frag's
// PASS_COMPOSITE branch, into its channel only.

export const PASS_COMPOSITE = 30; // relight.frag's branch (no mode's number, no FIELD_*)
// What a source takes of its relit image: a channel, or 3 for the luminance (u_params.x; composite.py's PICKS)
export const PICKS = Object.freeze({ red: 0, green: 1, blue: 2, visible: 3 });
const LUMINANCE = 3;

/** The channel a source takes (3: its luminance, as for every band). */
export function pick(source) {
  return PICKS[source] ?? LUMINANCE;
}

/** The face's layer each source relights, in pass order. */
export function compositeLayers(sources) {
  return sources.map((source) => (Object.hasOwn(PICKS, source) ? 'relight' : `band:${source}`));
}

/** Whether `sources` are three of the face's bands, visible, red, green or blue. */
export function drawsComposite(face, sources) {
  const known = [...(face?.bands ?? []), ...Object.keys(PICKS)];
  return Array.isArray(sources) && sources.length === 3 && sources.every((s) => known.includes(s));
}

/** Throws, naming what the face offers, unless drawsComposite. */
export function checkComposite(face, sources) {
  if (!drawsComposite(face, sources)) {
    const known = [...(face?.bands ?? []), ...Object.keys(PICKS)];
    throw new Error(`a composite takes three sources, for red, green and blue, each one of ${known.join(', ')}; not ${sources}`);
  }
}

/** The composite a face with `bands` opens with: infrared false colour (ir, red, green) where it has ir. */
export function defaultComposite(bands) {
  if (bands.includes('ir')) return ['ir', 'red', 'green'];
  return [bands[0], 'visible', bands[1] ?? 'visible'];
}
