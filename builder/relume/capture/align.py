"""Registering photographs to the first despite the moving light, and the
area they all cover.

A warp is a (2, 3) affine map from the first photograph's pixels to another
photograph's; images are resampled onto the first one's pixels with it.
From the spheres (``record.spheres``, measured at full size where the
photographs are large: ``spheretrack``), or by ECC at a working scale (at
most ``prepare.WORK_PX``) carried to full size exactly.
"""

import math

import cv2
import numpy as np


def gradient(image):
    blurred = cv2.GaussianBlur(image.astype(np.float32), (0, 0), 1.5)
    return cv2.magnitude(cv2.Sobel(blurred, cv2.CV_32F, 1, 0), cv2.Sobel(blurred, cv2.CV_32F, 0, 1))


def align_spheres(work, records, scale):
    """Each photograph's warp from the first, from where it shows the spheres
    (``record.spheres``, full size, from ``spheretrack``): their outlines do
    not move with the light, so neither does the estimate. One sphere gives
    the shift, two or more the shift and the turn."""
    reference = np.array([s[:2] for s in records[0].spheres])
    for record in records:
        record.warp, record.residual = rigid_fit(reference, np.array([s[:2] for s in record.spheres]))


def rigid_fit(a, b):
    """(warp, residual): the (2, 3) rotation and shift taking points a (K, 2)
    to b (K, 2) in least squares, and the largest distance it leaves."""
    warp = _rigid(a, b)
    moved = a @ warp[:, :2].T + warp[:, 2]
    return warp, float(np.hypot(*(moved - b).T).max())


def _rigid(a, b):
    """(2, 3) rotation and shift taking points a (K, 2) to b (K, 2) in least squares."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    angle = 0.0
    if len(a) > 1:
        da, db = a - ca, b - cb
        angle = math.atan2((da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0]).sum(), (da * db).sum())
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return np.hstack([rotation, (cb - rotation @ ca)[:, None]])


def align_ecc(work, records, scale):
    """Each photograph's warp from the first: ECC (Euclidean) on gradient
    magnitudes over the whole frame; phase correlation gives the starting
    shift. The moving light biases it (about a pixel on the synthetic coin):
    for frames without spheres that move with the camera."""
    reference = gradient(work[0])
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 200, 1e-7)
    for image, record in zip(work, records):
        warp = np.eye(2, 3, dtype=np.float32)
        image = image.astype(np.float32)
        if record is not records[0]:
            moving = gradient(image)
            (dx, dy), _ = cv2.phaseCorrelate(reference, moving)
            warp[:, 2] = (dx, dy)
            try:
                _, warp = cv2.findTransformECC(reference, moving, warp, cv2.MOTION_EUCLIDEAN, criteria, None, 5)
                aligned = gradient(warped(image, warp, image.shape))
                (dx, dy), _ = cv2.phaseCorrelate(reference, aligned)  # what is left
                record.residual = math.hypot(dx, dy) / scale
            except cv2.error:
                record.note = "cannot be aligned (ECC did not converge)"  # left out
        record.warp = full_scale(warp.astype(np.float64), scale)


def align_none(work, records, scale):
    for record in records:
        record.warp = np.eye(2, 3)


ALIGNERS = {"spheres": align_spheres, "ecc": align_ecc, "none": align_none}


def full_scale(warp, scale):
    """A warp between working-scale images as one between full-size images
    (pixel centres: x_work = (x_full + 0.5) * scale - 0.5)."""
    a, t = warp[:, :2], warp[:, 2]
    offset = 0.5 / scale - 0.5
    full = np.empty((2, 3))
    full[:, :2] = a
    full[:, 2] = (t + 0.5) / scale - 0.5 - a @ np.full(2, offset) + offset
    return full




def warped(image, warp, shape):
    """``image`` resampled onto the reference's pixels (``warp``: reference -> image)."""
    return cv2.warpAffine(image, warp, (shape[1], shape[0]), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                          borderMode=cv2.BORDER_REPLICATE)


def common_box(records, width, height, crop):
    """(x0, y0, x1, y1): the largest box whose pixels every aligned photograph
    covers, within ``crop``."""
    valid = np.ones((height, width), bool)
    ones = np.ones((height, width), np.uint8)
    for r in records:
        if not r.note:
            valid &= cv2.warpAffine(ones, r.warp, (width, height), flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
                                    borderValue=0) > 0
    x0, y0, x1, y1 = (crop[0], crop[1], crop[0] + crop[2], crop[1] + crop[3]) if crop else (0, 0, width, height)
    # The covered area is convex (shifted and turned rectangles overlap in a
    # convex region), so a box lies inside it when its edges do.
    while x1 - x0 > 1 and y1 - y0 > 1:
        sides = {"left": (~valid[y0:y1, x0]).sum(), "right": (~valid[y0:y1, x1 - 1]).sum(),
                 "top": (~valid[y0, x0:x1]).sum(), "bottom": (~valid[y1 - 1, x0:x1]).sum()}
        worst = max(sides, key=sides.get)
        if sides[worst] == 0:
            break
        x0, x1 = x0 + (worst == "left"), x1 - (worst == "right")
        y0, y1 = y0 + (worst == "top"), y1 - (worst == "bottom")
    return x0, y0, x1, y1
