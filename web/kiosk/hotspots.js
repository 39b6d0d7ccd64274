// Hotspot geometry: where a hotspot's button goes on screen for a view.

export const MIN_TOUCH_PX = 44; // the smallest target a finger can hit reliably

/** Centre [x, y] and size [w, h] of a region in image pixels. */
export function regionBox(region) {
  if (region.kind === 'circle') return { center: [region.x, region.y], size: [2 * region.r, 2 * region.r] };
  if (region.kind === 'rect') {
    return { center: [region.x + region.width / 2, region.y + region.height / 2], size: [region.width, region.height] };
  }
  const xs = region.points.map((p) => p[0]);
  const ys = region.points.map((p) => p[1]);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  return { center: [(x0 + x1) / 2, (y0 + y1) / 2], size: [x1 - x0, y1 - y0] };
}

/**
 * {left, top, width, height, rotation} in CSS pixels of a hotspot's button:
 * the region's box on screen (turned with the view), never smaller than a
 * finger. `camera` maps image to screen pixels (viewer.camera).
 */
export function placement(region, camera) {
  const { center, size } = regionBox(region);
  const [x, y] = camera.imageToScreen(center);
  const scale = camera.scale();
  const width = Math.max(MIN_TOUCH_PX, size[0] * scale);
  const height = Math.max(MIN_TOUCH_PX, size[1] * scale);
  return { left: x - width / 2, top: y - height / 2, width, height, rotation: camera.view.rotation };
}
