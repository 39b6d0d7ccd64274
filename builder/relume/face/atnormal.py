"""A face relit at each pixel's own normal, as ``diffuse-gain`` needs it.

The light then changes from pixel to pixel, so the basis cannot be folded
into one set of uniforms per frame. Instead the shader's uniforms
(``uniforms.shader_uniforms``) are tabled once per face at the nodes of a grid
over the hemisphere, Relight's rotated octahedral map (``bases.octahedral``),
and each pixel relights its texels at the four nodes around its normal and
blends them bilinearly. One table serves every basis; a bilinear (bln) face
takes its own grid, where the blend is exact. The viewer uploads the same
numbers as a float texture (web/viewer/atnormal.js); ``relit_at_normals``
is the shader's arithmetic on them.
"""

import numpy as np

from ..core.bases import octahedral, octahedral_nodes
from .uniforms import shader_uniforms

BAND = 64  # rows at a time: a band's table rows are (64, W, planes + 1, 3) floats per corner
GRID = 33  # nodes per side: HSH order 3 and rbf faces within 1.5/255 of exact at the normal, mean 0.2/255


def grid_size(basis):
    """Nodes per side of ``basis``' table: a bilinear basis' own resolution, else GRID."""
    return getattr(basis, "resolution", None) or GRID


def uniform_table(basis, scale, bias, theta_max):
    """(grid * grid, 3 * images + 1, 3) float32: per node (x + y * grid) the
    columns of each image's 3x3 matrix M_j (row 3j + input channel), then the
    bias: the texels of the viewer's table texture (RGB, one row per node)."""
    matrices, offsets = shader_uniforms(basis, scale, bias, octahedral_nodes(grid_size(basis)), theta_max)
    return np.concatenate([matrices.reshape(len(offsets), -1, 3), offsets[:, None]], axis=1)


def corners(normals, grid):
    """The four nodes around each normal (its z taken as positive) and their
    bilinear weights: (indices (4, H, W) int, weights (4, H, W) float32), as the shader takes them."""
    flat = normals.reshape(-1, 3).astype(np.float64)
    upper = np.column_stack([flat[:, :2], np.abs(flat[:, 2])])
    upper /= np.maximum(np.abs(upper).sum(axis=1, keepdims=True), 1e-6)
    at = octahedral(upper, grid).reshape(normals.shape[:2] + (2,))
    low = np.clip(np.floor(at), 0, grid - 2).astype(np.int64)
    f = (at - low).astype(np.float32)
    (x0, y0), (fx, fy) = np.moveaxis(low, -1, 0), np.moveaxis(f, -1, 0)
    index = [(y0 + dy) * grid + x0 + dx for dy in (0, 1) for dx in (0, 1)]
    weight = [(fy if dy else 1 - fy) * (fx if dx else 1 - fx) for dy in (0, 1) for dx in (0, 1)]
    return np.stack(index), np.stack(weight)


def relit_at_normals(layer, texels, normals, theta_max):
    """(H, W, 3) float32: the relight ``layer``'s texels (H, W, P) in [0, 1]
    relit at each pixel's ``normals`` (H, W, 3, any length), through the table."""
    table = uniform_table(layer.basis, layer.scale, layer.bias, theta_max)
    grid = grid_size(layer.basis)
    planes = 3 * len(layer.images)
    out = np.zeros(texels.shape[:2] + (3,), np.float32)
    for y0 in range(0, len(texels), BAND):
        band = texels[y0 : y0 + BAND, :, :planes]
        index, weight = corners(normals[y0 : y0 + BAND], grid)
        for k in range(4):
            rows = table[index[k]]  # (h, W, planes + 1, 3)
            lit = np.einsum("hwp,hwpc->hwc", band, rows[..., :planes, :]) + rows[..., -1, :]
            out[y0 : y0 + BAND] += weight[k][..., None] * lit
    if layer.basis.colorspace == "lrgb":
        out *= texels[..., :3] * layer.scale[:3].astype(np.float32) + layer.bias[:3].astype(np.float32)
    return out
