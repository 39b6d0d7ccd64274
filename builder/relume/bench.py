"""``relume bench``: what the builder costs and how close it gets.

Prints Markdown tables (and returns them), one per section: ``accuracy``
(held-out PSNR and SSIM of each basis fitted in float64 against the built,
quantised, tiled face), ``normals`` (against synthetic ground truth), ``speed``
(build against decode-only time, per stage), ``memory`` and ``sizes`` (peak
memory and build/decode by stack size), ``reference`` (every basis against a
Gaussian RBF interpolation of the images), ``auto`` (what --basis auto saves),
``mask`` and ``planes`` (what skipping tiles and empty planes could save),
``tiles`` (whether a basis per tile would pay), ``prepare`` (lights and
alignment from mirror spheres against synthetic truth)
and ``files`` (.rti and .ptm written and read back).
These are measurements, not tests: nothing here passes or fails.
``serve`` measures ``relume serve`` itself: requests/s and latency under load.
"""

from contextlib import contextmanager
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from typing import NamedTuple

import numpy as np
import OpenImageIO as oiio

from .bases import get_basis
from .build import Options, build, tile_format
from .derive import band_surface
from .fit import fit_band, solver
from .lights import read_lp
from .manifest import disk_bytes, read_face
from .render import relight, render_float
from .imageio import decoded_type, read_image
from .stack import bands, open_stack
from .quantise import image_steps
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


def ssim(a, b, mask=None):
    """Mean SSIM (Wang et al. 2004: Gaussian window sigma 1.5, peak 1) of (H, W, C) images over a mask."""
    import cv2

    c1, c2 = 0.01**2, 0.03**2
    blur = lambda x: cv2.GaussianBlur(x, (11, 11), 1.5)  # noqa: E731
    a, b = np.asarray(a, np.float32), np.asarray(b, np.float32)
    ma, mb = blur(a), blur(b)
    va, vb, cov = blur(a * a) - ma * ma, blur(b * b) - mb * mb, blur(a * b) - ma * mb
    index = ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2))
    index = index.reshape(a.shape[0], a.shape[1], -1).mean(axis=2)
    return float(index[mask].mean() if mask is not None else index.mean())


def float_fit(stack, basis):
    """Coefficient planes fitted in float64 from the whole stack: (H, W, P)."""
    solve = solver(basis.weights(stack.lights), basis.name)
    solve.matrix = solve.matrix.astype(np.float64)
    peak = decoded_type(stack.bits)[1]
    rows = []
    for _, _, band in bands(stack):
        rows.append(fit_band(band, peak, basis, solve)[0])
    return np.concatenate(rows, axis=0)


def held_out(test_dir):
    """(lights (T, 3), images list of (H, W, 3)) of a folder with a .lp."""
    lp = read_lp(os.path.join(test_dir, next(f for f in os.listdir(test_dir) if f.endswith(".lp"))))
    images = [read_image(os.path.join(test_dir, n))[..., :3] for n in lp.names]
    return lp.directions, images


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


def held_out_psnr(relit, lights, truth, mask):
    """Mean PSNR over held-out lights of ``relit(light)`` (clipped to 0-1) against the true images."""
    return statistics.mean(psnr(np.clip(relit(l), 0, 1), t, mask) for l, t in zip(lights, truth))


def synthrti_cases(data, count=None):
    """[(name, Dome folder, Test folder)] of the first ``count`` SynthRTI materials (all by default)."""
    root = os.path.join(data, "synthrti-single-object1")
    if not os.path.isdir(root):
        return []
    return [(f"SynthRTI {m}", os.path.join(root, m, "Dome"), os.path.join(root, m, "Test"))
            for m in sorted(os.listdir(root))[:count]]


def synth_case(work, name, **options):
    """[(name, stack folder, Test folder)] of one ``relume synth`` stack made in ``work``."""
    folder = os.path.join(work, name.replace(" ", "-"))
    synth(folder, SynthOptions(**options))
    return [(name, folder, os.path.join(folder, "Test"))]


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


