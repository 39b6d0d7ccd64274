// The input: Pointer Events, wheel and keys on the viewer's element, turned
// into intents for the viewer (light, gesture, zoom, rotate, reset). Listening
// on the element that holds the canvas and its overlays lets a drag that
// starts on an overlay (a hotspot) still move the light or the coin.

import { discPoint, isDoubleTap, twoFingers } from './gestures.js';

const DRAG_PX = 6; // movement that turns a press into a drag
const KEY_LIGHT_STEP = 0.05;
const KEY_PAN_PX = 60; // Shift+arrow moves the view this far

export class Input {
  /**
   * element: the viewer's container; actions: {light([dx, dy]) (screen disc,
   * y up), lightBy([ddx, ddy]), gesture(t), zoomAt(factor, [x, y]), zoomBy(factor),
   * pan([dx, dy]), rotateBy(degrees), reset()}.
   */
  constructor(element, actions) {
    this.element = element;
    this.actions = actions;
    this.pointers = new Map(); // id -> {at, start, button}
    this.lastTap = null;
    this.listeners = [
      ['pointerdown', (e) => this.down(e)], ['pointermove', (e) => this.move(e)],
      ['pointerup', (e) => this.up(e)], ['pointercancel', (e) => this.up(e, true)],
      ['wheel', (e) => this.wheel(e), { passive: false }], ['keydown', (e) => this.key(e)],
      ['contextmenu', (e) => e.preventDefault()],
    ];
    for (const [name, handler, options] of this.listeners) element.addEventListener(name, handler, options);
  }

  destroy() {
    for (const [name, handler, options] of this.listeners) this.element.removeEventListener(name, handler, options);
  }

  local(e) {
    const r = this.element.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }

  disc(at) {
    const r = this.element.getBoundingClientRect();
    return discPoint(at, r.width, r.height);
  }

  down(e) {
    const at = this.local(e);
    const pan = e.pointerType === 'mouse' && (e.button === 1 || e.button === 2 || e.shiftKey);
    if (e.pointerType === 'mouse' && e.button !== 0 && !pan) return;
    this.pointers.set(e.pointerId, { at, start: at, time: e.timeStamp, pan, dragging: false });
    // A press on the coin itself moves the light at once; one on an overlay waits for a drag.
    if (this.pointers.size === 1 && !pan && e.target.tagName === 'CANVAS') this.actions.light(this.disc(at));
  }

  move(e) {
    const p = this.pointers.get(e.pointerId);
    if (!p) return;
    const at = this.local(e);
    if (!p.dragging && Math.hypot(at[0] - p.start[0], at[1] - p.start[1]) < DRAG_PX) return;
    if (!p.dragging) {
      p.dragging = true;
      this.element.setPointerCapture?.(e.pointerId);
    }
    if (this.pointers.size >= 2) {
      const [a, b] = [...this.pointers.entries()].slice(0, 2);
      const before = [a[1].at, b[1].at];
      p.at = at;
      this.actions.gesture(twoFingers(before[0], before[1], a[1].at, b[1].at));
      return;
    }
    const from = p.at;
    p.at = at;
    if (p.pan) this.actions.pan([at[0] - from[0], at[1] - from[1]]);
    else this.actions.light(this.disc(at));
  }

  up(e, cancelled = false) {
    const p = this.pointers.get(e.pointerId);
    if (!p) return;
    this.pointers.delete(e.pointerId);
    if (cancelled || p.dragging || this.pointers.size) return;
    const tap = { time: e.timeStamp, at: this.local(e) };
    if (isDoubleTap(this.lastTap, tap)) {
      this.actions.zoomAt(2, tap.at);
      this.lastTap = null;
    } else {
      this.lastTap = tap;
    }
  }

  wheel(e) {
    e.preventDefault();
    const lines = e.deltaMode === 1 ? 33 : e.deltaMode === 2 ? 400 : 1;
    this.actions.zoomAt(Math.exp(-e.deltaY * lines * 0.0015), this.local(e));
  }

  key(e) {
    const step = KEY_LIGHT_STEP;
    const keys = {
      ArrowLeft: () => this.actions.lightBy([-step, 0]), ArrowRight: () => this.actions.lightBy([step, 0]),
      ArrowUp: () => this.actions.lightBy([0, step]), ArrowDown: () => this.actions.lightBy([0, -step]),
      '+': () => this.actions.zoomBy(1.25), '=': () => this.actions.zoomBy(1.25), '-': () => this.actions.zoomBy(0.8),
      r: () => this.actions.rotateBy(15), R: () => this.actions.rotateBy(-15), 0: () => this.actions.reset(),
    };
    const pans = { ArrowLeft: [KEY_PAN_PX, 0], ArrowRight: [-KEY_PAN_PX, 0], ArrowUp: [0, KEY_PAN_PX], ArrowDown: [0, -KEY_PAN_PX] };
    const action = e.shiftKey && pans[e.key] ? () => this.actions.pan(pans[e.key]) : keys[e.key]; // Shift: the view moves
    if (!action || e.ctrlKey || e.metaKey || e.altKey) return;
    e.preventDefault();
    action();
  }
}
