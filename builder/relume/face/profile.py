"""Appearance profiles: how one point of a surface (or the mean of a disc around it) reflects light
from every direction, sampled on a regular (lx, ly) grid over the hemisphere. From a stack, its
captured samples interpolated by Gaussian radial basis functions over (lx, ly), as the multispectral
RTI literature does; from a face, the face's own relighting rule. Plotted with matplotlib (a colour
scale, axes, the captured lights as dots) and written as CSV."""

import csv
import os

import numpy as np

from ..core.atomic import file_beside
from ..core.errors import InputError
from ..core.imageio import RowReader, decoded_type
from ..fit.solve import LUMA
from .manifest import read_face
from .render import read_level, shade

GRID = 65  # samples across lx, and across ly


def grid_lights(count=GRID):
    """(lx, ly) axes (count,) and (count, count, 3) unit lights, NaN outside the unit disc; rows go up in ly."""
    axis = np.linspace(-1, 1, count)
    lx, ly = np.meshgrid(axis, axis)
    lz2 = 1 - lx**2 - ly**2
    lights = np.stack([lx, ly, np.sqrt(np.where(lz2 >= 0, lz2, np.nan))], -1)
    return axis, lights


def rbf_weights(lights, queries, sigma=None):
    """(M, N) weights over N captured lights that Gaussian radial-basis interpolation in (lx, ly) gives
    M query lights; ``sigma`` defaults to the lights' mean nearest-neighbour distance."""
    xy = np.asarray(lights, np.float64)[:, :2]
    d2 = ((xy[:, None] - xy[None]) ** 2).sum(-1)
    if sigma is None:
        sigma = float(np.sqrt(np.where(d2 > 0, d2, np.inf).min(axis=1)).mean())
    kernel = np.exp(-d2 / (2 * sigma**2)) + 1e-6 * np.eye(len(xy))
    near = np.exp(-((np.atleast_2d(queries)[:, None, :2] - xy[None]) ** 2).sum(-1) / (2 * sigma**2))
    return np.linalg.solve(kernel.T, near.T).T


def disc(width, height, x, y, radius, where):
    """(rows slice, cols slice, (h, w) bool) of the pixels within ``radius`` of (x, y); InputError
    naming ``where`` if the point is outside the image."""
    if not (0 <= x < width and 0 <= y < height):
        raise InputError(where, f"--at {x:g} {y:g} is outside the {width}x{height} image")
    x0, x1 = max(0, int(np.floor(x - radius))), min(width, int(np.floor(x + radius)) + 1)
    y0, y1 = max(0, int(np.floor(y - radius))), min(height, int(np.floor(y + radius)) + 1)
    yy, xx = np.mgrid[y0:y1, x0:x1]
    inside = (xx - np.floor(x)) ** 2 + (yy - np.floor(y)) ** 2 <= radius**2
    return slice(y0, y1), slice(x0, x1), inside


def stack_samples(stack, x, y, radius=0.0):
    """(N, C) the stack's values (0-1, its encoding) at a pixel, or their mean over a disc."""
    rows, cols, inside = disc(stack.width, stack.height, x, y, radius, stack.lp_path)
    dtype, peak = decoded_type(stack.bits)
    samples = []
    for path in stack.paths:
        reader = RowReader(path)
        try:
            band = reader.rows(rows.start, rows.stop, stack.channels, dtype)[:, cols]
        finally:
            reader.close()
        samples.append(band[inside].mean(axis=0) / peak)
    return np.array(samples, np.float64)


def stack_profile(stack, x, y, radius=0.0, count=GRID):
    """(count, count, C) the interpolated profile of a stack's point (NaN outside the hemisphere)."""
    _, lights = grid_lights(count)
    inside = np.isfinite(lights[..., 2])
    out = np.full(lights.shape[:2] + (stack.channels,), np.nan)
    out[inside] = rbf_weights(stack.lights, lights[inside]) @ stack_samples(stack, x, y, radius)
    return out