def accuracy(data, quick, work, points=None):
    """Held-out PSNR per case and basis: float64 fit against the built face.

    points: a list to receive {stack, basis, format, db, bpp, seconds} per build (for the plots)."""
    cases = synthrti_cases(data, 2 if quick else None)
    for bits in (8, 16):
        cases += synth_case(work, f"relume synth {bits}-bit", size=256 if quick else 512, lights=49, bits=bits,
                            test_lights=12)
    rows = []
    for name, stack_dir, test_dir in cases:
        decode = decode_only(stack_dir, oiio.UINT8)
        for basis in (("hsh3", "ptm") if quick else BASES):
            for fmt in (("auto",) if quick else ("auto", "jpg", "png", "webp")):
                f, b, bpp, similar, seconds, fit = accuracy_row(stack_dir, test_dir, basis, fmt, work)
                if points is not None:
                    points.append({"stack": name, "basis": basis, "format": fmt, "db": b, "bpp": bpp,
                                   "seconds": seconds})
                label = f"auto: {tile_format(get_basis(basis))}" if fmt == "auto" else fmt
                rows.append((name, basis, label, f"{f:.2f}", f"{b:.2f}", f"{f - b:+.2f}", f"{similar:.4f}",
                             f"{bpp:.1f}", f"{seconds:.2f}", f"{fit:.3f}", f"{decode:.2f}"))
                print(f"  {name} {basis} {fmt}: float {f:.2f} dB, built {b:.2f} dB", file=sys.stderr)
    return table(("stack", "basis", "tiles", "float64 PSNR", "built PSNR", "loss dB", "built SSIM", "bits/px",
                  "build s", "fit s", "decode s"), rows)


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
    for name, dome, test in synthrti_cases(data, 2 if quick else None):
        truth = read_image(os.path.join(test, "normals.png"))[..., :3] * 2 - 1
        truth /= np.linalg.norm(truth, axis=2, keepdims=True)
        cases.append((name, dome, truth, None))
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
    peak = decoded_type(stack.bits)[1]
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
    split.append(("(relight one 1920x1080 frame in the numpy renderer, hsh3)", f"{frame_time():.3f}"))
    return (table(("stack", "runs", "decode to bytes s", "decode to float s", "build s", "build / bytes",
                   "build / float"), rows)
            + "\n\nMedian seconds per stage of the build:\n\n" + table(("stage", "s"), split))


def frame_time(runs=5):
    """Median seconds of ``render.shade`` on a 1920x1080 frame of hsh3 texels."""
    from .render import shade

    basis = get_basis("hsh3")
    texels = np.random.default_rng(0).uniform(0, 1, (1080, 1920, 27)).astype(np.float32)
    scale, bias = np.full(27, 2.0), np.full(27, -1.0)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        shade(texels, scale, bias, basis, (0.3, 0.4, 0.866), 1.5)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def memory(quick, work):
    """Peak resident memory of ``relume build`` in a child process."""
    count, size = (30, 1024) if quick else (100, 2048)
    folder = os.path.join(work, "memory")
    synth(folder, SynthOptions(size=size, lights=count, format="jpg", shadows=False, test_lights=1, noise=0))
    seconds, peak = measured_build(folder, os.path.join(work, "memory.face"))
    return table(("stack", "peak RSS MiB", "build s"), [(f"{count} x {size}x{size} JPEG", f"{peak:.0f}",
                                                         f"{seconds:.1f}")])


def measured_build(stack_dir, out, basis="hsh3"):
    """(seconds, peak resident MiB) of one build in a fresh child process.

    The peak is the child's own VmHWM: getrusage's ru_maxrss survives exec on
    Linux and would report the benchmark's own size whenever that is larger.
    """
    code = ("import re, sys, time; from relume.build import Options, build; t = time.perf_counter(); "
            "build(sys.argv[1], sys.argv[2], Options(basis=sys.argv[3])); seconds = time.perf_counter() - t; "
            "status = open('/proc/self/status').read(); "
            "print(seconds, re.search(r'VmHWM:\\s+(\\d+) kB', status).group(1))")
    out_text = subprocess.run([sys.executable, "-c", code, stack_dir, out, basis], check=True, capture_output=True,
                              text=True).stdout.split()
    shutil.rmtree(out, ignore_errors=True)
    return float(out_text[-2]), int(out_text[-1]) / 1024


def sizes(quick, work):
    """Build against decode time, and peak memory, from small to large stacks."""
    stacks = ([(512, 49), (1024, 49), (512, 12), (512, 105)] if quick else
              [(512, 49), (1024, 49), (2048, 49), (4096, 49), (1024, 12), (1024, 260)])
    rows = []
    for size, count in stacks:
        folder = os.path.join(work, f"size-{size}-{count}")
        synth(folder, SynthOptions(size=size, lights=count, format="jpg", shadows=False, test_lights=1, noise=0))
        decode = statistics.median(decode_only(folder, oiio.UINT8) for _ in range(3))
        seconds, peak = measured_build(folder, os.path.join(work, "size.face"))
        rows.append((f"{count} x {size}x{size}", f"{size * size / 1e6:.2f}", f"{decode:.2f}", f"{seconds:.2f}",
                     f"{seconds / decode:.1f}", f"{peak:.0f}"))
        shutil.rmtree(folder)
        print(f"  {size}px x {count}: decode {decode:.2f} s, build {seconds:.2f} s, {peak:.0f} MiB", file=sys.stderr)
    return table(("JPEG stack", "MP", "decode s (median of 3)", "build s", "build / decode", "peak RSS MiB"), rows)


