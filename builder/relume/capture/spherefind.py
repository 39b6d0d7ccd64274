"""Finding the mirror spheres of a session.

A sphere shows one small highlight in nearly every photograph, and as the
lamp moves the highlight moves over the sphere's disc: their cloud over the
session says where a sphere is, whatever its body looks like (a chrome
ball's bright disc, or a black ball's faint dark one on black velvet, which
a search for circles misses). The disc is then found around the cloud in
the session's body image (each pixel's level in the brightest tenth of the
photographs: no highlight, which visits a pixel once, and no shadow, which
the lamp casts on the far side): the outermost circle about the cloud along
which the level steps, kept where nearly every photograph shows one
highlight that ``spheres.highlight`` accepts inside it.

Coordinates are those of the images given (the working scale); units px.
"""

import math

import cv2
import numpy as np

from ..core.errors import InputError
from .spheres import circle_fit, highlight_share

BODY_OF = 32  # photographs (evenly spaced) the body image is taken over
SHARE = 0.6  # a sphere shows a highlight in at least this share of the photographs
SPOT_CONTRAST = 0.25  # a highlight stands this much (sRGB) above what surrounds it ...
SPOT_REACH = 0.035  # ... and its radius at most this share of the frame's shorter side (a highlight
# fills at most 2 % of its disc, 0.14 of its radius, and a sphere's radius is at most a quarter of the side)
RAYS = 256


def find_spheres(photos, work):
    """Mirror spheres as (cx, cy, r) px in the images ``work`` (sRGB-encoded
    luminance), the most compact cloud of highlights first; InputError
    naming the folder ``photos`` where there is none."""
    body, median = body_images(work)
    spots, owners = highlight_spots(work, median)
    h, w = body.shape
    spheres = []
    while len(spots):
        cloud = densest_cloud(spots, owners, len(work))
        if cloud is None:
            break
        circle = disc_around(body, cloud)
        if circle is not None and _fits(circle, spheres, w, h) and highlight_share(work, circle) >= SHARE:
            spheres.append(circle)
        cx, cy = cloud.mean(axis=0) if circle is None else circle[:2]
        reach = np.hypot(*(cloud - (cx, cy)).T).max() + 2 if circle is None else circle[2]
        outside = np.hypot(spots[:, 0] - cx, spots[:, 1] - cy) > reach
        spots, owners = spots[outside], owners[outside]
    if not spheres:
        raise InputError(photos, "found no mirror sphere; give its circle with --sphere X Y R (px)")
    return spheres


def _fits(circle, spheres, w, h):
    """Whether the circle lies wholly in the frame, clear of the spheres found."""
    cx, cy, r = circle
    inside = r <= cx <= w - 1 - r and r <= cy <= h - 1 - r
    return inside and all(math.hypot(cx - sx, cy - sy) >= r + sr for sx, sy, sr in spheres)


def body_images(work):
    """((H, W), (H, W)) float32: each pixel's level in the brightest tenth (at
    least the second brightest) of up to ``BODY_OF`` photographs, and its median."""
    picked = np.stack([work[i] for i in np.unique(np.linspace(0, len(work) - 1, BODY_OF).round().astype(int))])
    picked = picked.astype(np.float32)
    bright, middle = len(picked) - max(2, round(0.1 * len(picked))), (len(picked) - 1) // 2
    ranked = np.partition(picked, sorted({middle, bright}), axis=0)
    return ranked[bright], ranked[middle]


def highlight_spots(work, median):
    """((K, 2) px, (K,) photograph index): the small blobs in each photograph
    that stand ``SPOT_CONTRAST`` above their surround and above the median
    photograph (a highlight passes; a lamp or a glint seen in most
    photographs does not)."""
    h, w = median.shape
    largest = math.pi * (SPOT_REACH * min(h, w)) ** 2
    spots, owners = [], []
    for index, image in enumerate(work):
        image = image.astype(np.float32)
        level = max(SPOT_CONTRAST, 0.5 * float(image.max()))
        count, labels, stats, centres = cv2.connectedComponentsWithStats((image >= level).astype(np.uint8))
        for k in np.flatnonzero((stats[:, cv2.CC_STAT_AREA] <= largest) & (np.arange(count) > 0)):
            x, y, bw, bh = stats[k, :4]
            m = max(3, bw, bh)
            around = image[max(0, y - m) : y + bh + m, max(0, x - m) : x + bw + m]
            peak = float(image[y : y + bh, x : x + bw].max())
            cx, cy = centres[k]
            if peak - np.median(around) >= SPOT_CONTRAST and peak - median[int(cy), int(cx)] >= SPOT_CONTRAST:
                spots.append(centres[k])
                owners.append(index)
    return np.array(spots, np.float64).reshape(-1, 2), np.array(owners, int)


