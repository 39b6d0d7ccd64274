// "Show me": the light and view glide to the curator's choice.

export const SHOW_ME_MS = 1200;

/**
 * The light and view at time t (0..1) of the glide from `from` to a show
 * ({light?, zoom?, center?, rotation?}; what it leaves out stays): eased in
 * and out, zoom by ratio, the shorter way round.
 */
export function showMeAt(from, show, t) {
  const e = t < 0.5 ? 2 * t * t : 1 - (-2 * t + 2) ** 2 / 2;
  const mix = (a, b) => a + (b - a) * e;
  const light = show.light ?? from.light;
  const zoom = show.zoom ?? from.view.zoom;
  const center = show.center ?? from.view.center;
  const turn = (((((show.rotation ?? from.view.rotation) - from.view.rotation) % 360) + 540) % 360) - 180;
  return {
    view: {
      zoom: from.view.zoom * (zoom / from.view.zoom) ** e,
      center: [mix(from.view.center[0], center[0]), mix(from.view.center[1], center[1])],
      rotation: from.view.rotation + turn * e,
    },
    light: [0, 1, 2].map((k) => mix(from.light[k], light[k])),
  };
}

/**
 * Glide `viewer` to `show` over SHOW_ME_MS (at once when `instant`), a step
 * per animation frame of `frames` (its requestAnimationFrame and
 * cancelAnimationFrame); returns a function that stops it.
 */
export function showMe(viewer, show, instant, frames = globalThis) {
  const from = { light: viewer.light, view: viewer.view };
  const start = performance.now();
  let frame;
  const step = (now) => {
    const t = instant ? 1 : Math.min(1, (now - start) / SHOW_ME_MS);
    const { view, light } = showMeAt(from, show, t);
    viewer.setView(view);
    viewer.setLight(...light);
    frame = t < 1 ? frames.requestAnimationFrame(step) : null;
  };
  frame = frames.requestAnimationFrame(step);
  return () => frames.cancelAnimationFrame(frame);
}
