// The hotspots of one face, drawn over the relightable viewer and edited
// there: select, move and resize with the pointer or the keys, draw new ones,
// add and remove polygon points. Shapes live in image pixels inside one SVG
// group that follows the view (one transform per frame); handles are drawn at
// a fixed size on screen. Nothing here writes XML: each finished gesture is
// one call to `actions` (the app turns it into one step of the draft).

import { dragged, drawn, handles, moved, nearestEdge, placed, pointIndex, resized, withoutPoint, withPoint } from './shapes.js';

const SVG = 'http://www.w3.org/2000/svg';
const CLOSE_PX = 12; // a click this near a polygon's first point closes it
const MIN_DRAW_PX = 4; // on screen: a shorter drag is a click, and draws or moves nothing
const STEP = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] };

export class FaceEditor {
  /**
   * viewer: the Viewer; actions: {select(id|null), change(id, region, label),
   * add(region), remove(id), tool(kind|null) (drawing started or stopped)}; words(key): the editor's words.
   */
  constructor(viewer, actions, words) {
    this.viewer = viewer;
    this.actions = actions;
    this.words = words;
    this.spots = [];
    this.selected = null;
    this.handle = null; // the selected handle's name, for the keys
    this.tool = null; // 'circle', 'rect' or 'polygon' while drawing
    this.svg = svg('svg', { class: 'shape-layer' });
    this.shapes = svg('g', { class: 'shapes' }, this.svg);
    this.handleLayer = svg('g', { class: 'handles' }, this.svg);
    // Focusable, so that Enter and Escape reach the keys while drawing.
    this.surface = svg('rect', { class: 'draw-surface', x: 0, y: 0, width: '100%', height: '100%', tabindex: -1 }, this.svg);
    this.surface.style.display = 'none';
    viewer.overlay.appendChild(this.svg);
    this.listen();
    this.unlisten = viewer.on('view', () => this.place());
    this.resizes = new ResizeObserver(() => requestAnimationFrame(() => this.place())); // after the viewer's own resize
    this.resizes.observe(viewer.container);
  }

  destroy() {
    this.unlisten();
    this.resizes.disconnect();
    this.svg.remove();
  }

  /** Show `spots` (the kiosk model's hotspots of the face open in the viewer), `selected` (an id) picked. */
  show(spots, selected) {
    const focused = this.svg.contains(document.activeElement) ? document.activeElement.dataset.hotspot : null;
    this.spots = spots;
    if (this.selected !== selected) this.handle = null;
    this.selected = selected;
    if (this.drag && !this.drag.drawing && !spots.some((s) => s.id === selected)) this.drag = null; // its hotspot went
    this.shapes.replaceChildren(...spots.map((spot) => this.outline(spot)));
    this.place();
    if (focused && focused === selected) this.shapeOf(selected)?.focus({ preventScroll: true });
  }

  /** Draw a new hotspot of `kind` (null: stop drawing). */
  draw(kind) {
    this.tool = kind;
    this.points = [];
    this.preview?.remove();
    this.preview = null;
    this.surface.style.display = kind ? '' : 'none';
    this.svg.classList.toggle('drawing', Boolean(kind));
    if (kind) this.surface.focus({ preventScroll: true });
    this.actions.tool(kind);
  }

  get face() {
    return this.viewer.face;
  }

  outline(spot, region = spot.region) {
    const attrs = { class: `hotspot-outline ${region.kind}`, 'data-hotspot': spot.id, tabindex: 0, role: 'button',
      'aria-label': spot.label ?? spot.id, 'vector-effect': 'non-scaling-stroke' };
    let e;
    if (region.kind === 'circle') e = svg('circle', { ...attrs, cx: region.x, cy: region.y, r: region.r });
    else if (region.kind === 'rect') e = svg('rect', { ...attrs, x: region.x, y: region.y, width: region.width, height: region.height });
    else e = svg('polygon', { ...attrs, points: region.points.map((p) => p.join(',')).join(' ') });
    e.classList.toggle('selected', spot.id === this.selected);
    e.setAttribute('aria-pressed', String(spot.id === this.selected));
    return e;
  }

  shapeOf(id) {
    return [...this.shapes.children].find((e) => e.dataset.hotspot === id) ?? null;
  }

  spot(id) {
    return this.spots.find((s) => s.id === id);
  }

  /** Follow the view: the shapes' transform, the handles' places. */
  place() {
    const camera = this.viewer.camera;
    if (!camera) return;
    const o = camera.imageToScreen([0, 0]);
    const x = camera.imageToScreen([1, 0]);
    const y = camera.imageToScreen([0, 1]);
    this.shapes.setAttribute('transform', `matrix(${x[0] - o[0]} ${x[1] - o[1]} ${y[0] - o[0]} ${y[1] - o[1]} ${o[0]} ${o[1]})`);
    this.placeHandles();
  }