def densest_cloud(spots, owners, photographs):
    """(M, 2): the highlights of one sphere, at most one per photograph: those
    around the spot that the most compact set of ``SHARE`` of the
    photographs' spots surrounds; None where no spot has that many around."""
    need = math.ceil(SHARE * photographs) - 1  # photographs other than the spot's own
    if need < 1 or len(np.unique(owners)) <= need:
        return None
    apart = np.hypot(*(spots[:, None, :] - spots[None, :, :]).transpose(2, 0, 1))
    nearest = np.full((len(spots), photographs), np.inf)
    for index in np.unique(owners):
        nearest[:, index] = apart[:, owners == index].min(axis=1)
    nearest[np.arange(len(spots)), owners] = np.inf
    reach = np.partition(nearest, need - 1, axis=1)[:, need - 1]
    seed = int(np.argmin(reach))
    if not np.isfinite(reach[seed]):
        return None
    near = nearest[seed] <= 3 * reach[seed] + 2
    near[owners[seed]] = True
    picks = [seed]
    for index in np.flatnonzero(near):
        if index != owners[seed]:
            mine = np.flatnonzero(owners == index)
            picks.append(mine[np.argmin(apart[seed, mine])])
    return spots[picks]


def disc_around(body, cloud):
    """(cx, cy, r) of the disc about a cloud of highlights: along rays from
    the cloud's centre, the outermost radius at which the body image steps
    the same way on most rays (the rim: a ball's horizon ring and the coin
    lie inside it or on few rays), then each ray's step there, fitted with a
    circle, twice more from that circle's centre; None where no such circle
    holds the cloud."""
    centre = cloud.mean(axis=0)
    spread = max(float(np.hypot(*(cloud - centre).T).max()), 2.0)
    lo, hi = spread + 1, max(5 * spread + 8, 0.25 * min(body.shape))  # few photographs: a small cloud
    circle = None
    for _ in range(3):
        radii = np.arange(lo, hi, 0.5)
        xs = (centre[0] + np.cos(_ANGLES)[:, None] * radii).astype(np.float32)
        ys = (centre[1] + np.sin(_ANGLES)[:, None] * radii).astype(np.float32)
        slope = np.gradient(cv2.remap(body, xs, ys, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE), axis=1)
        # each ray votes alike: a bright target's edge on a few rays does not outweigh the rim on all
        rim = _outermost_step((slope / np.maximum(np.abs(slope).max(axis=1, keepdims=True), 1e-9)).mean(axis=0))
        if rim is None:
            return None
        sign = np.sign(slope[:, rim].mean())
        points = _steps_near(slope * sign, radii, rim, xs, ys)
        if len(points) < RAYS // 4:
            return None
        circle = _robust_circle(points)
        centre, r = np.array(circle[:2]), circle[2]
        lo, hi = 0.8 * r, 1.25 * r
    held = np.hypot(*(cloud - circle[:2]).T).max() < circle[2]
    return tuple(float(v) for v in circle) if held else None


_ANGLES = np.linspace(0, 2 * math.pi, RAYS, endpoint=False)


def _outermost_step(mean_slope):
    """Index of the outermost peak of |mean slope| at least half the highest, or None."""
    strength = np.abs(mean_slope)
    if strength.max() <= 0:
        return None
    peaks = np.flatnonzero((strength[1:-1] >= strength[:-2]) & (strength[1:-1] >= strength[2:])
                           & (strength[1:-1] >= 0.5 * strength.max())) + 1
    return int(peaks[-1]) if len(peaks) else None


def _steps_near(slope, radii, rim, xs, ys):
    """(K, 2) px: on each ray, where the slope peaks within a sixth of the rim's radius of it."""
    reach = max(4, int(radii[rim] * 0.15 / 0.5))
    lo, hi = max(1, rim - reach), min(len(radii) - 1, rim + reach + 1)
    j = lo + np.argmax(slope[:, lo:hi], axis=1)
    rows = np.flatnonzero((j > lo) & (j < hi - 1) & (slope[np.arange(len(j)), j] > 0))
    j = j[rows]
    a, b, c = slope[rows, j - 1], slope[rows, j], slope[rows, j + 1]
    curve = a - 2 * b + c
    t = np.where(curve < 0, 0.5 * (a - c) / np.where(curve < 0, curve, -1), 0)
    x = xs[rows, j] + t * (xs[rows, j + 1] - xs[rows, j])
    y = ys[rows, j] + t * (ys[rows, j + 1] - ys[rows, j])
    return np.stack([x, y], axis=1)


def _robust_circle(points):
    """(cx, cy, r) fitted to (K, 2) points, those off by more than three robust deviations dropped."""
    keep = np.ones(len(points), bool)
    for _ in range(3):
        cx, cy, r = circle_fit(points[keep])
        off = np.abs(np.hypot(points[:, 0] - cx, points[:, 1] - cy) - r)
        keep = off <= max(3 * 1.4826 * np.median(off[keep]), 0.1)
    return circle_fit(points[keep])
