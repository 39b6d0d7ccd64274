"""``files``: faces written as .rti and .ptm and read back."""

import os
import time

import numpy as np

from ..face.deepzoom import disk_bytes
from ..face.manifest import read_face
from ..make.build import Options, build
from .common import Section, synth_case, table
from .metrics import psnr


def field_files(ctx):
    """Faces written as .rti and .ptm and read back: round-trip PSNR and bytes."""
    from ..face.render import render, render_coefficients
    from ..formats import open_coefficients
    from ..formats.export import export

    quick, work = ctx.quick, ctx.work
    size = 256 if quick else 1024
    folder = synth_case(work, "files", size=size, lights=36, test_lights=1, format="jpg")[0][1]
    rows = []
    lights = [np.array(l) / np.linalg.norm(l) for l in ((0, 0, 1), (0.5, -0.3, 0.6), (-0.7, 0.2, 0.3))]
    for basis, name, jpeg in (("hsh3", "face.rti", False), ("ptm", "face.ptm", False), ("lptm", "face.ptm", False),
                              ("ptm", "face.ptm", True), ("lptm", "face.ptm", True)):
        face_dir = os.path.join(work, f"files-{basis}.face")
        if not os.path.isdir(face_dir):
            build(folder, face_dir, Options(basis=basis))
        path = os.path.join(work, name)
        started = time.perf_counter()
        export(face_dir, path, jpeg)
        seconds = time.perf_counter() - started
        face, back = read_face(face_dir), open_coefficients(path)
        scores = []
        for light in lights:
            a, b = render(face, light), render_coefficients(back, light)
            covered = a[..., 3] > 0
            scores.append(psnr(a[covered][:, :3] / 255, b[covered][:, :3] / 255))
        rows.append((basis, back.kind, f"{min(scores):.1f}", f"{os.path.getsize(path):,}", f"{disk_bytes(face_dir):,}",
                     f"{seconds:.2f}"))
    return (f"relume synth {size}x{size}, 36 lights; PSNR of the file relit against the face relit (relume render), "
            "worst of three lights\n\n"
            + table(("basis", "file", "round-trip PSNR dB", "file bytes", "face bytes", "export s"), rows))


FILES = Section("files", field_files, "faces written as .rti and .ptm and read back: round-trip PSNR and bytes")
