"""Mirror spheres in photographs: finding them, their outlines, the lamp's
highlight on them, and the light direction it implies.

A sphere's outline does not change with the light (the ball reflects the
room all over and the lamp in one small spot), so it is measured per
photograph to sub-pixel precision and serves both the lights and the
alignment (``align``).
"""

import math

import cv2
import numpy as np

from .encoding import to_linear
from .errors import InputError

MAX_BLOB = 0.02  # a highlight larger than this share of its sphere's disc is not a point lamp


MEDIAN_OF = 64  # photographs (evenly spaced) that the median photograph is taken over


def find_spheres(photos, work, scale):
    """Mirror spheres as (cx, cy, r) px: circles of the median photograph
    (Hough), wholly in the frame, inside which nearly every photograph shows
    one small highlight that ``highlight`` accepts (a coin's metal shows
    broad or several ones), refined to their outline.

    work: the photographs' sRGB-encoded luminance at ``scale``.
    """
    picked = work[:: max(1, len(work) // MEDIAN_OF)]
    median = np.median(np.stack(picked).astype(np.float32), axis=0)
    h, w = median.shape
    edges = np.clip(cv2.GaussianBlur(median, (0, 0), 1.0) * 255, 0, 255).astype(np.uint8)
    low = max(4, min(h, w) // 50)
    found = cv2.HoughCircles(edges, cv2.HOUGH_GRADIENT, dp=1, minDist=2 * low, param1=60, param2=20,
                             minRadius=low, maxRadius=min(h, w) // 4)
    spheres = []
    for cx, cy, r in ([] if found is None else found[0]):
        inside = r <= cx <= w - 1 - r and r <= cy <= h - 1 - r
        if not inside or any(math.hypot(cx - sx, cy - sy) < r + sr for sx, sy, sr in spheres):
            continue
        if _highlight_share(work, (cx, cy, r)) >= 0.6:
            spheres.append(outline_circle(median, cx, cy, r, 1.0))
    if not spheres:
        raise InputError(photos, "found no mirror sphere; give its circle with --sphere X Y R (px)")
    return [((cx + 0.5) / scale - 0.5, (cy + 0.5) / scale - 0.5, r / scale) for cx, cy, r in spheres]


def _highlight_share(images, circle):
    """Share of the (sRGB-encoded) images in which the circle holds one highlight."""
    found = 0
    for image in images:
        patch, x0, y0 = patch_around(image, circle, 1.0)
        found += highlight(to_linear(patch, "srgb"), _shifted(circle, x0, y0))[0] is not None
    return found / len(images)


def patch_around(image, circle, reach):
    """(patch, x0, y0): the part of ``image`` within ``reach`` radii of the
    circle's centre (clipped to the image), and where it starts."""
    cx, cy, r = circle
    x0, y0 = int(max(0, cx - reach * r)), int(max(0, cy - reach * r))
    return image[y0 : int(cy + reach * r) + 2, x0 : int(cx + reach * r) + 2], x0, y0


def _shifted(circle, x0, y0):
    return circle[0] - x0, circle[1] - y0, circle[2]




def outline_circle(image, cx, cy, r, scale):
    """The disc's circle fitted to its outline, divided by ``scale``: along
    rays from the centre, where the level crosses midway between inside and
    outside (interpolated, so sub-pixel); rays that a highlight or a
    neighbour disturbs are dropped as outliers of a first fit."""
    angles = np.linspace(0, 2 * math.pi, 256, endpoint=False)
    radii = np.linspace(0.7 * r, 1.3 * r, max(16, int(1.2 * r)))
    xs = (cx + np.cos(angles)[:, None] * radii).astype(np.float32)
    ys = (cy + np.sin(angles)[:, None] * radii).astype(np.float32)
    profiles = cv2.remap(image.astype(np.float32), xs, ys, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    inside, outside = np.median(profiles[:, :4]), np.median(profiles[:, -4:])
    if abs(inside - outside) < 1e-3:
        return (cx + 0.5) / scale - 0.5, (cy + 0.5) / scale - 0.5, r / scale
    level = (inside + outside) / 2
    above = (profiles - level) * np.sign(inside - outside) > 0
    points = []
    for k in range(len(angles)):
        crossing = np.flatnonzero(above[k, :-1] & ~above[k, 1:])  # inside -> outside
        if len(crossing):
            j = crossing[-1]
            a, b = profiles[k, j] - level, profiles[k, j + 1] - level
            t = radii[j] + (radii[j + 1] - radii[j]) * a / (a - b)
            points.append((xs[k, 0] + (t - radii[0]) * math.cos(angles[k]), ys[k, 0] + (t - radii[0]) * math.sin(angles[k])))
    if len(points) < 16:
        return (cx + 0.5) / scale - 0.5, (cy + 0.5) / scale - 0.5, r / scale
    points = np.array(points, np.float64)
    x, y, radius = _circle_fit(points)
    residual = np.abs(np.hypot(points[:, 0] - x, points[:, 1] - y) - radius)
    x, y, radius = _circle_fit(points[residual <= max(3 * np.median(residual), 0.05)])
    return float((x + 0.5) / scale - 0.5), float((y + 0.5) / scale - 0.5), float(radius / scale)


def _circle_fit(points):
    """(cx, cy, r) of the least-squares circle through (K, 2) points (Kasa's linear fit)."""
    x, y = points[:, 0], points[:, 1]
    a = np.stack([x, y, np.ones_like(x)], axis=1)
    (d, e, f), *_ = np.linalg.lstsq(a, x * x + y * y, rcond=None)
    cx, cy = d / 2, e / 2
    return cx, cy, math.sqrt(max(f + cx * cx + cy * cy, 0.0))


def sphere_in(image, circle):
    """A sphere's circle (cx, cy, r) refined on one image (sRGB-encoded
    luminance) from its approximate place ``circle``."""
    cx, cy, r = circle
    patch, x0, y0 = patch_around(image, circle, 1.6)
    px, py, pr = outline_circle(patch, cx - x0, cy - y0, r, 1.0)
    if abs(pr - r) > 0.1 * r or np.hypot(px + x0 - cx, py + y0 - cy) > 0.2 * r:
        return circle  # not a clean disc here: keep the common one
    return px + x0, py + y0, pr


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