def rbf_weights(lights, light, sigma=None):
    """(N,) weights over the captured images that a Gaussian radial-basis
    interpolation in (lx, ly) gives a new light (the RBF reference)."""
    xy = lights[:, :2]
    d2 = ((xy[:, None] - xy[None]) ** 2).sum(-1)
    if sigma is None:
        sigma = float(np.sqrt(np.where(d2 > 0, d2, np.inf).min(axis=1)).mean())
    kernel = np.exp(-d2 / (2 * sigma**2)) + 1e-6 * np.eye(len(xy))
    k = np.exp(-((xy - np.asarray(light)[:2]) ** 2).sum(-1) / (2 * sigma**2))
    return np.linalg.solve(kernel.T, k)


def stack_images(stack):
    peak = decoded_type(stack.bits)[1]
    return np.concatenate([band / peak for _, _, band in bands(stack)], axis=1).astype(np.float32)


def reference(data, quick, work):
    """Held-out PSNR of every basis (float64 fit) against Gaussian RBF interpolation of the images."""
    from .autobasis import loo_psnr

    cases = synthrti_cases(data, 2 if quick else None)
    cases += synth_case(work, "relume synth 8-bit", size=256 if quick else 512, lights=49, test_lights=12)
    rows = []
    for name, stack_dir, test_dir in cases:
        stack = open_stack(stack_dir)
        images = stack_images(stack)
        lights, truth = held_out(test_dir)
        mask = truth_mask(stack_dir, stack)
        rbf = held_out_psnr(lambda l: np.tensordot(rbf_weights(stack.lights, l), images, 1), lights, truth, mask)
        fits = []
        for basis in map(get_basis, BASES):
            planes = float_fit(stack, basis)
            fits.append(held_out_psnr(lambda l: relight(planes, basis, l), lights, truth, mask))
        rows.append((name, "held-out", f"{rbf:.2f}", *(f"{v:.2f}" for v in fits)))
    icon = os.path.join(data, "neuralrti-icon")
    if os.path.isdir(icon):
        stack = open_stack(icon)
        images = stack_images(stack)
        picked = range(0, stack.count, 9 if quick else 4)
        rbf = statistics.mean(psnr(np.clip(np.tensordot(rbf_weights(np.delete(stack.lights, i, 0), stack.lights[i]),
                                                        np.delete(images, i, 0), 1), 0, 1), images[i])
                              for i in picked)
        flat = images.reshape(stack.count, -1, images.shape[-1]).astype(np.float64)
        fits = [loo_psnr(flat, get_basis(b), stack.lights, list(picked)) for b in BASES]
        rows.append(("neuralrti icon (real)", f"leave-one-out, {len(picked)} of {stack.count}", f"{rbf:.2f}",
                     *(f"{v:.2f}" for v in fits)))
    return table(("stack", "lights held out", "RBF reference", *BASES), rows)


def auto(data, quick, work):
    """Bytes saved by --basis auto at 40 and 35 dB against the default hsh3, and what it costs in dB."""
    cases = synthrti_cases(data, 3 if quick else None)
    cases += synth_case(work, "relume synth 8-bit", size=256 if quick else 512, lights=49, test_lights=12)
    rows = []
    for name, stack_dir, test_dir in cases:
        fixed = {b: built_row(stack_dir, test_dir, Options(basis=b), work) for b in ("hsh3", "hsh4")}
        row = [name] + [f"{r.db:.2f} / {r.bpp:.1f}" for r in fixed.values()]
        for target in (40, 35):
            r = built_row(stack_dir, test_dir, Options(basis="auto", target_psnr=target), work)
            row += [r.basis, f"{r.db:.2f} / {r.bpp:.1f}"] + [_saving(r.bpp, f.bpp) for f in fixed.values()]
        rows.append(row)
    header = ["stack", "hsh3 dB / bits/px", "hsh4 dB / bits/px"]
    for target in (40, 35):
        header += [f"auto {target}: basis", "dB / bits/px", "bytes vs hsh3", "bytes vs hsh4"]
    return table(header, rows)


