"""``speed``: build time against decode-only time, per stage, and one relit frame."""

import os
import shutil
import statistics
import time

import numpy as np

from ..core.bases import get_basis
from ..make.build import Options, build
from ..synth.stack import SynthOptions, synth
from .common import Section, decode_only, table
from .memory import measured_build


_SEED_SECONDS = {}  # quick -> seconds of the seed-size face's build, once measured in this process


def speed(ctx):
    """Build time against decode-only time of a 49-image JPEG stack and of a seed-size one
    (260 x 2240x2240, as the museum's; 260 x 1024x1024 with --quick).

    Two floors: decoding to bytes (the least any reader can do) and to float
    (what ``read_image`` returns by default). Runs interleave, medians; the
    peak memory is one more build's, in a child process."""
    quick, work = ctx.quick, ctx.work
    stacks = ((49, 512), (260, 1024)) if quick else ((49, 1024), (260, 2240))
    rows, splits = [], []
    for count, size in stacks:
        folder = os.path.join(work, f"speed-{count}-{size}")
        synth(folder, SynthOptions(size=size, lights=count, format="jpg", shadows=False, test_lights=1))
        runs = 3 if quick or count > 49 else 5
        d8, df, b, stages = _interleaved(folder, os.path.join(work, "speed.face"), runs)
        peak = measured_build(folder, os.path.join(work, "speed.face"), "hsh3")[1]
        if count == stacks[-1][0]:
            _SEED_SECONDS[quick] = b
        rows.append((f"{count} x {size}x{size} JPEG", runs, f"{d8:.3f}", f"{df:.3f}", f"{b:.3f}", f"{b / d8:.2f}",
                     f"{b / df:.2f}", f"{peak:.0f}"))
        splits.append((f"{count} x {size}", stages))
        shutil.rmtree(folder)
    split = [(stage, *(f"{statistics.median(s[stage] for s in stages):.3f}" for _, stages in splits))
             for stage in splits[0][1][0]]
    split.append(("(relight one 1920x1080 frame in the numpy renderer, hsh3)", f"{frame_time():.3f}", ""))
    return (table(("stack (hsh3)", "runs", "decode to bytes s", "decode to float s", "build s", "build / bytes",
                   "build / float", "peak RSS MiB"), rows)
            + "\n\nMedian seconds per stage of the build:\n\n" + table(("stage", *(n for n, _ in splits)), split))


def _interleaved(folder, out, runs):
    """Medians of decoding to bytes, to float and building (hsh3), runs interleaved, and each build's stages."""
    to_bytes, to_float, built, stages = [], [], [], []
    for _ in range(runs):
        to_bytes.append(decode_only(folder))
        to_float.append(decode_only(folder, to_float=True))
        stages.append({})
        start = time.perf_counter()
        build(folder, out, Options(basis="hsh3"), timings=stages[-1])
        built.append(time.perf_counter() - start)
    return (*(statistics.median(v) for v in (to_bytes, to_float, built)), stages)


def seed_face_seconds(ctx):
    """Seconds to build a seed-size face (260 x 2240x2240 JPEG, hsh3): ``speed``'s measure when it ran
    in this process, else one build; with --quick a 260 x 1024x1024 face's, scaled by the pixels."""
    if ctx.quick not in _SEED_SECONDS:
        size = 1024 if ctx.quick else 2240
        folder = os.path.join(ctx.work, "seed")
        synth(folder, SynthOptions(size=size, lights=260, format="jpg", shadows=False, test_lights=1))
        start = time.perf_counter()
        build(folder, os.path.join(ctx.work, "seed.face"), Options(basis="hsh3"))
        _SEED_SECONDS[ctx.quick] = time.perf_counter() - start
        shutil.rmtree(folder)
    return _SEED_SECONDS[ctx.quick] * (2240 / 1024) ** 2 if ctx.quick else _SEED_SECONDS[ctx.quick]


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


SPEED = Section("speed", speed, "build time against decode-only time (to bytes, to float), per stage, and peak memory")
