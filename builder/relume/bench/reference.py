"""``reference``: every basis (float64 fit) against a Gaussian RBF interpolation of the images."""

import os
import statistics

import numpy as np

from ..core.bases import get_basis
from ..core.imageio import decoded_type
from ..face.render import relight
from ..fit.stack import bands, open_stack
from .common import BASES, Section, float_fit, held_out, synth_case, synthrti_cases, table, truth_mask
from .metrics import held_out_psnr, psnr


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


def reference(ctx):
    """Held-out PSNR of every basis (float64 fit) against Gaussian RBF interpolation of the images."""
    from ..fit.autobasis import loo_psnr

    data, quick, work = ctx.data, ctx.quick, ctx.work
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


REFERENCE = Section("reference", reference, "every basis, fitted in float64, against a Gaussian RBF interpolation")
