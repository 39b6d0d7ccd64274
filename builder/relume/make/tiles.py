"""A face's tiles: every level quantised and written, tile by tile, each
layer's images at its own JPEG quality and chroma, on a pool of threads."""

from concurrent.futures import ThreadPoolExecutor
import os

import numpy as np

from ..core.imageio import write_tile
from ..core.progress import bar
from ..face.deepzoom import OVERLAP, grid, present, tile_box, tile_path
from ..face.quantise import quantise
from .layout import stored_images
from .quality import layer_tiles


def write_levels(folder, levels, masks, layers, scale, bias, options):
    """Quantise every level and write its present tiles; returns level records.
    Each layer's JPEG tiles take its quality and chroma (``layer_tiles``)."""
    images = [(name, first, *layer_tiles(key, options.jpeg_quality, options.jpeg_chroma))
              for key, name, first in stored_images(layers)]
    for name, *_ in images:
        for number in range(len(levels)):
            os.makedirs(os.path.join(folder, f"{name}_files", str(number)))
    records = []
    size = options.tile_size
    jobs = sum(grid(l.width, l.height, size)[1] for l in levels)
    pending = []  # (row's progress tick, its tiles' futures), oldest first
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool, bar(total=jobs, desc="tiles") as progress:
        for number, (level, mask) in enumerate(zip(levels, masks)):
            have = present(mask, size, OVERLAP)
            for row in range(have.shape[0]):
                pending.append(_write_row(pool, folder, number, level, row, have[row], images, scale, bias, options))
                while len(pending) > ROWS_AHEAD:  # the workers encode while the next rows are read
                    _finish(pending.pop(0), progress)
            records.append({"level": number, "width": level.width, "height": level.height, "present": have})
        for row in pending:
            _finish(row, progress)
    return records


ROWS_AHEAD = 2  # rows of tiles read ahead of the encoders: enough to keep both cores busy, few in memory


def _finish(futures, progress):
    for done in futures:
        done.result()
    progress.update(1)


def _write_row(pool, folder, number, level, row, have, images, scale, bias, options):
    """Submit the quantising and writing of one row of tiles, a tile per job; returns the futures.
    The row's rows are read once and shared (the jobs only read them)."""
    size = options.tile_size
    y0 = max(0, row * size - OVERLAP)
    rows = level.read(y0, (row + 1) * size + OVERLAP)

    def write(col):
        x0, _, x1, _ = tile_box(col, row, level.width, level.height, size, OVERLAP)
        tile = quantise(rows[:, x0:x1], scale, bias)
        for name, first, quality, full_chroma in images:
            write_tile(tile_path(folder, name, number, col, row, options.format), tile[..., first : first + 3],
                       options.format, quality, full_chroma)

    return [pool.submit(write, col) for col in np.flatnonzero(have)]
