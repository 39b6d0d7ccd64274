"""8-bit quantisation of coefficient planes: a scale and bias per plane.

``value = byte / 255 * scale + bias``. The range of each plane is chosen to
minimise the measured mean squared error on a sample of the plane's values:
the full min/max range never clips but wastes steps on rare outliers; a
clipped percentile range has finer steps but clips the tails. Each plane
gets whichever candidate measures best.
"""

import numpy as np

from ..core.lights import light_directions

# Candidate ranges as (low, high) percentiles; (0, 100) is min/max.
CANDIDATES = ((0.0, 100.0), (0.01, 99.99), (0.1, 99.9), (0.5, 99.5), (1.0, 99.0))


def choose_ranges(samples):
    """Scale, bias and expected RMS error for each plane.

    samples: (S, P) float values of the planes (a subsample is enough).
    Returns three (P,) float64 arrays.
    """
    samples = np.asarray(samples, np.float32)
    bounds = np.percentile(samples, [p for pair in CANDIDATES for p in pair], axis=0).reshape(-1, 2, samples.shape[1])
    errors = []
    for lo, hi in bounds:
        back = dequantise(quantise(samples, hi - lo, lo), hi - lo, lo)
        errors.append(np.sqrt(np.mean((back - samples) ** 2, axis=0)))
    errors = np.array(errors)  # (candidates, P)
    # The first candidate (min/max) wins ties: argmin takes the first minimum.
    best = np.argmin(errors - 1e-12 * (np.arange(len(CANDIDATES)) == 0)[:, None], axis=0)
    planes = np.arange(samples.shape[1])
    lo, hi = bounds[best, 0, planes], bounds[best, 1, planes]
    return (hi - lo).astype(np.float64), lo.astype(np.float64), errors[best, planes].astype(np.float64)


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


# An image that moves no relit value by half an 8-bit step carries nothing:
# it is left out of the face and its planes become constants.
IDLE_STEPS = 0.5


def image_steps(basis, scale, theta_max, lights=None):
    """(images,) the most each stored relight image can move a relit value,
    in 8-bit output steps, over ``lights`` (N, 3; default a dome of 200 down
    to 5 degrees): its planes' ranges times the largest weight the basis
    gives them."""
    if lights is None:
        lights = light_directions(200, "dome", min_elevation=5)
    weights = np.abs(basis.plane_weights(lights, theta_max)).max(axis=(0, 1))  # (planes,)
    if basis.colorspace == "lrgb":
        weights[:3] = 1  # the colour scales every value
    return (weights * np.asarray(scale) * 255).reshape(-1, 3).max(axis=1)
