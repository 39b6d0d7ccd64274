"""What the sections of ``relume bench`` share: the registry's entry type,
Markdown tables, a scratch folder, the stacks measured (SynthRTI and
``relume synth``), held-out lights, the float64 fit, decode-only timing and
the accuracy plots."""

from contextlib import contextmanager
import json
import os
import shutil
import tempfile
import time
from typing import Callable, NamedTuple

import numpy as np

from ..core.imageio import decoded_type, read_image
from ..core.lights import read_lp
from ..core.paths import SHARED_DATA
from ..fit.solve import fit_band, solver
from ..fit.stack import bands, open_stack
from ..synth.stack import SynthOptions, synth

BASES = ("hsh1", "hsh2", "hsh3", "hsh4", "ptm", "lptm")


class Context(NamedTuple):
    """What a section is run with."""

    quick: bool  # the short run
    data: str  # the shared data folder (SynthRTI, the neuralrti icon, OpenLIME's samples)
    work: str  # a scratch folder of its own, removed after it
    points: list  # receives the accuracy section's points, for the plots


class Section(NamedTuple):
    """One entry of the registry: ``relume bench --only NAME``."""

    name: str
    function: Callable[[Context], str]  # the section's Markdown
    about: str  # one line, for --help


def default_data():
    return SHARED_DATA


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


@contextmanager
def workdir():
    folder = tempfile.mkdtemp(prefix="relume-bench-")
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def synthrti_cases(data, count=None):
    """[(name, Dome folder, Test folder)] of the first ``count`` SynthRTI materials (all by default)."""
    root = os.path.join(data, "synthrti-single-object1")
    if not os.path.isdir(root):
        return []
    return [(f"SynthRTI {m}", os.path.join(root, m, "Dome"), os.path.join(root, m, "Test"))
            for m in sorted(os.listdir(root))[:count]]


def held_out_cases(ctx, materials, bits=(8,)):
    """[(name, stack, Test folder)] with held-out lights: the SynthRTI materials
    (``materials`` of them with --quick, all without) and a ``relume synth``
    coin per bit depth (256 px with --quick, else 512; 49 lights, 12 held out)."""
    cases = synthrti_cases(ctx.data, materials if ctx.quick else None)
    for depth in bits:
        cases += synth_case(ctx.work, f"relume synth {depth}-bit", size=256 if ctx.quick else 512, lights=49,
                            bits=depth, test_lights=12)
    return cases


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


def held_out(test_dir):
    """(lights (T, 3), images list of (H, W, 3)) of a folder with a .lp."""
    lp = read_lp(os.path.join(test_dir, next(f for f in os.listdir(test_dir) if f.endswith(".lp"))))
    images = [read_image(os.path.join(test_dir, n))[..., :3] for n in lp.names]
    return lp.directions, images


def float_fit(stack, basis):
    """Coefficient planes fitted in float64 from the whole stack: (H, W, P)."""
    solve = solver(basis.weights(stack.lights), basis.name)
    solve.matrix = solve.matrix.astype(np.float64)
    peak = decoded_type(stack.bits)[1]
    rows = []
    for _, _, band in bands(stack):
        rows.append(fit_band(band, peak, basis, solve)[0])
    return np.concatenate(rows, axis=0)


def decode_only(stack_dir, to_float=False):
    """Seconds to decode every image of a stack with OpenImageIO, one by one, to bytes (or to float)."""
    dtype = np.float32 if to_float else np.uint8
    stack = open_stack(stack_dir)
    start = time.perf_counter()
    for path in stack.paths:
        read_image(path, 3, dtype)
    return time.perf_counter() - start


def write_plots(points, folder):
    """Error against build time and against bytes per pixel, one PNG each (matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(folder, exist_ok=True)
    written = []
    markers = dict(zip((*BASES, "rbf", "bln"), "o^sDvP*X"))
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