  placeHandles(region = this.spot(this.selected)?.region) {
    const camera = this.viewer.camera;
    if (!region || !camera || this.tool) return this.handleLayer.replaceChildren();
    this.handleLayer.replaceChildren(...handles(region).map(({ name, at }) => {
      const [cx, cy] = camera.imageToScreen(at);
      const e = svg('circle', { class: 'handle', cx, cy, r: 7, 'data-handle': name });
      e.classList.toggle('selected', name === this.handle);
      return e;
    }));
  }

  // --- the pointer ---

  listen() {
    const on = (name, f) => this.svg.addEventListener(name, f);
    on('pointerdown', (e) => this.down(e));
    on('pointermove', (e) => this.move(e));
    on('pointerup', (e) => this.up(e));
    on('pointercancel', () => this.cancel());
    on('dblclick', (e) => this.doubleClick(e));
    on('keydown', (e) => this.key(e));
  }

  local(e) {
    const r = this.viewer.container.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }

  imagePoint(e) {
    return this.viewer.camera.screenToImage(this.local(e));
  }

  down(e) {
    const target = e.target;
    if (e.button !== 0 || !this.viewer.camera) return;
    const drawing = target === this.surface;
    const handle = target.dataset?.handle;
    const id = target.dataset?.hotspot;
    if (!drawing && !handle && !id) return;
    e.stopPropagation(); // the viewer's own input (the light) does not see it
    e.preventDefault();
    if (drawing) return this.startDrawing(e);
    if (id && id !== this.selected) {
      this.selected = id;
      this.handle = null;
      this.actions.select(id);
    }
    if (handle) this.handle = handle;
    const spot = this.spot(this.selected);
    if (!spot) return;
    this.svg.setPointerCapture(e.pointerId);
    this.drag = { pointer: e.pointerId, handle, from: this.imagePoint(e), screen: this.local(e), region: spot.region, now: spot.region };
    (id ? this.shapeOf(id) : this.shapeOf(this.selected))?.focus({ preventScroll: true });
  }

  move(e) {
    const d = this.drag;
    if (!d || d.pointer !== e.pointerId) return;
    e.stopPropagation();
    const [x, y] = this.local(e);
    // A hand that only meant to select a hotspot trembles: that moves nothing, even zoomed far in.
    d.started ||= Math.hypot(x - d.screen[0], y - d.screen[1]) >= MIN_DRAW_PX;
    if (!d.started) return;
    const at = this.imagePoint(e);
    if (d.drawing) {
      d.now = drawn(this.tool, d.from, at, this.face);
    } else if (d.handle) {
      d.now = dragged(d.region, d.handle, at, this.face);
    } else {
      d.now = moved(d.region, [at[0] - d.from[0], at[1] - d.from[1]], this.face);
    }
    this.showPreview(d);
  }

  up(e) {
    const d = this.drag;
    if (!d || d.pointer !== e.pointerId) return;
    e.stopPropagation();
    this.drag = null;
    if (d.drawing) {
      if (d.started) { // a click is not a drawing
        this.draw(null);
        this.actions.add(d.now);
      } else {
        this.preview?.remove();
      }
    } else if (!same(d.now, d.region)) {
      this.actions.change(this.selected, d.now, d.handle ? this.words('resize') : this.words('move'));
    }
  }

  cancel() {
    if (!this.drag) return;
    this.drag = null;
    this.show(this.spots, this.selected);
  }

  /** The shape being dragged or drawn, as it would be. */
  showPreview(d) {
    const spot = d.drawing ? { id: '', label: '' } : this.spot(this.selected);
    const next = this.outline(spot, d.now);
    next.classList.add('preview');
    if (d.drawing) {
      this.preview?.remove();
      this.preview = this.shapes.appendChild(next);
    } else {
      this.shapeOf(this.selected)?.replaceWith(next);
      next.focus({ preventScroll: true });
    }
    this.placeHandles(d.now);
  }

  // --- drawing ---

  startDrawing(e) {
    const at = this.imagePoint(e);
    if (this.tool !== 'polygon') {
      this.svg.setPointerCapture(e.pointerId);
      this.drag = { pointer: e.pointerId, drawing: true, from: at, screen: this.local(e), now: drawn(this.tool, at, at, this.face) };
      return;
    }
    const first = this.points[0];
    const near = first && Math.hypot(...subtract(this.viewer.camera.imageToScreen(first), this.local(e))) < CLOSE_PX;
    if (near) return this.finishPolygon();
    this.points.push(at.map(Math.round));
    this.preview?.remove();
    this.preview = svg('polyline', { class: 'hotspot-outline preview', points: this.points.map((p) => p.join(',')).join(' '),
      'vector-effect': 'non-scaling-stroke' }, this.shapes);
  }

  /** A double click closes the polygon being drawn, adds a point on a polygon's edge, or removes the point clicked. */
  doubleClick(e) {
    const spot = this.spot(this.selected);
    const handle = e.target.dataset?.handle;
    if (this.tool === 'polygon') {
      this.finishPolygon();
    } else if (spot?.region.kind === 'polygon' && handle) {
      const next = withoutPoint(spot.region, pointIndex(handle));
      this.handle = null;
      if (!same(next, spot.region)) this.actions.change(spot.id, next, this.words('removePoint'));
    } else if (spot?.region.kind === 'polygon' && e.target.dataset?.hotspot === spot.id) {
      const at = this.imagePoint(e);
      const edge = nearestEdge(spot.region, at);
      const points = [...spot.region.points];
      points.splice(edge + 1, 0, at.map(Math.round));
      this.handle = `point-${edge + 1}`;
      this.actions.change(spot.id, { ...spot.region, points }, this.words('addPoint'));
    } else {
      return;
    }
    e.stopPropagation();
  }

