"""Relight's tarzoom layout, read: the tiles of a Deep Zoom pyramid
concatenated into one ``.tzb`` file per plane image (``plane_K.tzb``), or
into one file for all of them (``planes.tzb``), each beside its JSON index
(``.tzi``): ``tilesize``, ``overlap``, ``format``, ``width``, ``height``,
``nlevels`` and ``offsets``, the byte at which each tile starts and, last,
the end of the data.

Tiles are numbered as OpenLIME's viewer numbers them (src/LayoutTiles.js,
``index``) and as Relight's scripts/tarzoom.py writes them: level 0 is the
coarsest (the one-tile level) and level L the full size halved, rounding
down, nlevels - 1 - L times, in ceil(w / tilesize) x ceil(h / tilesize)
tiles; tile (L, x, y) is number (the tiles of every level before L)
+ y * columns + x. In ``planes.tzi`` (``"mode": "interleaved"``, ``stride``
images; Relight's scripts/itarzoom.py) image j of tile i spans
offsets[i * stride + j] up to the next offset. A tile of no bytes is absent.

``TarzoomTiles`` answers what ``deepzoom.DeepZoomTiles`` answers, so that
``render.read_level`` reads either layout the same way.
"""

import json
import math
import os

import numpy as np

from ..core.errors import InputError
from ..core.imageio import decode_tile

INDEXES = ("plane_0.tzi", "planes.tzi")  # one index per plane image, or one for all
FORMATS = ("jpg", "jpeg", "png", "webp")


def is_tarzoom(folder):
    """Whether a face folder holds its tiles in the tarzoom layout."""
    return any(os.path.isfile(os.path.join(folder, name)) for name in INDEXES)


class TarzoomTiles:
    """The tiles of a face's plane images in the tarzoom layout.

    images: the plane images' names (``plane_0`` ...), in the order of the
        planes; with ``planes.tzi`` they are its first ``len(images)`` strides.
    """

    def __init__(self, folder, images):
        self.folder = folder
        self.interleaved = not os.path.isfile(os.path.join(folder, f"{images[0]}.tzi"))
        names = ["planes"] if self.interleaved else list(images)
        self.indexes = [_read_index(os.path.join(folder, f"{name}.tzi"), len(images) if self.interleaved else 1)
                        for name in names]
        first = self.indexes[0]
        for index in self.indexes[1:]:
            if any(index[k] != first[k] for k in ("width", "height", "tilesize", "nlevels")):
                raise InputError(index["path"], f"tarzoom index does not describe the same pyramid as {first['path']}")
        self.images = list(images)
        self.width, self.height = first["width"], first["height"]
        self.tile_size, self.overlap, self.format = first["tilesize"], first["overlap"], first["format"]
        self.levels = first["levels"]
        self.layout = "tarzoom, interleaved" if self.interleaved else "tarzoom"

    def present(self, level):
        """(rows, cols) bool: which tiles of ``level`` hold bytes (in the first image)."""
        cols, rows = _grid(self.levels[level], self.tile_size)
        out = np.zeros((rows, cols), bool)
        for row in range(rows):
            for col in range(cols):
                start, end = self._span(self.images[0], level, col, row)
                out[row, col] = end > start
        return out

    def read(self, image, level, col, row):
        """(h, w, 3) uint8 pixels of one tile; InputError naming the file and the tile."""
        start, end = self._span(image, level, col, row)
        path = self._data(image)
        where = self.where(image, level, col, row)
        if end <= start:
            raise InputError(where, "tile is missing")
        try:
            with open(path, "rb") as f:
                f.seek(start)
                data = f.read(end - start)
        except OSError as e:
            raise InputError(path, f"cannot read tile data ({e.strerror})")
        if len(data) != end - start:
            raise InputError(where, f"tile data ends {end - start - len(data):,} bytes early")
        return decode_tile(data, where, self.format)

    def where(self, image, level, col, row):
        """How a message names one tile: its file, level and position."""
        return f"{self._data(image)} (level {level}, tile {col}_{row})"

    def image_bytes(self, image):
        """Bytes of one plane image's tiles (what a viewer fetches for it)."""
        index, j = self._index(image)
        offsets, stride = index["offsets"], index["stride"]
        return sum(offsets[i * stride + j + 1] - offsets[i * stride + j] for i in range(index["tiles"]))

    def _span(self, image, level, col, row):
        index, j = self._index(image)
        number = sum(math.prod(_grid(size, self.tile_size)) for size in self.levels[:level])
        number += row * _grid(self.levels[level], self.tile_size)[0] + col
        at = number * index["stride"] + j
        return index["offsets"][at], index["offsets"][at + 1]

    def _index(self, image):
        j = self.images.index(image)
        return (self.indexes[0], j) if self.interleaved else (self.indexes[j], 0)

    def _data(self, image):
        return self._index(image)[0]["data"]


