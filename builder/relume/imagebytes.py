"""Images encoded in memory, so that Python writes the bytes.

OpenImageIO's writers do not survive a full disk: its JPEG writer ends the
process (libjpeg's "out of disk space?" exit), PNG leaves a truncated file
and reports success, WebP spins forever. Encoding to bytes with OpenCV and
writing them with Python turns every such failure into an ``OSError`` that
names the file. The pixels decode exactly as OpenImageIO's files did
(JPEG at the same quality and 4:4:4, lossless WebP, PNG at level 6).
"""

import cv2
import numpy as np

JPEG_QUALITY = 98
EXTENSIONS = ("jpg", "jpeg", "png", "webp", "tif", "tiff")


def image_bytes(pixels, ext, quality=JPEG_QUALITY):
    """(H, W, C) uint8 or uint16 pixels (C = 1, 3 or 4; RGB order) as the
    bytes of a ``ext`` file: JPEG at ``quality`` with full-resolution chroma
    (tiles' chroma holds coefficients, not colour), lossless WebP, PNG,
    uncompressed TIFF."""
    ext = ext.lower().lstrip(".")
    if ext not in EXTENSIONS:
        raise ValueError(f"cannot write .{ext} images (known: {', '.join(EXTENSIONS)})")
    if ext in ("jpg", "jpeg") and pixels.ndim == 3 and pixels.shape[2] == 4:
        pixels = pixels[..., :3]  # JPEG has no alpha
    ok, data = cv2.imencode(f".{ext}", _bgr(pixels), _parameters(ext, quality))
    if not ok:
        raise ValueError(f"OpenCV could not encode a {pixels.shape} {pixels.dtype} image as .{ext}")
    return data.tobytes()


def _parameters(ext, quality):
    if ext in ("jpg", "jpeg"):
        return [cv2.IMWRITE_JPEG_QUALITY, int(quality),
                cv2.IMWRITE_JPEG_SAMPLING_FACTOR, cv2.IMWRITE_JPEG_SAMPLING_FACTOR_444]
    if ext == "webp":
        return [cv2.IMWRITE_WEBP_QUALITY, 101]  # above 100: lossless
    if ext == "png":
        return [cv2.IMWRITE_PNG_COMPRESSION, 6]
    return [cv2.IMWRITE_TIFF_COMPRESSION, 1]  # none: written in milliseconds


def _bgr(pixels):
    """OpenCV's channel order."""
    pixels = np.ascontiguousarray(pixels)
    channels = pixels.shape[2] if pixels.ndim == 3 else 1
    if channels == 3:
        return pixels[..., ::-1]
    if channels == 4:
        return pixels[..., [2, 1, 0, 3]]
    return pixels.reshape(pixels.shape[0], pixels.shape[1])
