"""Multi-resolution levels, built from the coefficients by 2x2 averaging.

Every basis is linear in its coefficients, so the average of a 2x2 block of
coefficients is exactly the fit of the 2x2-averaged images: levels are never
refitted. Levels live in raw float32 files and are processed in bands of
rows, so memory stays bounded for any image size.
"""

import math
import os

import numpy as np


class Planes:
    """A (height, width, planes) array written top-down, held in memory up
    to MEMORY_BYTES and in a file beyond, so that memory stays bounded.

    """

    DTYPE = np.float32
    MEMORY_BYTES = 160 * 2**20

    def __init__(self, path, height, width, planes):
        self.path, self.height, self.width, self.planes = path, height, width, planes
        self._row_bytes = width * planes * np.dtype(self.DTYPE).itemsize
        self._written = 0
        self._array = None
        if height * self._row_bytes <= self.MEMORY_BYTES:
            self._array = np.empty((height, width, planes), self.DTYPE)

    def append(self, rows):
        """Write the next rows: (h, width, planes)."""
        assert rows.shape[1:] == (self.width, self.planes), rows.shape
        if self._array is not None:
            self._array[self._written : self._written + rows.shape[0]] = rows
        else:
            with open(self.path, "ab") as f:
                f.write(np.ascontiguousarray(rows, self.DTYPE).tobytes())
        self._written += rows.shape[0]

    def read(self, y0, y1):
        """Rows y0..y1 (clipped to the array) as (h, width, planes) float32, read-only (a view
        of the array when it is held in memory: the tiles and the coarser levels only read)."""
        y0, y1 = max(0, y0), min(self.height, y1)
        if self._array is not None:
            rows = self._array[y0:y1]
        else:
            with open(self.path, "rb") as f:
                f.seek(y0 * self._row_bytes)
                rows = np.fromfile(f, self.DTYPE, (y1 - y0) * self.width * self.planes)
            rows = rows.reshape(y1 - y0, self.width, self.planes)
        rows.flags.writeable = False
        return rows

    def bands(self, rows):
        """Yield (y0, y1, rows) over the whole array."""
        for y0 in range(0, self.height, rows):
            yield y0, min(self.height, y0 + rows), self.read(y0, y0 + rows)

    def remove(self):
        self._array = None
        if os.path.exists(self.path):
            os.remove(self.path)


def level_count(width, height):
    """Deep Zoom levels: 0 is 1x1 pixel, the last is full resolution."""
    return math.ceil(math.log2(max(width, height))) + 1 if max(width, height) > 1 else 1


def level_size(width, height, level, levels):
    """(width, height) of ``level`` out of ``levels`` (Deep Zoom rounding up)."""
    factor = 2 ** (levels - 1 - level)
    return max(1, math.ceil(width / factor)), max(1, math.ceil(height / factor))


def halve(rows):
    """2x2 box average of (h, w, P) with the last row/column repeated when odd."""
    h, w = rows.shape[:2]
    if h % 2:
        rows = np.concatenate([rows, rows[-1:]], axis=0)
    if w % 2:
        rows = np.concatenate([rows, rows[:, -1:]], axis=1)
    return 0.25 * (rows[0::2, 0::2] + rows[1::2, 0::2] + rows[0::2, 1::2] + rows[1::2, 1::2])


def halve_mask(mask):
    """2x2 'any' reduction of an (h, w) bool mask (a coarse pixel is object
    if any of its four is)."""
    padded = np.pad(mask, ((0, mask.shape[0] % 2), (0, mask.shape[1] % 2)), mode="edge")
    return padded[0::2, 0::2] | padded[1::2, 0::2] | padded[0::2, 1::2] | padded[1::2, 1::2]


def build_levels(full, folder, band_rows=64):
    """All coarser levels of ``full`` (a Planes); returns Planes, coarse first."""
    levels = [full]
    band_rows += band_rows % 2
    while levels[-1].width > 1 or levels[-1].height > 1:
        src = levels[-1]
        dst = Planes(os.path.join(folder, f"level{len(levels)}.f16"), math.ceil(src.height / 2),
                     math.ceil(src.width / 2), src.planes)
        for _, _, rows in src.bands(band_rows):
            dst.append(halve(rows))
        levels.append(dst)
    return levels[::-1]


def mask_levels(mask):
    """Masks for every level, coarse first, matching ``build_levels``."""
    masks = [mask]
    while masks[-1].shape[0] > 1 or masks[-1].shape[1] > 1:
        masks.append(halve_mask(masks[-1]))
    return masks[::-1]
