"""Mirror spheres in photographs: the lamp's highlight on them and the light
direction it implies, and the small geometry both need.

Finding the spheres is ``spherefind``'s; following them through a session
(their centres, for the alignment, and their true radius) ``spheretrack``'s.
"""

import math

import cv2
import numpy as np

from ..core.encoding import to_linear

MAX_BLOB = 0.02  # a highlight larger than this share of its sphere's disc is not a point lamp


def highlight_share(images, circle):
    """Share of the (sRGB-encoded) images in which the circle holds one highlight."""
    found = 0
    for image in images:
        patch, x0, y0 = patch_around(image, circle, 1.0)
        found += highlight(to_linear(patch.astype(np.float32), "srgb"), _shifted(circle, x0, y0))[0] is not None
    return found / len(images)


def patch_around(image, circle, reach):
    """(patch, x0, y0): the part of ``image`` within ``reach`` radii of the
    circle's centre (clipped to the image), and where it starts."""
    cx, cy, r = circle
    x0, y0 = int(max(0, cx - reach * r)), int(max(0, cy - reach * r))
    return image[y0 : int(cy + reach * r) + 2, x0 : int(cx + reach * r) + 2], x0, y0


def rescaled(circle, factor):
    """A circle (cx, cy, r) px in an image resized by ``factor`` (pixel centres: x' = (x + 0.5) factor - 0.5)."""
    cx, cy, r = circle
    return (cx + 0.5) * factor - 0.5, (cy + 0.5) * factor - 0.5, r * factor


def _shifted(circle, x0, y0):
    return circle[0] - x0, circle[1] - y0, circle[2]


def circle_fit(points):
    """(cx, cy, r) of the least-squares circle through (K, 2) points (Kasa's linear fit)."""
    x, y = points[:, 0], points[:, 1]
    a = np.stack([x, y, np.ones_like(x)], axis=1)
    (d, e, f), *_ = np.linalg.lstsq(a, x * x + y * y, rcond=None)
    cx, cy = d / 2, e / 2
    return cx, cy, math.sqrt(max(f + cx * cx + cy * cy, 0.0))


def highlight(luminance, circle):
    """((x, y) sub-pixel, confidence) of the lamp's highlight on a sphere, or (None, why)."""
    cx, cy, r = circle
    patch, x0, y0 = patch_around(luminance, circle, 1.0)
    yy, xx = np.mgrid[: patch.shape[0], : patch.shape[1]]
    disc = (xx + x0 - cx) ** 2 + (yy + y0 - cy) ** 2 < (0.97 * r) ** 2
    values = np.where(disc, patch, 0)
    peak, base = float(values.max()), float(np.median(patch[disc]))
    if peak < 3 * base + 0.02:
        return None, "no highlight on the sphere (in shadow?)"
    threshold = base + 0.5 * (peak - base)
    count, labels, stats, _ = cv2.connectedComponentsWithStats((values > threshold).astype(np.uint8))
    main = labels[np.unravel_index(np.argmax(values), values.shape)]
    if stats[main, cv2.CC_STAT_AREA] > MAX_BLOB * disc.sum():
        return None, f"highlight is a blob of {stats[main, cv2.CC_STAT_AREA]} px (saturated, or not a point lamp)"
    others = [values[labels == k].max() for k in range(1, count) if k != main]
    second = max(others, default=base)
    confidence = float(np.clip(1 - (second - base) / (peak - base), 0, 1))
    if confidence < 0.3:
        return None, "two highlights of similar brightness on the sphere"
    weights = np.where(labels == main, values - threshold, 0)
    total = weights.sum()
    return ((float((weights * xx).sum() / total + x0), float((weights * yy).sum() / total + y0)), confidence)


def light_from_highlight(point, circle, focal=None, centre=None):
    """Unit light direction (x right, y up, z to the camera) from a highlight
    at ``point`` on sphere ``circle``: the view ray reflected about the
    sphere's normal there. The view is orthographic, or with ``focal`` (px)
    the ray from the sphere to a camera over ``centre`` (the principal point)."""
    cx, cy, r = circle
    nx, ny = (point[0] - cx) / r, -(point[1] - cy) / r
    n = np.array([nx, ny, math.sqrt(max(0.0, 1 - nx * nx - ny * ny))])
    n /= np.linalg.norm(n)
    view = np.array([0.0, 0.0, 1.0])
    if focal:
        view = np.array([centre[0] - cx, -(centre[1] - cy), focal])
        view /= np.linalg.norm(view)
    light = 2 * (n @ view) * n - view
    return light / np.linalg.norm(light)


def diffuse_slope(luminance, circle, light):
    """Slope of the sphere's luminance against n.l (the lamp's diffuse light
    on the ball; the intercept takes what the ball reflects of the room),
    away from the highlight."""
    patch, x0, y0 = patch_around(luminance, circle, 1.0)
    cx, cy, r = _shifted(circle, x0, y0)
    yy, xx = np.mgrid[: patch.shape[0], : patch.shape[1]]
    nx, ny = (xx - cx) / r, -(yy - cy) / r
    inside = nx * nx + ny * ny < 0.9**2
    nz = np.sqrt(np.clip(1 - nx * nx - ny * ny, 0, 1))
    shade = np.clip(nx * light[0] + ny * light[1] + nz * light[2], 0, None)[inside]
    values = patch[inside]
    keep = values < np.percentile(values, 98)  # not the highlight
    slope, _ = np.polyfit(shade[keep], values[keep], 1)
    return max(float(slope), 1e-9)
