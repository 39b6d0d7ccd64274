"""``relume bench``: what the builder costs and how close it gets.

Prints Markdown tables (and returns them): held-out accuracy of each basis
fitted in float64 against the built (quantised, tiled) face, normal error
against synthetic ground truth, build time against decode-only time, and
peak memory. These are measurements, not tests: nothing here passes or fails.
"""

from contextlib import contextmanager
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import OpenImageIO as oiio

from .bases import get_basis
from .build import Options, build, tile_format
from .derive import band_surface
from .fit import fit_band, solver
from .lights import read_lp
from .manifest import read_face
from .render import relight, render_float
from .stack import bands, native_type, open_stack, read_image
from .synth import SynthOptions, synth

BASES = ("hsh1", "hsh2", "hsh3", "hsh4", "ptm", "lptm")


def default_data():
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, "..", "..", "..", "shared", "data"))


def psnr(a, b, mask=None):
    """PSNR in dB (peak 1) between (H, W, C) images, over a (H, W) mask."""
    diff = (np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2
    mse = diff[mask].mean() if mask is not None else diff.mean()
    return float("inf") if mse == 0 else -10 * math.log10(mse)


def float_fit(stack, basis):
    """Coefficient planes fitted in float64 from the whole stack: (H, W, P)."""
    solve = solver(basis.weights(stack.lights), basis.name)
    solve.matrix = solve.matrix.astype(np.float64)
    peak = native_type(stack)[2]
    rows = []
    for _, _, band in bands(stack):
        rows.append(fit_band(band, peak, basis, solve)[0])
    return np.concatenate(rows, axis=0)


def held_out(test_dir):
    """(lights (T, 3), images list of (H, W, 3)) of a folder with a .lp."""
    lp = read_lp(os.path.join(test_dir, next(f for f in os.listdir(test_dir) if f.endswith(".lp"))))
    images = [read_image(os.path.join(test_dir, n))[..., :3] for n in lp.names]
    return lp.directions, images


def accuracy_row(stack_dir, test_dir, basis_name, fmt, work):
    """Mean held-out PSNR of the float fit and of the built face (dB)."""
    basis = get_basis(basis_name)
    stack = open_stack(stack_dir)
    lights, truth = held_out(test_dir)
    planes = float_fit(stack, basis)
    face_dir = os.path.join(work, f"{basis_name}-{fmt}")
    build(stack_dir, face_dir, Options(basis=basis_name, format=fmt))
    face = read_face(face_dir)
    mask = truth_mask(stack_dir, face)
    fitted, built = [], []
    for light, image in zip(lights, truth):
        fitted.append(psnr(np.clip(relight(planes, basis, light), 0, 1), image, mask))
        built.append(psnr(np.clip(render_float(face, light)[0], 0, 1), image, mask))
    size = sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(face_dir) for f in fs)
    shutil.rmtree(face_dir)
    return statistics.mean(fitted), statistics.mean(built), 8 * size / (face.width * face.height)


def truth_mask(stack_dir, face):
    """The object's true mask where the stack has one (``relume synth``), else all pixels."""
    path = os.path.join(stack_dir, "truth", "mask.png")
    if os.path.exists(path):
        return read_image(path)[..., 0] > 0.5
    return np.ones((face.height, face.width), bool)


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def accuracy(data, quick, work):
    """Held-out PSNR per case and basis: float64 fit against the built face."""
    cases = []
    synthrti = os.path.join(data, "synthrti-single-object1")
    if os.path.isdir(synthrti):
        materials = sorted(os.listdir(synthrti))[: 2 if quick else None]
        cases += [(f"SynthRTI {m}", os.path.join(synthrti, m, "Dome"), os.path.join(synthrti, m, "Test"))
                  for m in materials]
    for bits in (8, 16):
        folder = os.path.join(work, f"synth{bits}")
        synth(folder, SynthOptions(size=256 if quick else 512, lights=49, bits=bits, test_lights=12))
        cases.append((f"relume synth {bits}-bit", folder, os.path.join(folder, "Test")))
    rows = []
    for name, stack_dir, test_dir in cases:
        for basis in (("hsh3", "ptm") if quick else BASES):
            for fmt in (("auto",) if quick else ("auto", "jpg", "png")):
                f, b, bpp = accuracy_row(stack_dir, test_dir, basis, fmt, work)
                label = f"auto: {tile_format(get_basis(basis))}" if fmt == "auto" else fmt
                rows.append((name, basis, label, f"{f:.2f}", f"{b:.2f}", f"{f - b:+.2f}", f"{bpp:.1f}"))
                print(f"  {name} {basis} {fmt}: float {f:.2f} dB, built {b:.2f} dB", file=sys.stderr)
    return table(("stack", "basis", "tiles", "float64 PSNR", "built PSNR", "loss dB", "bits/px"), rows)


