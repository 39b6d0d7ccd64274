"""``reference``: every basis (float64 fit) against two interpolations of the
captured images themselves: a global Gaussian RBF over every light, and the
multispectral RTI literature's local one (Gaussian kernels of radius R over
the five captured lights nearest the query, a small system solved per
query), at the radius that does best."""

import os
import statistics

import numpy as np

from ..core.bases import get_basis
from ..core.imageio import decoded_type
from ..face.profile import rbf_weights
from ..face.render import relight
from ..fit.stack import bands, open_stack
from .common import BASES, Section, float_fit, held_out, held_out_cases, table, truth_mask
from .metrics import held_out_psnr, psnr


RADII = (0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)  # R in (lx, ly) units, for the local interpolation
NEAREST = 5


def local_rbf(lights, light, radius, count=NEAREST):
    """(indices, weights) that the local interpolation gives a new light: the
    ``count`` captured lights nearest it in (lx, ly), weighted by solving the
    Gaussian system exp(-(d / radius)^2) among them."""
    xy, query = lights[:, :2], np.asarray(light)[:2]
    distance = np.linalg.norm(xy - query, axis=1)
    near = np.argsort(distance)[:count]
    points = xy[near]
    kernel = np.exp(-((points[:, None] - points[None]) ** 2).sum(-1) / radius**2) + 1e-9 * np.eye(len(near))
    return near, np.linalg.solve(kernel, np.exp(-((distance[near] / radius) ** 2)))


def local_relit(images, lights, light, radius):
    near, weights = local_rbf(lights, light, radius)
    return np.tensordot(weights, images[near], 1)


def best_local(score):
    """(best PSNR, its radius) of ``score(radius)`` over ``RADII``."""
    return max((score(r), r) for r in RADII)


def stack_images(stack):
    peak = decoded_type(stack.bits)[1]
    return np.concatenate([band / peak for _, _, band in bands(stack)], axis=1).astype(np.float32)


def reference(ctx):
    """Held-out PSNR of every basis (float64 fit) against the two interpolations of the captured images."""
    from ..fit.autobasis import loo_psnr

    data, quick = ctx.data, ctx.quick
    cases = held_out_cases(ctx, 2)
    rows = []
    for name, stack_dir, test_dir in cases:
        stack = open_stack(stack_dir)
        images = stack_images(stack)
        lights, truth = held_out(test_dir)
        mask = truth_mask(stack_dir, stack)
        rbf = held_out_psnr(lambda l: np.tensordot(rbf_weights(stack.lights, l)[0], images, 1), lights, truth, mask)
        local, radius = best_local(lambda r: held_out_psnr(lambda l: local_relit(images, stack.lights, l, r),
                                                           lights, truth, mask))
        fits = []
        for basis in map(get_basis, BASES):
            planes = float_fit(stack, basis)
            fits.append(held_out_psnr(lambda l: relight(planes, basis, l), lights, truth, mask))
        rows.append((name, "held-out", f"{rbf:.2f}", f"{local:.2f} (R {radius:g})", *(f"{v:.2f}" for v in fits)))
    icon = os.path.join(data, "neuralrti-icon")
    if os.path.isdir(icon):
        stack = open_stack(icon)
        images = stack_images(stack)
        picked = range(0, stack.count, 9 if quick else 4)
        rbf = statistics.mean(psnr(np.clip(np.tensordot(rbf_weights(np.delete(stack.lights, i, 0), stack.lights[i])[0],
                                                        np.delete(images, i, 0), 1), 0, 1), images[i])
                              for i in picked)
        local, radius = best_local(lambda r: statistics.mean(
            psnr(np.clip(local_relit(np.delete(images, i, 0), np.delete(stack.lights, i, 0), stack.lights[i], r), 0, 1),
                 images[i]) for i in picked))
        flat = images.reshape(stack.count, -1, images.shape[-1]).astype(np.float64)
        fits = [loo_psnr(flat, get_basis(b), stack.lights, list(picked)) for b in BASES]
        rows.append(("neuralrti icon (real)", f"leave-one-out, {len(picked)} of {stack.count}", f"{rbf:.2f}",
                     f"{local:.2f} (R {radius:g})", *(f"{v:.2f}" for v in fits)))
    return table(("stack", "lights held out", "global RBF, every light", f"local RBF, {NEAREST} nearest, best R",
                  *BASES), rows)


REFERENCE = Section("reference", reference, "every basis against interpolating the captured images, globally and locally")
