"""``speed``: build time against decode-only time, per stage, and one relit frame."""

import os
import statistics
import time

import numpy as np

from ..core.bases import get_basis
from ..make.build import build
from ..synth.stack import SynthOptions, synth
from .common import Section, decode_only, table


def speed(ctx):
    """Build time against decode-only time of the same 49-image JPEG stack.

    Two floors: decoding to bytes (the least any reader can do) and to float
    (what ``read_image`` returns by default). Runs interleave, medians."""
    quick, work = ctx.quick, ctx.work
    size = 512 if quick else 1024
    folder = os.path.join(work, "speed")
    synth(folder, SynthOptions(size=size, lights=49, format="jpg", shadows=False, test_lights=1))
    runs = 3 if quick else 5
    to_bytes, to_float, built, stages = [], [], [], []
    for _ in range(runs):
        to_bytes.append(decode_only(folder))
        to_float.append(decode_only(folder, to_float=True))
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
    from ..face.render import shade

    basis = get_basis("hsh3")
    texels = np.random.default_rng(0).uniform(0, 1, (1080, 1920, 27)).astype(np.float32)
    scale, bias = np.full(27, 2.0), np.full(27, -1.0)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        shade(texels, scale, bias, basis, (0.3, 0.4, 0.866), 1.5)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


SPEED = Section("speed", speed, "build time against decode-only time (to bytes, to float), per stage")
