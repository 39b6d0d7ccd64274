"""8-bit quantisation of coefficient planes: a scale and bias per plane.

``value = byte / 255 * scale + bias``. The range of each plane is chosen to
minimise the measured mean squared error on a sample of the plane's values:
the full min/max range never clips but wastes steps on rare outliers; a
clipped percentile range has finer steps but clips the tails. Each plane
gets whichever candidate measures best.
"""

import numpy as np

# Candidate ranges as (low, high) percentiles; (0, 100) is min/max.
CANDIDATES = ((0.0, 100.0), (0.01, 99.99), (0.1, 99.9), (0.5, 99.5), (1.0, 99.0))


def choose_ranges(samples):
    """Scale, bias and expected RMS error for each plane.

    samples: (S, P) float values of the planes (a subsample is enough).
    Returns three (P,) float64 arrays.
    """
    samples = np.asarray(samples, np.float32)
    scale = np.empty(samples.shape[1])
    bias = np.empty(samples.shape[1])
    rms = np.empty(samples.shape[1])
    for p in range(samples.shape[1]):
        scale[p], bias[p], rms[p] = _best_range(samples[:, p])
    return scale, bias, rms


def _best_range(values):
    best = None
    bounds = np.percentile(values, [p for pair in CANDIDATES for p in pair])
    for lo, hi in bounds.reshape(-1, 2):
        scale = hi - lo
        error = np.sqrt(np.mean((dequantise(quantise(values, scale, lo), scale, lo) - values) ** 2))
        if best is None or error < best[2] - 1e-12:
            best = (scale, lo, error)
    return best


def quantise(values, scale, bias):
    """Bytes (uint8, same shape) for values; planes on the last axis."""
    scale = np.asarray(scale, np.float32)
    step = np.float32(255) / np.where(scale > 0, scale, np.float32(1))
    # In place and without rint: after clipping to [0, 255.5) truncation of
    # x + 0.5 rounds half up.
    q = np.multiply(values, step, dtype=np.float32)
    q += np.float32(0.5) - np.asarray(bias, np.float32) * step
    np.clip(q, 0, 255.49, out=q)
    return q.astype(np.uint8)


def dequantise(data, scale, bias):
    """Values (float32) for bytes: byte / 255 * scale + bias."""
    return (np.asarray(data, np.float32) / np.float32(255) * np.asarray(scale, np.float32)
            + np.asarray(bias, np.float32))