def level_sizes(width, height, nlevels):
    """[(width, height)] of a tarzoom pyramid's levels, coarse first (halved rounding down)."""
    return [(width >> (nlevels - 1 - n), height >> (nlevels - 1 - n)) for n in range(nlevels)]


def _grid(size, tile_size):
    return math.ceil(size[0] / tile_size), math.ceil(size[1] / tile_size)


def _read_index(path, images):
    """A ``.tzi`` index, checked against its ``.tzb``: its fields, ``levels``,
    ``tiles``, ``stride``, ``path`` and ``data`` (the .tzb's path); InputError
    naming the file for a missing, malformed or inconsistent one."""
    try:
        with open(path, encoding="utf-8") as f:
            index = json.load(f)
    except FileNotFoundError:
        raise InputError(path, "tarzoom index is missing")
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(path, f"cannot read tarzoom index ({getattr(e, 'strerror', None) or e})")
    except json.JSONDecodeError as e:
        raise InputError(path, f"malformed JSON: {e.msg}", e.lineno)
    try:
        out = _fields(index, images)
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(path, f"tarzoom index is missing or has a wrong field ({e})")
    out.update(path=path, data=os.path.splitext(path)[0] + ".tzb")
    if not os.path.isfile(out["data"]):
        raise InputError(out["data"], f"tile data is missing (indexed by {os.path.basename(path)})")
    size = os.path.getsize(out["data"])
    if out["offsets"][-1] > size:
        raise InputError(out["data"], f"holds {size:,} bytes, but {os.path.basename(path)} indexes tiles "
                                      f"up to byte {out['offsets'][-1]:,}")
    return out


def _fields(index, images):
    if not isinstance(index, dict):
        raise TypeError("not a JSON object")
    out = {k: _whole(index[k], k, low) for k, low in
           (("width", 1), ("height", 1), ("tilesize", 1), ("overlap", 0), ("nlevels", 1))}
    out["format"] = str(index.get("format", "jpg")).lower()
    if out["format"] not in FORMATS:
        raise ValueError(f"format {out['format']!r}; tiles are one of {', '.join(FORMATS)}")
    out["stride"] = _whole(index["stride"], "stride", images) if index.get("mode") == "interleaved" else 1
    if out["stride"] < images:
        raise ValueError(f"stride {out['stride']} holds fewer than the face's {images} plane images")
    out["levels"] = level_sizes(out["width"], out["height"], out["nlevels"])
    if min(out["levels"][0]) < 1:
        raise ValueError(f"{out['nlevels']} levels halve a {out['width']}x{out['height']} image below one pixel")
    out["tiles"] = sum(math.prod(_grid(size, out["tilesize"])) for size in out["levels"])
    offsets = [_whole(v, "offsets", 0) for v in index["offsets"]]
    if len(offsets) != out["tiles"] * out["stride"] + 1:
        raise ValueError(f"offsets lists {len(offsets)} values, but {out['nlevels']} levels of "
                         f"{out['tilesize']} px tiles need {out['tiles'] * out['stride'] + 1}")
    if any(b < a for a, b in zip(offsets, offsets[1:])):
        raise ValueError("offsets go backwards")
    out["offsets"] = offsets
    return out


def _whole(value, name, low):
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ValueError(f"{name} must be a whole number >= {low}, not {value!r}")
    return value
