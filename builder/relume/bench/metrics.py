"""The error measures of ``relume bench``: PSNR, SSIM, the angle between normals, rank correlation."""

import math
import statistics

import numpy as np


def psnr(a, b, mask=None):
    """PSNR in dB (peak 1) between (H, W, C) images, over a (H, W) mask."""
    diff = (np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2
    mse = diff[mask].mean() if mask is not None else diff.mean()
    return float("inf") if mse == 0 else -10 * math.log10(mse)


def ssim(a, b, mask=None):
    """Mean SSIM (Wang et al. 2004: Gaussian window sigma 1.5, peak 1) of (H, W, C) images over a mask."""
    import cv2

    c1, c2 = 0.01**2, 0.03**2
    blur = lambda x: cv2.GaussianBlur(x, (11, 11), 1.5)  # noqa: E731
    a, b = np.asarray(a, np.float32), np.asarray(b, np.float32)
    ma, mb = blur(a), blur(b)
    va, vb, cov = blur(a * a) - ma * ma, blur(b * b) - mb * mb, blur(a * b) - ma * mb
    index = ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2))
    index = index.reshape(a.shape[0], a.shape[1], -1).mean(axis=2)
    return float(index[mask].mean() if mask is not None else index.mean())


def held_out_psnr(relit, lights, truth, mask):
    """Mean PSNR over held-out lights of ``relit(light)`` (clipped to 0-1) against the true images."""
    return statistics.mean(psnr(np.clip(relit(l), 0, 1), t, mask) for l, t in zip(lights, truth))


def angular_error(a, b):
    """(H, W) angle in degrees between two unit normal maps."""
    return np.degrees(np.arccos(np.clip((a * b).sum(axis=2), -1, 1)))


def rank_correlation(a, b):
    """Spearman's rank correlation of two equal-sized arrays (ties take their mean rank)."""
    return float(np.corrcoef(_ranks(np.ravel(a)), _ranks(np.ravel(b)))[0, 1])


def _ranks(values):
    _, inverse, counts = np.unique(values, return_inverse=True, return_counts=True)
    ends = np.cumsum(counts)
    return ((ends - (counts - 1) / 2) - 1)[inverse]
