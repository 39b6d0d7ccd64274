"""Deep Zoom, written and read: tile geometry, tile paths, which tiles
exist, and the ``.dzi`` descriptor.

Layout per image: ``NAME.dzi`` and ``NAME_files/LEVEL/COL_ROW.EXT``, level 0
being 1x1 pixel (the Deep Zoom standard). Each tile carries ``overlap``
pixels of its neighbours on every inner side, so bilinear filtering across a
seam reads the same texels as it would inside one texture.

``DeepZoomTiles`` is how a face's tiles are read in this layout (and
``tarzoom.TarzoomTiles`` in Relight's other one).
"""

import hashlib
import math
import os
import re

import numpy as np

from ..core.errors import InputError
from ..core.imageio import read_tile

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


class DeepZoomTiles:
    """The tiles of a face's plane images in the Deep Zoom layout, in files."""

    layout = "deepzoom"

    def __init__(self, folder, fmt):
        self.folder, self.format = folder, fmt

    def read(self, image, level, col, row):
        """(h, w, 3) uint8 pixels of one tile; InputError naming its file."""
        return read_tile(self.where(image, level, col, row))

    def where(self, image, level, col, row):
        return tile_path(self.folder, image, level, col, row, self.format)

    def image_bytes(self, image):
        """Bytes of one plane image's tiles and descriptor (what a viewer fetches for it)."""
        paths = [os.path.join(self.folder, f"{image}_files"), os.path.join(self.folder, f"{image}.dzi")]
        return sum(disk_bytes(p) for p in paths if os.path.exists(p))


def disk_bytes(path):
    """Bytes on disk of a file, or of every file in a folder (a face)."""
    if not os.path.isdir(path):
        return os.path.getsize(path)
    return sum(os.path.getsize(os.path.join(root, f)) for root, _, files in os.walk(path) for f in files)


def dzi_xml(width, height, fmt, size=TILE_SIZE, overlap=OVERLAP):
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Image xmlns="http://schemas.microsoft.com/deepzoom/2008"\n'
        f'  Format="{fmt}" Overlap="{overlap}" TileSize="{size}">\n'
        f'  <Size Width="{width}" Height="{height}"/>\n'
        "</Image>\n"
    )


def read_dzi(path):
    """{format, overlap, size} of a ``.dzi`` descriptor; InputError naming it if unreadable or incomplete."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise InputError(path, f"cannot read Deep Zoom descriptor ({e.strerror})")
    found = {k: re.search(rf'{k}="([^"]+)"', text) for k in ("Format", "Overlap", "TileSize")}
    if not all(found.values()):
        raise InputError(path, "Deep Zoom descriptor lacks Format, Overlap or TileSize")
    return {"format": found["Format"].group(1), "overlap": int(found["Overlap"].group(1)),
            "size": int(found["TileSize"].group(1))}
