"""The relight pass's uniforms for a light (or for many at once): the basis'
weight of every stored plane, folded into the dequantisation as the viewer
folds them before each frame (web/viewer/light.js)."""

import numpy as np

from ..core.bases import THETA_MAX


def plane_weights(basis, light, theta_max=THETA_MAX):
    """(3, P) weights over the stored relight planes for one light
    (``Basis.plane_weights``): output channel c = sum_p W[c, p] * plane_p,
    plus ``plane_offset``; for 'lrgb', times the colour planes 0..2."""
    return basis.plane_weights(np.asarray(light, np.float64)[None], theta_max)[0]


def plane_offset(basis, light):
    """(3,) constant colour of one light (a data-driven basis' mean, a ycc face's chroma centre; else 0)."""
    return basis.plane_offsets(np.asarray(light, np.float64)[None])[0]


def shader_uniforms(basis, scale, bias, light, theta_max):
    """The relight pass's uniforms for one light (3,), or for each of N (N, 3).

    Returns matrices (images, 3, 3) float32, M[j, c_in, c_out] (flattened in
    C order, GLSL's column-major mat3), and bias (3,) float32, such that
    colour = sum_j texel_j @ M[j] + bias (times the colour image for LRGB);
    for N lights, (N, images, 3, 3) and (N, 3).
    """
    lights = np.asarray(light, np.float64)
    many = lights.reshape(-1, 3)
    w = basis.plane_weights(many, theta_max)  # (N, 3 outputs, P planes)
    ws = w * np.asarray(scale)
    matrices = ws.reshape(len(many), 3, -1, 3).transpose(0, 2, 3, 1).astype(np.float32)
    offsets = (w @ np.asarray(bias) + basis.plane_offsets(many)).astype(np.float32)
    return (matrices, offsets) if lights.ndim == 2 else (matrices[0], offsets[0])