  finishPolygon() {
    // A double click also added its two clicks' points: the same point twice goes.
    const points = this.points.filter((p, i, all) => i === 0 || p[0] !== all[i - 1][0] || p[1] !== all[i - 1][1]);
    if (points.length < 3) return;
    this.draw(null);
    this.actions.add({ kind: 'polygon', points });
  }

  // --- the keys ---

  key(e) {
    if (this.tool) return this.drawingKey(e);
    const id = e.target.dataset?.hotspot;
    const spot = id && this.spot(id);
    if (!spot) return;
    const region = spot.region;
    const by = e.shiftKey ? 10 : 1;
    const step = STEP[e.key] && this.imageStep(STEP[e.key]);
    let next = null;
    let label = this.words('move');
    if (STEP[e.key] && e.altKey) {
      next = resized(region, (e.key === 'ArrowRight' || e.key === 'ArrowUp' ? 1 : -1) * by, this.face, this.handle);
      label = this.words('resize');
    } else if (STEP[e.key] && this.handle) {
      const at = handles(region).find((h) => h.name === this.handle).at;
      next = dragged(region, this.handle, [at[0] + step[0] * by, at[1] + step[1] * by], this.face);
      label = this.words('resize');
    } else if (STEP[e.key]) {
      next = moved(region, step.map((v) => v * by), this.face);
    } else if (e.key === '.' || e.key === ',') {
      this.cycleHandle(region, e.key === '.' ? 1 : -1);
    } else if (e.key === 'Escape') {
      if (this.handle) this.handle = null;
      else this.actions.select(null);
      this.placeHandles();
    } else if (e.key === 'Insert' || (e.key === 'a' && !e.ctrlKey && !e.metaKey)) {
      if (region.kind !== 'polygon') return;
      const after = this.handle ? pointIndex(this.handle) : region.points.length - 1;
      next = withPoint(region, after);
      this.handle = `point-${after + 1}`;
      label = this.words('addPoint');
    } else if (e.key === 'Delete' || e.key === 'Backspace') {
      if (this.handle) { // a point goes, where one can; never the hotspot under a picked handle
        next = region.kind === 'polygon' ? withoutPoint(region, pointIndex(this.handle)) : region;
        if (next !== region) this.handle = null;
        label = this.words('removePoint');
      } else {
        e.preventDefault();
        e.stopPropagation();
        return this.actions.remove(id);
      }
    } else if (e.key === 'Enter' || e.key === ' ') {
      this.actions.select(id);
    } else {
      return;
    }
    e.preventDefault();
    e.stopPropagation(); // not the viewer's keys (which move the light)
    if (next && !same(next, region)) this.actions.change(id, next, label);
  }

  /** The image axis step nearest the screen direction of an arrow key, whatever the coin's turn. */
  imageStep([sx, sy]) {
    const turn = (this.viewer.camera?.view.rotation ?? 0) * Math.PI / 180;
    const [x, y] = [Math.cos(turn) * sx + Math.sin(turn) * sy, -Math.sin(turn) * sx + Math.cos(turn) * sy];
    return Math.abs(x) >= Math.abs(y) ? [Math.sign(x), 0] : [0, Math.sign(y)];
  }

  cycleHandle(region, step) {
    const names = handles(region).map((h) => h.name);
    const at = this.handle ? names.indexOf(this.handle) : -1;
    this.handle = names[(at + step + names.length + (at < 0 && step < 0 ? 1 : 0)) % names.length];
    this.placeHandles();
  }

  /** While drawing: Enter places a shape at the view's centre (or closes a polygon), Escape stops. */
  drawingKey(e) {
    if (e.key === 'Escape') this.draw(null);
    else if (e.key === 'Enter' && this.tool === 'polygon' && this.points.length >= 3) this.finishPolygon();
    else if (e.key === 'Enter') this.placeAtCentre();
    else return;
    e.preventDefault();
    e.stopPropagation();
  }

  placeAtCentre() {
    const camera = this.viewer.camera;
    const size = Math.min(camera.viewport.width, camera.viewport.height) / camera.scale() / 5;
    const region = placed(this.tool, camera.view.center, size, this.face);
    this.draw(null);
    this.actions.add(region);
  }
}

/** Whether the mouse-side polygon points, a circle's or a rectangle's numbers are the same. */
function same(a, b) {
  return JSON.stringify(a) === JSON.stringify(b);
}

function subtract(a, b) {
  return [a[0] - b[0], a[1] - b[1]];
}

function svg(tag, attributes, parent = null) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, String(v));
  parent?.appendChild(e);
  return e;
}
