"""``normals``: derived normals against ground truth."""

import os

import numpy as np

from ..core.imageio import decoded_type, read_image
from ..fit.derive import band_surface
from ..fit.stack import bands, open_stack
from ..synth.stack import SynthOptions, synth
from .common import Section, synthrti_cases, table
from .metrics import angular_error


def normals(ctx):
    """Angular error (degrees) of derived normals against ground truth:
    ``relume synth`` coins under three light sets, and SynthRTI's normal maps."""
    data, quick, work = ctx.data, ctx.quick, ctx.work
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


NORMALS = Section("normals", normals, "angular error of derived normals against synthetic and SynthRTI truth")
