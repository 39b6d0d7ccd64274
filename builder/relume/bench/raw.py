"""``raw``: camera RAW developed and built, against LibRaw's own decode and the 16-bit PNG twin.

Speed: a stack of synthetic DNGs the size of a camera's photographs, developed by Relume (LibRaw,
sRGB encoding, the TIFF written) one and two at a time, beside LibRaw's decode alone (the floor),
seconds per RAW megapixel, runs interleaved, medians. Accuracy: a ``relume synth`` coin as DNGs and
as 16-bit PNGs, each built, relit at held-out lights, per demosaic. Measurements, not tests.
"""

import os
import shutil
import statistics
import time

import cv2
import numpy as np

from ..core.camera_raw import DEFAULT_DEMOSAIC, DEMOSAICS, Development, develop, linear16
from ..make.build import Options
from ..synth.camera_raw import write_dng
from ..synth.stack import SynthOptions, make_coin, render_coin, synth
from .accuracy import built_row
from .common import Section, table


def raw(ctx):
    return "\n\n".join([developing(ctx), twins(ctx)])


def developing(ctx):
    """Seconds per RAW megapixel: LibRaw's decode alone, Relume's development with 1 and 2 jobs, each demosaic."""
    (width, height), count, runs = ((1500, 1000), 6, 3) if ctx.quick else ((3000, 2000), 16, 3)
    paths = _camera_stack(ctx.work, width, height, count)
    mpx = width * height * count / 1e6
    rows = []
    for name in (DEFAULT_DEMOSAIC,) + tuple(d for d in DEMOSAICS if d != DEFAULT_DEMOSAIC):
        development = Development(demosaic=name)
        times = {"libraw": [], "1 job": [], "2 jobs": []}
        for run in range(runs if name == DEFAULT_DEMOSAIC else 1):
            times["libraw"].append(_timed(lambda: [linear16(p, development) for p in paths]))
            for jobs in (1, 2):
                folder = os.path.join(ctx.work, f"developed-{name}-{run}-{jobs}")
                os.makedirs(folder)
                times[f"{jobs} job{'s' if jobs > 1 else ''}"].append(
                    _timed(lambda: develop(paths, folder, (width, height), development, jobs)))
                shutil.rmtree(folder)  # 0.6 GB a run at full size
        floor, one, two = (statistics.median(times[k]) / mpx for k in ("libraw", "1 job", "2 jobs"))
        rows.append([name + (" (default)" if name == DEFAULT_DEMOSAIC else ""), f"{floor:.3f}", f"{one:.3f}",
                     f"{two:.3f}", f"{two / floor:.2f}"])
    return (f"Developing camera RAW: {count} DNGs of {width}x{height} (12-bit RGGB), seconds per RAW megapixel "
            f"(the default demosaic: median of {runs} interleaved runs, the others: one); LibRaw's decode is "
            "rawpy's postprocess alone with Relume's settings, one photograph after another\n\n"
            + table(("demosaic", "LibRaw decode s/Mpx", "Relume, 1 job", "Relume, 2 jobs", "2 jobs / LibRaw"), rows))


def twins(ctx):
    """Held-out PSNR of a DNG stack's face against its 16-bit PNG twin's, per demosaic, and the build times."""
    size, lights = (256, 25) if ctx.quick else (512, 49)
    stacks = {}
    for kind, options in (("png", SynthOptions(size=size, lights=lights, bits=16)),
                          ("dng", SynthOptions(size=size, lights=lights, format="dng"))):
        stacks[kind] = synth(os.path.join(ctx.work, f"twin-{kind}"), options)
    rows, png = [], None
    for kind, demosaic in [("png", None)] + [("dng", d) for d in DEMOSAICS]:
        options = Options(basis="hsh3", development=Development(demosaic=demosaic or DEFAULT_DEMOSAIC))
        row = built_row(stacks[kind], os.path.join(stacks[kind], "Test"), options, ctx.work)
        png = png or row
        rows.append(["16-bit PNG" if kind == "png" else f"DNG, {demosaic}", f"{row.db:.2f}",
                     f"{row.seconds / png.seconds:.2f}"])
    return (f"A `relume synth` coin ({size} px, {lights} lights) as 16-bit PNGs and as DNGs (12-bit RGGB, black "
            "256, the synthetic camera's matrix and white balance), each built with hsh3: PSNR dB at 12 held-out "
            "lights on the coin, and the build's time against the PNG build's (one run each)\n\n"
            + table(("stack", "held-out PSNR dB", "build time / PNG's"), rows))


def _camera_stack(work, width, height, count):
    """``count`` DNGs of a coin under lights around the dome, the coin resized to the camera's frame."""
    coin = make_coin(1024)
    paths = []
    for k in range(count):
        angle = 2 * np.pi * k / count
        light = np.array([0.6 * np.cos(angle), 0.6 * np.sin(angle), 0.8])
        frame = cv2.resize(render_coin(coin, light), (width, height), interpolation=cv2.INTER_LINEAR)
        paths.append(os.path.join(work, f"photo{k:03d}.dng"))
        write_dng(paths[-1], frame)
    return paths


def _timed(work):
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


RAW = Section("raw", raw, "camera RAW: seconds per megapixel developed against LibRaw's decode, DNG against PNG twins")
