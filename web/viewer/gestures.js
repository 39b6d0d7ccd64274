// Gesture maths: pure functions from pointer positions to camera changes.

/**
 * The similarity that takes two fingers from (p1, p2) to (q1, q2): the point
 * between them moves from `from` to `to`, distances scale by `scale`, and the
 * line between them turns by `degrees` (clockwise on screen, y down).
 */
export function twoFingers(p1, p2, q1, q2) {
  const before = [p2[0] - p1[0], p2[1] - p1[1]];
  const after = [q2[0] - q1[0], q2[1] - q1[1]];
  const d0 = Math.hypot(...before);
  const d1 = Math.hypot(...after);
  let degrees = ((Math.atan2(after[1], after[0]) - Math.atan2(before[1], before[0])) * 180) / Math.PI;
  if (degrees > 180) degrees -= 360;
  if (degrees < -180) degrees += 360;
  return {
    from: midpoint(p1, p2),
    to: midpoint(q1, q2),
    scale: d0 > 0 && d1 > 0 ? d1 / d0 : 1,
    degrees: d0 > 0 && d1 > 0 ? degrees : 0,
  };
}

export function midpoint(a, b) {
  return [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
}

/**
 * Where a point of the screen puts the light: (dx, dy) on the unit disc
 * inscribed in the rectangle (y up), before the view's rotation is undone.
 */
export function discPoint([u, v], width, height) {
  const radius = Math.min(width, height) / 2;
  return [(u - width / 2) / radius, -(v - height / 2) / radius];
}

/** Whether two taps (time ms, position px) make a double tap. */
export function isDoubleTap(first, second, maxMs = 300, maxPx = 24) {
  return (
    first != null &&
    second.time - first.time <= maxMs &&
    Math.hypot(second.at[0] - first.at[0], second.at[1] - first.at[1]) <= maxPx
  );
}
