"""``relume bench``: what the builder costs and how close it gets.

Prints Markdown tables (and returns them), one per section of ``SECTIONS``,
in its order; ``relume bench --only NAME`` runs the named ones. Each section
is a ``Section`` (name, function of a ``Context``, one line about it)
defined beside its code: ``accuracy``, ``bases``, ``storage``, ``normals``, ``speed``, ``collection``, ``memory`` and
``sizes``, ``reference``, ``auto`` and ``tiles``, ``mask`` and ``planes``
(in ``savings``), ``prepare``, ``files``, ``serve``, ``outliers`` and ``raw``. What they share is
in ``common`` (tables, stacks, held-out lights, decode-only timing, plots)
and ``metrics`` (PSNR, SSIM, angular error, rank correlation).
These are measurements, not tests: nothing here passes or fails.
Production code never imports this package.
"""

import os
import time

from . import accuracy, auto, bases, collection, files, memory, normals, outliers, prepare, raw, reference, savings, serve, speed, storage
from .common import Context, default_data, workdir, write_plots

SECTIONS = (accuracy.ACCURACY, bases.BASES_SECTION, storage.STORAGE, normals.NORMALS, speed.SPEED, collection.COLLECTION, memory.MEMORY, memory.SIZES, reference.REFERENCE,
            auto.AUTO, savings.MASK, savings.PLANES, prepare.PREPARE, auto.TILES, files.FILES, serve.SERVE,
            outliers.OUTLIERS, raw.RAW)
NAMES = tuple(s.name for s in SECTIONS)
assert len(set(NAMES)) == len(NAMES)


def run(quick=False, data=None, only=None, plots=None):
    """Run the chosen sections (``only``: names, default all) and print their tables as Markdown;
    with ``plots`` (a folder), also draw the accuracy section's points there."""
    data = data or default_data()
    points = []
    out = [f"relume bench{' --quick' if quick else ''}, {time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores"]
    for section in SECTIONS:
        if only and section.name not in only:
            continue
        with workdir() as work:
            out.append(f"\n### {section.name}\n\n{section.function(Context(quick, data, work, points))}")
        print(out[-1], flush=True)
    if plots and points:
        for path in write_plots(points, plots):
            print(f"\nplot: {path}", flush=True)
    return "\n".join(out)