def face_profile(face, x, y, radius=0.0, count=GRID):
    """(count, count, 3) the profile of a face's point by its own relighting rule, the mean of the
    disc's relit pixels (NaN outside the hemisphere); only the tiles under the disc are read."""
    layer = face.layers["relight"]
    rows, cols, inside = disc(face.width, face.height, x, y, radius, face.path)
    texels, covered = read_level(face, "relight", within=(cols.start, rows.start, cols.stop, rows.stop))
    if not covered[rows, cols][inside].any():
        raise InputError(face.path, f"--at {x:g} {y:g} has no stored tile (it is background)")
    pick = (texels[rows, cols][inside & covered[rows, cols]].astype(np.float32) / 255)[:, None]  # (D, 1, P)
    _, lights = grid_lights(count)
    out = np.full(lights.shape[:2] + (3,), np.nan)
    for i, j in zip(*np.nonzero(np.isfinite(lights[..., 2]))):
        out[i, j] = shade(pick, layer.scale, layer.bias, layer.basis, lights[i, j], face.theta_max).mean(axis=(0, 1))
    return out


def profiles_of(source, points, radius=0.0):
    """([profile (GRID, GRID, C)] of each (x, y) of ``points``, captured lights (N, 3) or None) of a
    stack or a face folder, opened once."""
    from ..fit.stack import developed, open_stack

    if os.path.isdir(source) and os.path.exists(os.path.join(source, "info.json")):
        face = read_face(source)
        return [face_profile(face, x, y, radius) for x, y in points], None
    with developed(open_stack(source)) as stack:
        return [stack_profile(stack, x, y, radius) for x, y in points], stack.lights


def write_csv(path, profiles):
    """One row per sampled light inside the hemisphere: lx, ly, then each profile's channels."""
    axis, lights = grid_lights(len(profiles[0]))
    channels = "rgb" if profiles[0].shape[-1] == 3 else ("grey",)
    names = [f"{p}{c}" for p in (["", ] if len(profiles) == 1 else ["a_", "b_"]) for c in channels]
    with file_beside(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as f:
        out = csv.writer(f)
        out.writerow(["lx", "ly", *names])
        for i, j in zip(*np.nonzero(np.isfinite(lights[..., 2]))):
            out.writerow([f"{lights[i, j, 0]:.4f}", f"{lights[i, j, 1]:.4f}",
                          *(f"{v:.6f}" for p in profiles for v in p[i, j])])


def luminance(profile):
    return profile[..., 0] if profile.shape[-1] == 1 else profile @ LUMA.astype(np.float64)


def plot(path, profiles, titles, captured=None):
    """A PNG of each profile's luminance over (lx, ly) with its colour scale, and with two profiles
    their difference; ``captured``: (N, 3) lights drawn as dots."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown = [luminance(p) for p in profiles]
    panels = [(s, t, "magma", (0, np.nanmax(shown))) for s, t in zip(shown, titles)]
    if len(shown) == 2:
        difference = shown[0] - shown[1]
        top = float(np.nanmax(np.abs(difference))) or 1.0
        panels.append((difference, f"{titles[0]} minus {titles[1]}", "RdBu_r", (-top, top)))
    figure, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2), dpi=110, squeeze=False)
    for ax, (values, title, cmap, (low, high)) in zip(axes[0], panels):
        image = ax.imshow(values, extent=(-1, 1, -1, 1), origin="lower", cmap=cmap, vmin=low, vmax=high)
        ax.add_patch(plt.Circle((0, 0), 1, fill=False, color="0.5", linewidth=0.8))
        if captured is not None:
            ax.plot(captured[:, 0], captured[:, 1], ".", color="cyan", markersize=3, label="captured lights")
        ax.set(title=title, xlabel="lx", ylabel="ly", xlim=(-1.05, 1.05), ylim=(-1.05, 1.05), aspect="equal")
        figure.colorbar(image, ax=ax, fraction=0.046, pad=0.04, label="luminance (0-1)")
    figure.tight_layout()
    with file_beside(path) as tmp:
        figure.savefig(tmp, format="png")
    plt.close(figure)
