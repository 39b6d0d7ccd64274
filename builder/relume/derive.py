"""Derived maps: surface normals and albedo by robust photometric stereo.

Lambertian photometric stereo on the same stack, per pixel, after trimming
the darkest and brightest samples: cast shadows and specular highlights are
the samples that break the Lambertian model, and they are at the two ends.
"""

import cv2
import numpy as np

from .encoding import from_linear, to_linear
from .fit import LUMA

DARK_FRACTION = 0.20   # share of each pixel's samples dropped as shadow
BRIGHT_FRACTION = 0.30  # share dropped as highlight (metal lobes are broad)
MIN_SAMPLES = 3


def trim_counts(n):
    """How many samples to drop at the dark and bright ends for n lights."""
    dark, bright = int(n * DARK_FRACTION), int(n * BRIGHT_FRACTION)
    while n - dark - bright < MIN_SAMPLES and dark + bright > 0:
        if dark >= bright:
            dark -= 1
        else:
            bright -= 1
    return dark, bright


def luminance_bytes(band, peak):
    """(N, h, W) uint8 luminance of a band in its native type, and the value
    of one step (luminance = byte * step).

    From an 8-bit band the bytes come in one OpenCV pass; other bands are
    scaled so that their brightest sample (HDR ones included) is 255.
    """
    n, h, w, c = band.shape
    if band.dtype == np.uint8:
        if c == 1:
            return band[..., 0], 1.0 / 255
        y8 = cv2.transform(band.reshape(-1, 1, 3), LUMA[None].astype(np.float64))
        return y8.reshape(n, h, w), 1.0 / 255
    samples = band.astype(np.float32)
    y = samples[..., 0] if c == 1 else samples @ LUMA
    step = max(float(y.max()) if y.size else 0.0, 1e-12) / 255
    return cv2.convertScaleAbs(y.reshape(n, -1), alpha=1.0 / step).reshape(n, h, w), step / peak


def light_table(step, encoding):
    """(256,) float32: the linear luminance of each byte value of ``luminance_bytes``."""
    return to_linear(np.arange(256, dtype=np.float32) * np.float32(step), encoding)


def surface(y8, table, lights):
    """Normals and linear luminance albedo of one band.

    y8: (N, h, W) uint8 luminance; table: (256,) the linear luminance of
    each byte (``light_table``); lights: (N, 3) unit vectors. Returns
    normals (h, W, 3) unit vectors ((0, 0, 1) where undetermined) and the
    luminance albedo (h, W), both float32. Works per pixel on the row of its
    N samples; ranking is the same before and after linearising.
    """
    n, h, w = y8.shape
    rows = np.ascontiguousarray(y8.reshape(n, -1).T)  # (P, N)
    keep = _kept(rows)
    lights = lights.astype(np.float32)
    pairs = np.stack([lights[:, i] * lights[:, j] for i, j in _PAIRS], axis=1)  # (N, 6)
    a = keep @ pairs  # (P, 6): the 3x3 normal equations, upper triangle
    b = (table[rows] * keep) @ lights  # (P, 3)
    g = _solve_sym3(a, b)
    length = np.linalg.norm(g, axis=1)
    normal = np.where((length > 1e-6)[:, None], g / np.maximum(length, 1e-12)[:, None], np.float32([0, 0, 1]))
    return normal.reshape(h, w, 3).astype(np.float32), length.reshape(h, w).astype(np.float32)


def colour_albedo(albedo_y, mean, encoding):
    """(h, W, 3) albedo in the stack's encoding: the linear luminance albedo
    times the pixel's colour, the ratio of its (linearised) mean colour over
    the lights to its mean luminance."""
    mean = to_linear(mean, encoding)
    mean_y = mean @ LUMA
    colour = np.where(mean_y[..., None] > 1e-6, mean / np.maximum(mean_y, 1e-6)[..., None], 0.0)
    return from_linear(colour * albedo_y[..., None], encoding)


_PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def _kept(rows):
    """(P, N) float32 mask of each pixel's samples left after trimming both ends.

    rows: (P, N) uint8. Ranks come from sorting each row (ties are kept
    together): numpy radix-sorts bytes several times faster than it selects
    in float.
    """
    p, n = rows.shape
    dark, bright = trim_counts(n)
    if dark == 0 and bright == 0:
        return np.ones(rows.shape, np.float32)
    ranked = np.sort(rows, axis=1, kind="stable")
    low, high = ranked[:, dark : dark + 1], ranked[:, n - 1 - bright : n - bright]
    # One wrapping subtraction: bytes below `low` wrap past `high - low`.
    return ((rows - low) <= (high - low)).astype(np.float32)


def _solve_sym3(a, b):
    """Solve symmetric 3x3 systems given as (P, 6) upper triangles; (P, 3)."""
    xx, xy, xz, yy, yz, zz = a.T
    c00 = yy * zz - yz * yz
    c01 = xz * yz - xy * zz
    c02 = xy * yz - xz * yy
    c11 = xx * zz - xz * xz
    c12 = xy * xz - xx * yz
    c22 = xx * yy - xy * xy
    det = xx * c00 + xy * c01 + xz * c02
    ok = np.abs(det) > 1e-9
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    bx, by, bz = b.T
    return np.stack([
        (c00 * bx + c01 * by + c02 * bz) * inv,
        (c01 * bx + c11 * by + c12 * bz) * inv,
        (c02 * bx + c12 * by + c22 * bz) * inv,
    ], axis=1)