def normals(data, quick, work):
    """Angular error (degrees) of derived normals against ground truth:
    ``relume synth`` coins under three light sets, and SynthRTI's normal maps."""
    cases = []
    for light_set, count in (("dome", 49), ("free", 36), ("ring", 24)):
        folder = os.path.join(work, f"normals-{light_set}")
        synth(folder, SynthOptions(size=256 if quick else 512, lights=count, light_set=light_set, test_lights=1))
        truth = read_image(os.path.join(folder, "truth", "normals.exr"))
        mask = read_image(os.path.join(folder, "truth", "mask.png"))[..., 0] > 0.5
        cases.append((f"relume synth, {light_set}", folder, truth, mask))
    synthrti = os.path.join(data, "synthrti-single-object1")
    if os.path.isdir(synthrti):
        for m in sorted(os.listdir(synthrti))[: 2 if quick else None]:
            truth = read_image(os.path.join(synthrti, m, "Test", "normals.png"))[..., :3] * 2 - 1
            truth /= np.linalg.norm(truth, axis=2, keepdims=True)
            cases.append((f"SynthRTI {m}", os.path.join(synthrti, m, "Dome"), truth, None))
    rows = []
    for name, folder, truth, mask in cases:
        stack = open_stack(folder)
        err = angular_error(derived_normals(stack), truth)
        err = err[mask] if mask is not None else err.ravel()
        rows.append((name, stack.count, stack.encoding, f"{err.mean():.2f}", f"{np.median(err):.2f}",
                     f"{np.percentile(err, 95):.2f}"))
    return table(("stack", "lights", "encoding", "mean error deg", "median deg", "95th pct deg"), rows)


def derived_normals(stack):
    """(H, W, 3) normals of a stack, as ``relume build`` derives them."""
    peak = native_type(stack)[2]
    return np.concatenate([band_surface(band, peak, stack.encoding, stack.lights)[0] for _, _, band in bands(stack)])


def angular_error(a, b):
    """(H, W) angle in degrees between two unit normal maps."""
    return np.degrees(np.arccos(np.clip((a * b).sum(axis=2), -1, 1)))


def decode_only(stack_dir, pixel_type):
    """Seconds to decode every image of a stack with OpenImageIO, one by one."""
    stack = open_stack(stack_dir)
    start = time.perf_counter()
    for path in stack.paths:
        inp = oiio.ImageInput.open(path)
        inp.read_image(0, 0, 0, 3, pixel_type)
        inp.close()
    return time.perf_counter() - start


def speed(quick, work):
    """Build time against decode-only time of the same 49-image JPEG stack.

    Two floors: decoding to bytes (the least any reader can do) and to float
    (what ``read_image`` returns by default). Runs interleave, medians."""
    size = 512 if quick else 1024
    folder = os.path.join(work, "speed")
    synth(folder, SynthOptions(size=size, lights=49, format="jpg", shadows=False, test_lights=1))
    runs = 3 if quick else 5
    to_bytes, to_float, built, stages = [], [], [], []
    for _ in range(runs):
        to_bytes.append(decode_only(folder, oiio.UINT8))
        to_float.append(decode_only(folder, oiio.FLOAT))
        stages.append({})
        start = time.perf_counter()
        build(folder, os.path.join(work, "speed.face"), timings=stages[-1])
        built.append(time.perf_counter() - start)
    d8, df, b = (statistics.median(v) for v in (to_bytes, to_float, built))
    rows = [(f"49 x {size}x{size} JPEG", runs, f"{d8:.3f}", f"{df:.3f}", f"{b:.3f}", f"{b / d8:.2f}", f"{b / df:.2f}")]
    split = [(stage, f"{statistics.median(s[stage] for s in stages):.3f}") for stage in stages[0]]
    return (table(("stack", "runs", "decode to bytes s", "decode to float s", "build s", "build / bytes",
                   "build / float"), rows)
            + "\n\nMedian seconds per stage of the build:\n\n" + table(("stage", "s"), split))


def memory(quick, work):
    """Peak resident memory of ``relume build`` in a child process."""
    count, size = (30, 1024) if quick else (100, 2048)
    folder = os.path.join(work, "memory")
    synth(folder, SynthOptions(size=size, lights=count, format="jpg", shadows=False, test_lights=1, noise=0))
    code = ("import resource, sys; from relume.build import build; build(sys.argv[1], sys.argv[2]); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code, folder, os.path.join(work, "memory.face")],
                         check=True, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    peak = int(out.stdout.split()[-1]) / 1024
    return table(("stack", "peak RSS MiB", "build s"), [(f"{count} x {size}x{size} JPEG", f"{peak:.0f}",
                                                         f"{seconds:.1f}")])


@contextmanager
def workdir():
    folder = tempfile.mkdtemp(prefix="relume-bench-")
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def run(quick=False, data=None, only=None):
    """Run the chosen sections and print their tables as Markdown."""
    data = data or default_data()
    sections = {"accuracy": lambda w: accuracy(data, quick, w), "normals": lambda w: normals(data, quick, w),
                "speed": lambda w: speed(quick, w), "memory": lambda w: memory(quick, w)}
    out = [f"relume bench{' --quick' if quick else ''}, {time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores"]
    for name, section in sections.items():
        if only and name not in only:
            continue
        with workdir() as work:
            out.append(f"\n### {name}\n\n{section(work)}")
        print(out[-1], flush=True)
    return "\n".join(out)