def tile_auto(data, quick, work):
    """Whether choosing the basis per tile would pay: the images a per-tile
    choice needs (each tile the first candidate that meets the target at
    leave-one-out lights on its own pixels) against the per-face choice."""
    from .autobasis import BUILD_MARGIN_DB, CANDIDATES, sample_mask, loo_psnr, sample_stack

    cases = synthrti_cases(data, 3 if quick else None)
    cases += synth_case(work, "relume synth 8-bit", size=512, lights=49, test_lights=1)
    icon = os.path.join(data, "neuralrti-icon")
    if os.path.isdir(icon):
        cases.append(("neuralrti icon (real)", icon, None))
    tile = 128
    rows = []
    for name, stack_dir, _ in cases:
        stack = open_stack(stack_dir)
        samples, stride = sample_stack(stack)
        inside = sample_mask(samples, None, stride)
        step = max(1, tile // stride)
        for target in (40, 35):
            def first(part):
                for basis in CANDIDATES:
                    if loo_psnr(part, get_basis(basis), stack.lights) >= target + BUILD_MARGIN_DB:
                        return basis
                return CANDIDATES[-1]

            whole = first(samples[:, inside])
            chosen = []
            for y in range(0, samples.shape[1], step):
                for x in range(0, samples.shape[2], step):
                    part = samples[:, y : y + step, x : x + step][:, inside[y : y + step, x : x + step]]
                    if part.shape[1] >= 16:
                        chosen.append(first(part))
            images = {b: get_basis(b).images for b in CANDIDATES}
            mean = statistics.mean(images[b] for b in chosen)
            mix = ", ".join(f"{b} {chosen.count(b)}" for b in CANDIDATES if chosen.count(b))
            rows.append((name, target, f"{whole} ({images[whole]})", mix, f"{mean:.1f}",
                         f"{100 * (1 - mean / images[whole]):.0f} %"))
    return (f"tiles of {tile} px on the object; images per tile: hsh1 1, lptm 3, hsh2 4, ptm 6, hsh3 9, hsh4 16\n\n"
            + table(("stack", "target dB", "per face (images)", "per tile: tiles per basis", "images per tile",
                     "fewer images per tile"), rows))


def _saving(bpp, reference):
    change = round(100 * (bpp / reference - 1))
    return f"{change:+d} %" if change else "same"


def masking(data, quick, work):
    """Bytes and tiles that the object's mask saves (tiles wholly outside it are not written)."""
    cases = []
    for size in ((512,) if quick else (512, 2048)):
        folder = os.path.join(work, f"mask-synth-{size}")
        synth(folder, SynthOptions(size=size, lights=25, test_lights=1, format="jpg", shadows=False))
        cases.append((f"relume synth {size}x{size}", folder))
    cases += [(name, dome) for name, dome, _ in synthrti_cases(data, 1)]
    icon = os.path.join(data, "neuralrti-icon")
    if os.path.isdir(icon):
        cases.append(("neuralrti icon (real)", icon))
    rows = []
    for name, folder in cases:
        result = {}
        for mask in ("none", "auto"):
            face_dir = os.path.join(work, "mask.face")
            info = build(folder, face_dir, Options(mask=mask))
            tiles = sum(row.count("1") for level in info["relume"]["levels"] for row in level["tiles"])
            result[mask] = (tiles, disk_bytes(face_dir), info["relume"]["mask"]["coverage"])
            shutil.rmtree(face_dir)
        (t0, b0, _), (t1, b1, coverage) = result["none"], result["auto"]
        rows.append((name, f"{100 * coverage:.0f} %", f"{t0} -> {t1}", f"{b0:,} -> {b1:,}", f"{100 * (1 - b1 / b0):.0f} %"))
    return table(("stack", "auto mask covers", "tile positions stored", "bytes", "saved"), rows)


def image_contributions(face):
    """(images,) the most each relight image can move a relit value, in 8-bit output steps
    (an image under half a step carries nothing)."""
    return image_steps(face.basis, face.layers["relight"].scale, face.theta_max)


def planes(data, quick, work):
    """Which stored images carry nothing, and so are left out (constants in the manifest)."""
    cases = synthrti_cases(data, 2 if quick else None)
    cases += synth_case(work, "relume synth", size=256, lights=49, test_lights=1)
    still = synth_case(work, "relume synth, light-independent", size=256, lights=49, test_lights=1)
    for name in sorted(f for f in os.listdir(still[0][1]) if f.endswith(".png"))[1:]:
        shutil.copy(os.path.join(still[0][1], "image001.png"), os.path.join(still[0][1], name))
    rows = []
    for name, stack_dir, _ in cases + still:
        for basis in ("hsh3", "hsh4", "lptm"):
            face_dir = os.path.join(work, "planes.face")
            build(stack_dir, face_dir, Options(basis=basis))
            face = read_face(face_dir)
            kept = [j for j, image in enumerate(face.layers["relight"].images) if image not in face.layers["relight"].constant]
            steps = image_contributions(face)[kept]
            shutil.rmtree(face_dir)
            left = len(face.layers["relight"].constant)
            rows.append((name, basis, len(kept) + left, f"{steps.min():.1f}", left,
                         f"{100 * left / (len(kept) + left):.0f} %"))
    sample = os.path.join(data, "openlime-hsh-sample")
    if os.path.isdir(sample):
        steps = image_contributions(read_face(sample))
        rows.append(("OpenLIME sample (Relight)", "hsh3", len(steps), f"{steps.min():.1f}", int((steps < 0.5).sum()),
                     "(not ours)"))
    return table(("face", "basis", "images", "weakest stored image, most 8-bit steps it moves", "images left out",
                  "tile requests saved"), rows)


def preparing(quick, work):
    """Lights and alignment of ``relume prepare`` against synthetic truth, and its time (``benchprepare``)."""
    from .benchprepare import preparing as tables

    return tables(quick, work)


def field_files(quick, work):
    """Faces written as .rti and .ptm and read back: round-trip PSNR and bytes."""
    from .formats import open_coefficients
    from .export import export
    from .render import render, render_coefficients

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


def serving(quick, work):
    """Requests/s and latency of ``relume serve`` under load (``benchserve``)."""
    from .benchserve import serving as tables

    return tables(quick, work)


@contextmanager
def workdir():
    folder = tempfile.mkdtemp(prefix="relume-bench-")
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def write_plots(points, folder):
    """Error against build time and against bytes per pixel, one PNG each (matplotlib, optional)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("relume bench: --plots needs matplotlib (pip install 'relume[plots]')", file=sys.stderr)
        return []
    os.makedirs(folder, exist_ok=True)
    written = []
    markers = dict(zip(BASES, "o^sDvP"))
    shown = [p for p in points if p["format"] == "auto"]  # the default tile format of each basis
    stacks = list(dict.fromkeys(p["stack"] for p in shown))
    colours = dict(zip(stacks, plt.cm.tab10.colors))
    for key, label, name in (("seconds", "build time (s)", "error-vs-build-time.png"),
                             ("bpp", "bits per pixel on disk", "error-vs-bytes.png")):
        figure, axes = plt.subplots(figsize=(7.5, 4.8), dpi=120)
        for p in shown:
            axes.plot(p[key], p["db"], markers[p["basis"]], color=colours[p["stack"]], markersize=6)
        for stack in stacks:
            axes.plot([], [], "o", color=colours[stack], label=stack)
        for basis, marker in markers.items():
            axes.plot([], [], marker, color="grey", label=basis)
        axes.set_xlabel(label)
        axes.set_ylabel("held-out PSNR of the built face (dB)")
        axes.set_xscale("log")
        axes.grid(alpha=0.3)
        axes.legend(fontsize=7, ncol=2, loc="lower right")
        figure.tight_layout()
        figure.savefig(os.path.join(folder, name))
        plt.close(figure)
        written.append(os.path.join(folder, name))
    with open(os.path.join(folder, "accuracy-points.json"), "w") as f:
        json.dump(points, f, indent=1)
    return written


def run(quick=False, data=None, only=None, plots=None):
    """Run the chosen sections and print their tables as Markdown; with ``plots``
    (a folder), also draw the accuracy section's points there."""
    data = data or default_data()
    points = []
    sections = {"accuracy": lambda w: accuracy(data, quick, w, points), "normals": lambda w: normals(data, quick, w),
                "speed": lambda w: speed(quick, w), "memory": lambda w: memory(quick, w),
                "sizes": lambda w: sizes(quick, w), "reference": lambda w: reference(data, quick, w),
                "auto": lambda w: auto(data, quick, w), "mask": lambda w: masking(data, quick, w),
                "planes": lambda w: planes(data, quick, w), "prepare": lambda w: preparing(quick, w),
                "tiles": lambda w: tile_auto(data, quick, w),
                "files": lambda w: field_files(quick, w),
                "serve": lambda w: serving(quick, w)}
    out = [f"relume bench{' --quick' if quick else ''}, {time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores"]
    for name, section in sections.items():
        if only and name not in only:
            continue
        with workdir() as work:
            out.append(f"\n### {name}\n\n{section(work)}")
        print(out[-1], flush=True)
    if plots and points:
        for path in write_plots(points, plots):
            print(f"\nplot: {path}", flush=True)
    return "\n".join(out)
