"""Derived maps: surface normals and albedo by robust photometric stereo.

Lambertian photometric stereo on the same stack, linearised, per pixel, after trimming
the darkest and brightest samples: cast shadows and specular highlights are
the samples that break the Lambertian model, and they are at the two ends.
"""

import cv2
import numpy as np

from ..core.encoding import from_linear, to_linear
from ..core.scratch import Scratch
from .ranks import rank_values
from .solve import LUMA, colour_ratio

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


def luminance_bytes(band, peak, scratch=None):
    """(N, h, W) uint8 luminance of a band in its native type, and the value
    of one step (luminance = byte * step).

    From an 8-bit band the bytes come in one OpenCV pass (its RGB-to-grey
    weights are LUMA); other bands are scaled so that their brightest sample
    (HDR ones included) is 255.
    """
    n, h, w, c = band.shape
    if band.dtype == np.uint8:
        if c == 1:
            return band[..., 0], 1.0 / 255
        out = (scratch or Scratch()).get("luma", (n, h, w), np.uint8)
        for image, grey in zip(band, out):  # image by image: a band of some rows of a larger one is not one block
            cv2.cvtColor(image, cv2.COLOR_RGB2GRAY, dst=grey)
        return out, 1.0 / 255
    samples = band.astype(np.float32)
    y = samples[..., 0] if c == 1 else samples @ LUMA
    step = max(float(y.max()) if y.size else 0.0, 1e-12) / 255
    return cv2.convertScaleAbs(y.reshape(n, -1), alpha=1.0 / step).reshape(n, h, w), step / peak


def band_surface(band, peak, encoding, lights, scratch=None):
    """Normals (h, W, 3) and linear luminance albedo (h, W) of a band in its
    native type (``peak`` its full scale, ``encoding`` how it encodes light)."""
    y8, step = luminance_bytes(band, peak, scratch)
    return surface(y8, light_table(step, encoding), lights, scratch)


def light_table(step, encoding):
    """(256,) float32: the linear luminance of each byte value of ``luminance_bytes``."""
    return to_linear(np.arange(256, dtype=np.float32) * np.float32(step), encoding)


def surface(y8, table, lights, scratch=None):
    """Normals and linear luminance albedo of one band.

    y8: (N, h, W) uint8 luminance; table: (256,) float32, the linear
    luminance of each byte (``light_table``: byte 0 is 0); lights: (N, 3) unit vectors.
    Returns normals (h, W, 3) unit vectors ((0, 0, 1) where undetermined)
    and the luminance albedo (h, W), both float32. Works per pixel on its
    N samples; ranking is the same before and after linearising.
    """
    scratch = scratch or Scratch()
    n, h, w = y8.shape
    samples = y8.reshape(n, h * w)  # (N, P): the band's own layout, one row per light
    keep, kept = _kept(samples, scratch)
    values = cv2.LUT(kept, table, dst=scratch.get("values", samples.shape, np.float32))
    lights = lights.astype(np.float32)
    pairs = np.stack([lights[:, i] * lights[:, j] for i, j in _PAIRS])  # (6, N)
    g = _solve_sym3(pairs @ keep, lights.T @ values)  # the 3x3 normal equations per pixel
    length = np.sqrt(np.einsum("ip,ip->p", g, g))
    unit = np.where(length > 1e-6, g / np.maximum(length, 1e-12), np.float32([[0], [0], [1]]))
    return unit.T.reshape(h, w, 3).astype(np.float32), length.reshape(h, w).astype(np.float32)


def colour_albedo(albedo_y, mean, encoding):
    """(h, W, 3) albedo in the stack's encoding: the linear luminance albedo
    times the pixel's colour, the ratio of its (linearised) mean colour over
    the lights to its mean luminance."""
    colour = colour_ratio(to_linear(mean, encoding), fallback=0.0)
    return from_linear(colour * albedo_y[..., None], encoding)


_PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def _kept(samples, scratch):
    """The samples left after trimming both ends of each pixel's: an (N, P)
    float32 mask, and the (N, P) uint8 samples with the trimmed ones 0.

    samples: (N, P) uint8. The two cut values come from ``rank_values`` (ties
    with a cut are kept together). Byte 0 is 0 in linear light in every
    encoding, so the kept bytes go through the lookup already masked: a byte
    product costs a third of masking the linear floats.
    """
    n = samples.shape[0]
    keep = scratch.get("keep", samples.shape, np.float32)
    dark, bright = trim_counts(n)
    if dark == 0 and bright == 0:
        keep.fill(1)
        return keep, samples
    low, high = rank_values(samples, (dark, n - 1 - bright), scratch)
    # One wrapping subtraction: bytes below `low` wrap past `high - low`.
    shifted = np.subtract(samples, low, out=scratch.get("shifted", samples.shape, np.uint8))
    inside = np.less_equal(shifted, high - low, out=scratch.get("inside", samples.shape, bool)).view(np.uint8)
    np.copyto(keep, inside)  # from bytes: numpy casts bool to float about 7x slower
    return keep, np.multiply(samples, inside, out=shifted)


def _solve_sym3(a, b):
    """Solve symmetric 3x3 systems given as (6, P) upper triangles; (3, P)."""
    xx, xy, xz, yy, yz, zz = a
    c00 = yy * zz - yz * yz
    c01 = xz * yz - xy * zz
    c02 = xy * yz - xz * yy
    c11 = xx * zz - xz * xz
    c12 = xy * xz - xx * yz
    c22 = xx * yy - xy * xy
    det = xx * c00 + xy * c01 + xz * c02
    ok = np.abs(det) > 1e-9
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    bx, by, bz = b
    return np.stack([
        (c00 * bx + c01 * by + c02 * bz) * inv,
        (c01 * bx + c11 * by + c12 * bz) * inv,
        (c02 * bx + c12 * by + c22 * bz) * inv,
    ])

