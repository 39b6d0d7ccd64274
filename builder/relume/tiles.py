"""Deep Zoom tiles: geometry, which tiles exist, and reading/writing them.

Layout per image: ``NAME.dzi`` and ``NAME_files/LEVEL/COL_ROW.EXT``, level 0
being 1x1 pixel (the Deep Zoom standard). Each tile carries ``overlap``
pixels of its neighbours on every inner side, so bilinear filtering across a
seam reads the same texels as it would inside one texture.
"""

import hashlib
import math
import os

import numpy as np
import OpenImageIO as oiio

from .errors import InputError
from .imagebytes import JPEG_QUALITY, image_bytes

TILE_SIZE = 256
OVERLAP = 1
FORMATS = ("jpg", "png", "webp")


def grid(width, height, size=TILE_SIZE):
    """(cols, rows) of tiles covering a level."""
    return math.ceil(width / size), math.ceil(height / size)


def tile_box(col, row, width, height, size=TILE_SIZE, overlap=OVERLAP):
    """(x0, y0, x1, y1) of a tile's pixels in its level, overlap included."""
    x0, y0 = max(0, col * size - overlap), max(0, row * size - overlap)
    x1 = min(width, (col + 1) * size + overlap)
    y1 = min(height, (row + 1) * size + overlap)
    return x0, y0, x1, y1


def present(mask, size=TILE_SIZE, overlap=OVERLAP):
    """(rows, cols) bool: tiles whose pixels (overlap included) touch the mask."""
    height, width = mask.shape
    cols, rows = grid(width, height, size)
    out = np.zeros((rows, cols), bool)
    for r in range(rows):
        for c in range(cols):
            x0, y0, x1, y1 = tile_box(c, r, width, height, size, overlap)
            out[r, c] = mask[y0:y1, x0:x1].any()
    return out


def revision(face):
    """A digest of every tile of a face folder (16 hex digits): viewers add
    it to tile URLs (``?v=``), so a server may cache tiles for good and a
    rebuilt face is never shown with stale ones."""
    digest = hashlib.blake2b(digest_size=8)
    for folder, dirs, files in os.walk(face):
        dirs.sort()  # walked in name order: the same digest on every machine
        if "_files" not in os.path.relpath(folder, face):
            continue
        for name in sorted(files):
            path = os.path.join(folder, name)
            digest.update(os.path.relpath(path, face).encode("utf-8") + b"\0")
            with open(path, "rb") as f:
                digest.update(f.read())
    return digest.hexdigest()


def tile_path(face, image, level, col, row, fmt):
    return os.path.join(face, f"{image}_files", str(level), f"{col}_{row}.{fmt}")


def write_tile(path, pixels, fmt, quality=JPEG_QUALITY):
    """Write (h, w, 3) uint8 pixels as one tile (``quality``: JPEG's, 1-100)."""
    data = image_bytes(pixels, fmt, quality)
    with open(path, "wb") as f:
        f.write(data)


def read_tile(path):
    """(h, w, 3) uint8 pixels of one tile; InputError if missing or corrupt."""
    if not os.path.exists(path):
        raise InputError(path, "tile is missing")
    inp = oiio.ImageInput.open(path)
    if inp is None:
        oiio.geterror()
        raise InputError(path, "cannot decode tile")
    spec = inp.spec()
    try:
        pixels = inp.read_image(0, 0, 0, 3, oiio.UINT8)
        failed = pixels is None or inp.has_error
    finally:
        inp.close()
    if failed:
        raise InputError(path, "cannot decode tile (corrupt data)")
    return pixels.reshape(spec.height, spec.width, -1)[..., :3]


def dzi_xml(width, height, fmt, size=TILE_SIZE, overlap=OVERLAP):
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Image xmlns="http://schemas.microsoft.com/deepzoom/2008"\n'
        f'  Format="{fmt}" Overlap="{overlap}" TileSize="{size}">\n'
        f'  <Size Width="{width}" Height="{height}"/>\n'
        "</Image>\n"
    )
