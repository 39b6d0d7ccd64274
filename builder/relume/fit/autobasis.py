"""``--basis auto``: the basis a stack allows, judged at leave-one-out lights.

By default the target is relative: the smallest polynomial basis within
SLACK_DB of the best one, or the data-driven ``rbf`` where even the best
polynomial stays under RBF_BELOW_DB (highlights and shadows it smooths
away). With a target PSNR given, the smallest basis that meets it.

For a linear least-squares fit, leaving light i out changes its prediction by
exactly the residual over (1 - h_i), h the diagonal of the hat matrix
W M (M the regularised pseudo-inverse; exact for Tikhonov too). So one fit
of a sample of pixels gives every light's held-out error without a refit.
The values are as stored (what a screen shows), like the accuracy benchmark.
"""

import math
import os

import numpy as np

from ..core.bases import get_basis
from ..core.imageio import decoded_type
from .mask import auto_mask
from .solve import LUMA, colour_ratio, solver
from .stack import bands

# Fewest stored images (bytes) first. Not hsh4: its planes need lossless
# tiles (README, tile formats), which cost more than they gain.
CANDIDATES = ("hsh1", "lptm", "hsh2", "ptm", "hsh3")
# Building (8-bit planes, tiles) costs at most ~0.1 dB (docs/benchmarks.md): aim a little higher.
BUILD_MARGIN_DB = 0.2
# A smaller basis is as good as the best when this close to it.
SLACK_DB = 0.25
# Measured (relume bench --only bases): rbf beat hsh3 at held-out lights on
# every stack whose best polynomial scored under 30 dB here (SynthRTI
# materials 2, 5, 6 and a shadowed synthetic coin: +1.8 to +8.0 dB) and lost
# to it on every one above 36 but material4 (materials 1, 3, 7, 8).
RBF_BELOW_DB = 33.0
SAMPLE = 2**14  # pixels


def choose_basis(stack, target_db=None, mask=None, candidates=CANDIDATES):
    """(basis name, {candidate: leave-one-out PSNR dB}, sample) for a stack.

    target_db None: the first candidate within SLACK_DB of the best, or
    'rbf' when the best is under RBF_BELOW_DB. Else the first candidate
    whose leave-one-out PSNR on the object reaches target + BUILD_MARGIN_DB,
    or the best one. ``mask``: (H, W) bool, or None for the automatic mask.
    sample: the stack's ``sample_stack`` (samples, stride), for ``pca.data_basis``.
    """
    sample = sample_stack(stack)
    samples, stride = sample
    inside = sample_mask(samples, mask, stride)
    scores = {}
    for name in candidates:
        scores[name] = round(loo_psnr(samples[:, inside], get_basis(name), stack.lights), 2)
        if target_db is not None and scores[name] >= target_db + BUILD_MARGIN_DB:
            return name, scores, sample
    best = max(scores.values())
    if target_db is not None:
        return max(scores, key=scores.get), scores, sample
    if best < RBF_BELOW_DB:
        return "rbf", scores, sample
    return next(n for n in candidates if scores[n] >= best - SLACK_DB), scores, sample


def basis_loo_psnr(samples, stride, basis, lights, mask=None):
    """Leave-one-out PSNR (dB) of one basis on the object, over a stack's sample (``sample_stack``)."""
    return round(loo_psnr(samples[:, sample_mask(samples, mask, stride)], basis, lights), 2)


def sample_stack(stack):
    """(N, h, w, C) float64 samples in [0, 1] on a regular grid of about SAMPLE pixels, and its stride."""
    stride = sample_stride(stack)
    peak = decoded_type(stack.bits)[1]
    # the pass only samples what it decodes: every core decodes, and the bands are not copied
    every = bands(stack, shared=True, decoders=os.cpu_count() or 1)
    rows = [sampled_rows(band, y0, stride, peak) for y0, _, band in every]
    return joined_sample(rows), stride


def sample_stride(stack):
    return max(1, math.ceil(math.sqrt(stack.width * stack.height / SAMPLE)))


def sampled_rows(band, y0, stride, peak):
    """The grid's pixels of one band (rows y0...), on a 0-1 scale: a new array."""
    return band[:, (-y0) % stride :: stride, ::stride] / peak


def joined_sample(rows):
    return np.concatenate(rows, axis=1).astype(np.float64)


def sample_mask(samples, mask, stride):
    """(h, w) bool: which of ``sample_stack``'s pixels lie on the object (``mask``, or the automatic one)."""
    if mask is not None:
        return mask[::stride, ::stride][: samples.shape[1], : samples.shape[2]]
    mean = samples.mean(axis=0)
    return auto_mask(mean[..., 0] if mean.shape[-1] == 1 else mean @ LUMA)


def loo_psnr(samples, basis, lights, held=None):
    """Leave-one-out PSNR (dB, peak 1) of ``basis`` over (N, P, C) samples,
    each light left out in turn (or only those indexed by ``held``)."""
    weights = basis.weights(lights)
    matrix = solver(weights, basis.name).matrix.astype(np.float64)
    leverage = np.einsum("nk,kn->n", weights, matrix)  # the hat matrix' diagonal
    # A light the fit cannot do without (h near 1) is one it cannot predict: keep that visible.
    keep = np.maximum(1.0 - leverage, 1e-3)[:, None]
    n, p, c = samples.shape
    if basis.colorspace == "lrgb":
        y = samples @ LUMA.astype(np.float64) if c == 3 else samples[..., 0]
        residual = (y - weights @ (matrix @ y)) / keep
        colour = colour_ratio(samples.mean(axis=0), fallback=1.0) if c == 3 else np.ones((p, 1))
        predicted = (y - residual)[..., None] * colour[None]
        error = samples - predicted
    else:
        flat = samples.reshape(n, -1)
        # through the coefficients: (N, N) @ samples would be N / K times the work
        error = (flat - weights @ (matrix @ flat)) / keep
    mse = float(np.mean(error[held if held is not None else slice(None)] ** 2))
    return float("inf") if mse == 0 else -10 * math.log10(mse)
