"""The object's mask: which pixels belong to the coin, so that tiles wholly
outside it are neither written nor requested.

Automatic by default: coins are photographed on a plain backdrop, so the
mean brightness over all lights splits into object and background (Otsu).
When it does not split cleanly (the object fills the frame, or the backdrop
is as busy as the object) the whole image is kept: a missing tile costs
more than a stored one.
"""

import cv2
import numpy as np

from ..core.errors import InputError
from ..core.imageio import read_image

MIN_SEPARATION = 0.75  # Otsu between-class / total variance for a clean split
MAX_CONTRAST = 0.4  # darker class mean / brighter class mean: a backdrop differs, a shading gradient does not
MARGIN = 4  # pixels added around the object


def auto_mask(mean):
    """(H, W) bool mask from the (H, W) mean brightness over all lights."""
    grey = np.clip(mean / max(float(mean.max()), 1e-6) * 255, 0, 255).astype(np.uint8)
    threshold, split = cv2.threshold(grey, 0, 1, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    split = split.astype(bool)
    if _separation(grey, split) < MIN_SEPARATION or _contrast(grey, split) > MAX_CONTRAST:
        return np.ones(mean.shape, bool)
    if _border_share(split) > 0.5:
        split = ~split  # the backdrop is the brighter class
    obj = _clean(split)
    share = obj.mean()
    if share < 0.01 or share > 0.98:
        return np.ones(mean.shape, bool)
    return obj


def _separation(grey, split):
    values = grey.astype(np.float64)
    total = values.var()
    if total == 0 or split.all() or not split.any():
        return 0.0
    w1 = split.mean()
    between = w1 * (1 - w1) * (values[split].mean() - values[~split].mean()) ** 2
    return between / total


def _contrast(grey, split):
    """Mean of the darker class over the mean of the brighter one."""
    dark, bright = grey[~split].mean(), grey[split].mean()
    return float(dark / max(bright, 1e-6))


def _border_share(split):
    edges = np.concatenate([split[0], split[-1], split[:, 0], split[:, -1]])
    return edges.mean()


def _clean(obj):
    """Drop specks, fill holes, and add a margin."""
    size = max(3, (min(obj.shape) // 100) | 1)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
    obj = cv2.morphologyEx(obj.astype(np.uint8), cv2.MORPH_OPEN, kernel)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(obj, connectivity=8)
    if count > 1:
        areas = stats[1:, cv2.CC_STAT_AREA]
        keep = np.flatnonzero(areas >= 0.05 * areas.max()) + 1
        obj = np.isin(labels, keep).astype(np.uint8)
    obj = _fill_holes(obj)
    grow = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * MARGIN + 1, 2 * MARGIN + 1))
    return cv2.dilate(obj, grow).astype(bool)


def _fill_holes(obj):
    h, w = obj.shape
    padded = np.zeros((h + 2, w + 2), np.uint8)
    padded[1:-1, 1:-1] = obj
    flood = padded.copy()
    cv2.floodFill(flood, np.zeros((h + 4, w + 4), np.uint8), (0, 0), 1)
    holes = flood[1:-1, 1:-1] == 0
    return obj | holes


def file_mask(path, width, height):
    """(H, W) bool mask from an image: non-zero (first channel) is the object."""
    pixels = read_image(path)
    if pixels.shape[:2] != (height, width):
        raise InputError(path, f"mask is {pixels.shape[1]}x{pixels.shape[0]}, but the stack is {width}x{height}")
    return pixels[..., 0] > 0.5 / 255
