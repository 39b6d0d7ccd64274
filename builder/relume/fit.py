"""Per-pixel least squares: one regularised pseudo-inverse applied to every pixel.

The lights are the same for every pixel, so the solve is done once, on the
(N, K) matrix of basis weights, through its SVD; fitting a band of the stack
is then one matrix product. When the light set is ill-conditioned for the
basis (or there are fewer lights than terms) the solve is Tikhonov
regularised so that no coefficient blows up, and the caller is told why.
"""

from dataclasses import dataclass, field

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


def luminance(samples):
    """(N, h, W) luminance of (N, h, W, C) samples (grey passes through)."""
    if samples.shape[-1] == 1:
        return samples[..., 0]
    return samples @ LUMA


def unit_float(band, peak, out=None):
    """(N, h, W, C) float32 samples in [0, 1] from a band in its native type.

    ``out``: a float32 array of the band's shape to write into (see Scratch).
    """
    if band.dtype == np.float32 and peak == 1.0:
        return band
    if out is None:
        out = np.empty(band.shape, np.float32)
    return np.multiply(band, np.float32(1.0 / peak), out=out, casting="unsafe")


def fit_band(samples, y, basis, solve, out=None):
    """Coefficient planes of one band, in the basis' storage order.

    samples: (N, h, W, C) float32; y: (N, h, W) their luminance (used by
    'lrgb' only). Returns planes (h, W, 3 * images) float32, written into
    ``out`` when given (an (h, W, >= 3 * images) array; extra planes are left
    alone), and the mean colour over the lights (h, W, 3). For 'rgb', plane
    3j + c is colour c of stored term j; for 'lrgb', planes 0-2 are the
    pixel's colour and 3 + j the stored luminance term j.
    """
    n, h, w, c = samples.shape
    k = basis.terms
    planes = 3 * basis.images
    if out is None:
        out = np.empty((h, w, planes), np.float32)
    flat = samples.reshape(n, -1)
    stored = solve.matrix[list(basis.storage)]
    mean_row = np.full((1, n), 1.0 / n, np.float32)
    if basis.colorspace == "lrgb":
        mean = _rgb((mean_row @ flat).reshape(h, w, c))
        out[..., :3] = colour_ratio(mean, fallback=1.0)
        out[..., 3:planes] = (stored @ y.reshape(n, -1)).T.reshape(h, w, k)
        return out[..., :planes], mean
    product = np.vstack([stored, mean_row]) @ flat  # (K + 1, h * W * C)
    coef = product[:-1].reshape(k, h, w, c).transpose(1, 2, 0, 3)  # a view: (h, W, K, C)
    np.copyto(out[..., :planes].reshape(h, w, k, 3), coef)  # one strided copy; grey broadcasts to RGB
    return out[..., :planes], _rgb(product[-1].reshape(h, w, c))


def _rgb(values):
    return np.repeat(values, 3, axis=-1) if values.shape[-1] == 1 else values


def colour_ratio(mean, fallback):
    """Per-pixel colour k with I_c = k_c Y: the ratio of mean colour (..., 3)
    to its luminance (exact when the light changes brightness, not hue);
    ``fallback`` where the pixel is black."""
    y = mean @ LUMA
    return np.where(y[..., None] > 1e-6, mean / np.maximum(y, 1e-6)[..., None], fallback).astype(np.float32)
