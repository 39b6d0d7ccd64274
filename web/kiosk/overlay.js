// The hotspots on the coin: finger-sized buttons in the viewer's overlay that
// follow the view.
//
// A view change costs little whatever the number of hotspots (47,837 on one
// face froze the kiosk for half a second at each): the buttons sit in one
// layer, placed in image coordinates about an anchor point, and a pan or a
// turn only moves that layer (one CSS transform). A zoom re-sizes the buttons
// on screen, and only those exist: at most MAX_BUTTONS, the largest regions
// first (a screen holds a few hundred finger-sized targets at most; the
// others appear as the visitor zooms in). The work is done once per frame.

import { buttonRect, largestFirst, layerPlace, MIN_TOUCH_PX, onScreen, regionBox } from './hotspots.js';

export const MAX_BUTTONS = 400;
const FAR_PX = 1e5; // re-anchor before layer coordinates outgrow CSS's precision

export class HotspotOverlay {
  /** viewer: the Viewer; button(spot): a new <button> for one hotspot. */
  constructor(viewer, button) {
    this.viewer = viewer;
    this.button = button;
    this.layer = document.createElement('div');
    this.layer.className = 'hotspot-layer';
    viewer.overlay.appendChild(this.layer);
    this.show([]);
    this.unlisten = viewer.on('view', () => this.schedule());
    this.resizes = new ResizeObserver(() => this.schedule());
    this.resizes.observe(viewer.container);
  }

  /** Stop following the viewer and take the buttons away. */
  destroy() {
    this.unlisten();
    this.resizes.disconnect();
    cancelAnimationFrame(this.frame);
    this.frame = null;
    this.destroyed = true;
    this.layer.remove();
  }

  /** Show these hotspots (one face's) instead of the ones before. */
  show(spots) {
    this.spots = spots;
    this.boxes = spots.map((s) => regionBox(s.region));
    this.order = largestFirst(this.boxes);
    this.buttons = new Map(); // spot index -> its button, for the spots on screen
    this.fitted = new Map(); // spot index -> the layout its button was sized for
    this.layout = 0;
    this.anchor = null;
    this.layer.replaceChildren();
    this.schedule();
  }

  schedule() {
    if (this.destroyed) return;
    this.frame ??= requestAnimationFrame(() => {
      this.frame = null;
      this.place();
    });
  }

  place() {
    const camera = this.viewer.camera;
    if (!camera || !this.spots.length) return;
    const scale = camera.scale();
    if (!this.anchor || scale !== this.scale || this.far(camera)) {
      // A new layout: the layer's origin at the centre of the view, buttons sized for this zoom.
      this.anchor = camera.view.center;
      this.scale = scale;
      this.layout += 1;
    }
    const { at, rotation } = layerPlace(camera, this.anchor);
    this.layer.style.transform = `translate(${at[0]}px, ${at[1]}px) rotate(${rotation}deg)`;
    this.update(onScreen(this.boxes, this.order, camera.visiblePolygon(), MIN_TOUCH_PX / scale, MAX_BUTTONS));
  }

  far(camera) {
    const [x, y] = camera.imageToScreen(this.anchor);
    return Math.hypot(x - camera.viewport.width / 2, y - camera.viewport.height / 2) > FAR_PX;
  }

  /** Make the buttons of `wanted` (and only those, but a focused one) exist and fit the layout. */
  update(wanted) {
    const keep = new Set(wanted);
    for (const [i, button] of this.buttons) {
      if (keep.has(i) || button === document.activeElement) continue;
      button.remove();
      this.buttons.delete(i);
      this.fitted.delete(i);
    }
    const added = wanted.filter((i) => !this.buttons.has(i));
    for (const i of added) this.buttons.set(i, this.button(this.spots[i]));
    for (const [i, button] of this.buttons) if (this.fitted.get(i) !== this.layout) this.fit(button, i);
    this.insert(added);
  }

  fit(button, i) {
    const r = buttonRect(this.boxes[i], this.scale, this.anchor);
    Object.assign(button.style, { left: `${r.left}px`, top: `${r.top}px`, width: `${r.width}px`, height: `${r.height}px` });
    this.fitted.set(i, this.layout);
  }

  /** Put new buttons into the layer in the curator's order, so that Tab follows it. */
  insert(added) {
    if (!added.length) return;
    const isNew = new Set(added);
    let next = null;
    for (const i of [...this.buttons.keys()].sort((a, b) => b - a)) {
      const button = this.buttons.get(i);
      if (isNew.has(i)) this.layer.insertBefore(button, next);
      next = button;
    }
  }
}
