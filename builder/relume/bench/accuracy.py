"""``accuracy``: held-out PSNR and SSIM of each basis, fitted in float64
against the built (quantised, tiled) face, and what a build costs."""

import os
import shutil
import statistics
import sys
import time
from typing import NamedTuple

import numpy as np

from ..core.bases import get_basis
from ..core.imageio import decoded_type
from ..face.deepzoom import disk_bytes
from ..face.manifest import read_face
from ..face.render import relight, render_float
from ..fit.solve import fit_band, solver
from ..fit.stack import bands, open_stack
from ..make.build import Options, build
from ..make.quality import tile_format
from .common import BASES, Section, decode_only, float_fit, held_out, held_out_cases, table, truth_mask
from .metrics import held_out_psnr, psnr, ssim


class AccuracyRow(NamedTuple):
    fitted: float  # mean held-out PSNR (dB) of the float64 fit
    built: float  # ... of the built face
    bpp: float  # bits per pixel on disk
    ssim: float  # mean SSIM of the built face
    seconds: float  # build time
    fit_seconds: float  # the build's fit alone (float32, decoded bands in memory)


class BuiltRow(NamedTuple):
    basis: str  # the basis built (what 'auto' chose)
    db: float  # mean held-out PSNR of the built face
    ssim: float
    bpp: float  # bits per pixel on disk
    seconds: float  # build time


def accuracy_row(stack_dir, test_dir, basis_name, fmt, work):
    """How close one built face gets at held-out lights, and what it costs (an AccuracyRow)."""
    basis = get_basis(basis_name)
    stack = open_stack(stack_dir)
    lights, truth = held_out(test_dir)
    planes = float_fit(stack, basis)
    fitted = held_out_psnr(lambda l: relight(planes, basis, l), lights, truth, truth_mask(stack_dir, stack))
    row = built_row(stack_dir, test_dir, Options(basis=basis_name, format=fmt), work)
    return AccuracyRow(fitted, row.db, row.bpp, row.ssim, row.seconds, fit_seconds(stack, basis))


def fit_seconds(stack, basis):
    """Seconds of the build's fit (solve and ``fit_band``) over bands already decoded."""
    decoded = [band for _, _, band in bands(stack)]
    peak = decoded_type(stack.bits)[1]
    start = time.perf_counter()
    solve = solver(basis.weights(stack.lights), basis.name)
    for band in decoded:
        fit_band(band, peak, basis, solve)
    return time.perf_counter() - start


def built_row(stack_dir, test_dir, options, work):
    """Build one face and measure it at held-out lights (a BuiltRow)."""
    face_dir = os.path.join(work, "row.face")
    start = time.perf_counter()
    build(stack_dir, face_dir, options)
    seconds = time.perf_counter() - start
    face = read_face(face_dir)
    lights, truth = held_out(test_dir)
    mask = truth_mask(stack_dir, face)
    relit = [np.clip(render_float(face, light)[0], 0, 1) for light in lights]
    db = statistics.mean(psnr(r, t, mask) for r, t in zip(relit, truth))
    similar = statistics.mean(ssim(r, t, mask) for r, t in zip(relit, truth))
    bpp = 8 * disk_bytes(face_dir) / (face.width * face.height)
    shutil.rmtree(face_dir)
    return BuiltRow(face.basis.name, db, similar, bpp, seconds)


def accuracy(ctx):
    """Held-out PSNR per case and basis: float64 fit against the built face; each build's
    {stack, basis, format, db, bpp, seconds} goes to ``ctx.points`` (for the plots)."""
    quick, work, points = ctx.quick, ctx.work, ctx.points
    cases = held_out_cases(ctx, 2, bits=(8, 16))
    rows = []
    for name, stack_dir, test_dir in cases:
        decode = decode_only(stack_dir)
        for basis in (("hsh3", "ptm") if quick else BASES):
            for fmt in (("auto",) if quick else ("auto", "jpg", "png", "webp")):
                f, b, bpp, similar, seconds, fit = accuracy_row(stack_dir, test_dir, basis, fmt, work)
                points.append({"stack": name, "basis": basis, "format": fmt, "db": b, "bpp": bpp, "seconds": seconds})
                label = f"auto: {tile_format(get_basis(basis))}" if fmt == "auto" else fmt
                rows.append((name, basis, label, f"{f:.2f}", f"{b:.2f}", f"{f - b:+.2f}", f"{similar:.4f}",
                             f"{bpp:.1f}", f"{seconds:.2f}", f"{fit:.3f}", f"{decode:.2f}"))
                print(f"  {name} {basis} {fmt}: float {f:.2f} dB, built {b:.2f} dB", file=sys.stderr)
    return table(("stack", "basis", "tiles", "float64 PSNR", "built PSNR", "loss dB", "built SSIM", "bits/px",
                  "build s", "fit s", "decode s"), rows)


ACCURACY = Section("accuracy", accuracy, "held-out PSNR and SSIM of each basis: float64 fit against the built face")
