// The camera: where the face sits on screen. Pure geometry, no DOM.
//
// A view is {zoom, center, rotation}: zoom 1 fits the whole face in the
// viewport; center is the full-resolution image pixel at the middle of the
// viewport; rotation is in degrees, clockwise on screen. Screen and image
// coordinates both run x right, y down, in CSS pixels and image pixels.

const RADIANS = Math.PI / 180;

export class Camera {
  /** face: {width, height} in image pixels; options: {minZoom, maxTexelPixels}. */
  constructor(face, options = {}) {
    this.face = face;
    this.minZoom = options.minZoom ?? 0.5;
    // Zoom stops when one image pixel covers this many CSS pixels.
    this.maxTexelPixels = options.maxTexelPixels ?? 8;
    this.viewport = { width: 1, height: 1 };
    this.view = this.home();
  }

  setViewport(width, height) {
    this.viewport = { width: Math.max(1, width), height: Math.max(1, height) };
    this.view = this.limit(this.view);
  }

  /** The initial view: the whole face, centred, unrotated. */
  home() {
    return { zoom: 1, center: [this.face.width / 2, this.face.height / 2], rotation: 0 };
  }

  /** CSS pixels per image pixel at zoom 1. */
  fitScale() {
    return Math.min(this.viewport.width / this.face.width, this.viewport.height / this.face.height);
  }

  /** CSS pixels per image pixel in `view`. */
  scale(view = this.view) {
    return view.zoom * this.fitScale();
  }

  /** At least 4x the fit, however small the face; beyond that until a pixel covers maxTexelPixels. */
  maxZoom() {
    return Math.max(4, this.maxTexelPixels / this.fitScale());
  }

  /** `view` with zoom and center kept within bounds and rotation in [0, 360). */
  limit(view) {
    const zoom = Math.min(this.maxZoom(), Math.max(this.minZoom, view.zoom));
    const center = [
      Math.min(this.face.width, Math.max(0, view.center[0])),
      Math.min(this.face.height, Math.max(0, view.center[1])),
    ];
    const rotation = ((view.rotation % 360) + 360) % 360;
    return { zoom, center, rotation };
  }

  /** Change any of {zoom, center, rotation}; values that are not finite numbers keep the current ones. */
  set(view) {
    const next = { ...this.view };
    if (Number.isFinite(view.zoom)) next.zoom = view.zoom;
    if (Number.isFinite(view.rotation)) next.rotation = view.rotation;
    if (Array.isArray(view.center) && view.center.length === 2 && view.center.every(Number.isFinite)) next.center = [...view.center];
    this.view = this.limit(next);
    return this.view;
  }

  imageToScreen([x, y], view = this.view) {
    const s = this.scale(view);
    const [c, n] = trig(view.rotation);
    const dx = (x - view.center[0]) * s;
    const dy = (y - view.center[1]) * s;
    return [this.viewport.width / 2 + c * dx - n * dy, this.viewport.height / 2 + n * dx + c * dy];
  }

  screenToImage([u, v], view = this.view) {
    const s = this.scale(view);
    const [c, n] = trig(view.rotation);
    const du = u - this.viewport.width / 2;
    const dv = v - this.viewport.height / 2;
    return [view.center[0] + (c * du + n * dv) / s, view.center[1] + (-n * du + c * dv) / s];
  }

  /** The view that puts image point `image` under screen point `screen` at zoom and rotation of `view`. */
  anchored(view, image, screen) {
    const s = view.zoom * this.fitScale();
    const [c, n] = trig(view.rotation);
    const du = screen[0] - this.viewport.width / 2;
    const dv = screen[1] - this.viewport.height / 2;
    return { ...view, center: [image[0] - (c * du + n * dv) / s, image[1] - (-n * du + c * dv) / s] };
  }

  /** Zoom by `factor` keeping the image point under `screen` where it is. */
  zoomAt(factor, screen) {
    const image = this.screenToImage(screen);
    const zoom = Math.min(this.maxZoom(), Math.max(this.minZoom, this.view.zoom * factor));
    return this.set(this.anchored({ ...this.view, zoom }, image, screen));
  }

  /** Apply a two-finger gesture (see gestures.js): the image point under
   * `from` ends under `to`, scaled by `scale` and turned by `degrees` about it. */
  gesture({ from, to, scale, degrees }) {
    const image = this.screenToImage(from);
    const zoom = Math.min(this.maxZoom(), Math.max(this.minZoom, this.view.zoom * scale));
    return this.set(this.anchored({ ...this.view, zoom, rotation: this.view.rotation + degrees }, image, to));
  }

  /** The viewport's corners in image pixels (a convex quadrilateral). */
  visiblePolygon(view = this.view) {
    const { width, height } = this.viewport;
    return [[0, 0], [width, 0], [width, height], [0, height]].map((p) => this.screenToImage(p, view));
  }

  /** Column-major mat3 from image pixels to clip space (y up). */
  clipMatrix(view = this.view) {
    const s = this.scale(view);
    const [c, n] = trig(view.rotation);
    const sx = 2 / this.viewport.width;
    const sy = -2 / this.viewport.height;
    // screen = R * s * (p - center) + viewport / 2; clip = screen * (sx, sy) + (-1, 1)
    const a = c * s * sx;
    const b = -n * s * sx;
    const d = n * s * sy;
    const e = c * s * sy;
    const [cx, cy] = view.center;
    return new Float32Array([a, d, 0, b, e, 0, -(a * cx + b * cy), -(d * cx + e * cy), 1]);
  }
}

function trig(degrees) {
  return [Math.cos(degrees * RADIANS), Math.sin(degrees * RADIANS)];
}
