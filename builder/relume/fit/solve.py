"""Per-pixel least squares: one regularised pseudo-inverse applied to every pixel.

The lights are the same for every pixel, so the solve is done once, on the
(N, K) matrix of basis weights, through its SVD; fitting a band of the stack
is then one matrix product. When the light set is ill-conditioned for the
basis (or there are fewer lights than terms) the solve is Tikhonov
regularised so that no coefficient blows up, and the caller is told why.
"""

from dataclasses import dataclass, field

import cv2
import numpy as np

# Above this condition number the pseudo-inverse amplifies 8-bit noise by
# more than the coefficients' own range: regularise down to it.
CONDITION_LIMIT = 1e3

# Luma as JPEG and OpenCV weigh it (BT.601), so that 8-bit bands take OpenCV's fast path.
LUMA = np.array([0.299, 0.587, 0.114], np.float32)


@dataclass
class Solver:
    """The solve for one light set and basis.

    matrix: (K, N) float32, coefficients = matrix @ samples.
    condition: condition number of the (N, K) weight matrix (inf if rank-deficient).
    regularisation: Tikhonov lambda (0 when none was needed).
    warnings: what the user must hear about this light set.
    """

    matrix: np.ndarray
    condition: float
    regularisation: float
    warnings: list = field(default_factory=list)


def solver(weights, name="basis"):
    """The regularised pseudo-inverse of (N, K) basis ``weights``."""
    weights = np.asarray(weights, np.float64)
    n, k = weights.shape
    u, s, vt = np.linalg.svd(weights, full_matrices=False)
    smax = s[0] if s.size else 0.0
    smin = s[-1] if n >= k else 0.0
    condition = float(smax / smin) if smin > 0 else float("inf")
    lam, notes = 0.0, []
    if n < k or condition > CONDITION_LIMIT:
        lam = smax / CONDITION_LIMIT
        why = f"{n} lights for {k} terms" if n < k else f"condition number {condition:.3g}"
        notes.append(f"light set is ill-conditioned for {name} ({why}); regularised (Tikhonov, lambda={lam:.3g})")
    filt = s / (s * s + lam * lam) if lam else 1.0 / s
    matrix = (vt.T * filt) @ u.T
    return Solver(matrix.astype(np.float32), condition, lam, notes)


# Pixels fitted per step: their float copy stays in cache between the
# conversion and the matrix product (twice as fast as converting a band).
CHUNK = 4096


def fit_band(band, peak, basis, solve, out=None):
    """Coefficient planes of one band, in the basis' storage order.

    band: (N, h, W, C) samples in their native type, ``peak`` their full
    scale (255 for bytes, 1 for float). Returns planes (h, W, 3 * images)
    float32, written into ``out`` when given (an (h, W, >= 3 * images) array;
    extra planes are left alone), and the mean colour over the lights
    (h, W, 3) on a 0-1 scale. For 'rgb', plane 3j + c is colour c of stored
    term j; for 'lrgb', planes 0-2 are the pixel's colour and 3 + j the stored
    luminance term j. Computed in the solve matrix's precision.
    """
    n, h, w, c = band.shape
    planes = 3 * basis.images
    if out is None:
        out = np.empty((h, w, planes), np.float32)
    dtype = solve.matrix.dtype
    matrix = np.vstack([solve.matrix[list(basis.storage)], np.full((1, n), 1.0 / n, dtype)]) / dtype.type(peak)
    pixels, rows = band.reshape(n, h * w, c), out.reshape(h * w, -1)
    mean = np.empty((h * w, 3), np.float32)
    buffer = np.empty((n, min(CHUNK, h * w), c), dtype)
    fit = _fit_luminance if basis.colorspace == "lrgb" else _fit_rgb
    for p0 in range(0, h * w, CHUNK):
        p1 = min(h * w, p0 + CHUNK)
        samples = buffer[:, : p1 - p0]
        np.copyto(samples, pixels[:, p0:p1])
        fit(samples, matrix, rows[p0:p1, :planes], mean[p0:p1])
    if basis.colorspace == "lrgb":
        out[..., :3] = colour_ratio(mean.reshape(h, w, 3), fallback=1.0)
    return out[..., :planes], mean.reshape(h, w, 3)


def _fit_rgb(samples, matrix, rows, mean):
    """Each colour channel (grey broadcasts to RGB) of (N, m, C) samples."""
    n, m, c = samples.shape
    k = matrix.shape[0] - 1
    product = matrix @ samples.reshape(n, m * c)  # (K + 1, m * C)
    terms = product[:-1].reshape(k, m, c)
    # OpenCV transposes the (K, m) grid of colour triples 5x faster than numpy's strided copy
    if c == 3 and terms.dtype == rows.dtype:
        cv2.transpose(terms, dst=rows.reshape(m, k, 3))
    else:
        np.copyto(rows.reshape(m, k, 3), terms.transpose(1, 0, 2))
    mean[...] = product[-1].reshape(m, c)


def _fit_luminance(samples, matrix, rows, mean):
    """The luminance of (N, m, C) samples; rows 0-2 (colour) are left to the caller."""
    n, m, c = samples.shape
    mean[...] = (matrix[-1] @ samples.reshape(n, m * c)).reshape(m, c)
    y = samples[..., 0] if c == 1 else samples @ LUMA.astype(samples.dtype)
    rows[:, 3:] = (matrix[:-1] @ y).T


def colour_ratio(mean, fallback):
    """Per-pixel colour k with I_c = k_c Y: the ratio of mean colour (..., 3)
    to its luminance (exact when the light changes brightness, not hue);
    ``fallback`` where the pixel is black."""
    y = mean @ LUMA
    return np.where(y[..., None] > 1e-6, mean / np.maximum(y, 1e-6)[..., None], fallback).astype(np.float32)
