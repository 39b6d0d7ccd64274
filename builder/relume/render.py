"""Relighting: the numpy reference of what the shader draws.

``plane_weights`` turns a light into one weight per stored plane and output
channel (the uniforms the shader gets); ``relight`` applies them to
dequantised planes. ``relume render`` reads a level back from its tiles and
relights it with exactly the shader's arithmetic: bytes / 255, times
(weight * scale), plus the summed (weight * bias), clamped, rounded to 8 bit.
"""

import numpy as np

from .bases import THETA_MAX
from .errors import InputError
from .tiles import read_tile, tile_box, tile_path

MODES = ("relight", "normals", "albedo")


def plane_weights(basis, light, theta_max=THETA_MAX):
    """(3, P) weights over the stored relight planes for one light.

    For 'rgb' bases, output channel c = sum_p W[c, p] * plane_p. For 'lrgb'
    the luminance weights sit in every row over planes 3..P and the colour
    planes 0..2 get zero: the caller multiplies by the colour (``relight``).
    """
    w = basis.weights(np.asarray(light, np.float64)[None], theta_max)[0][list(basis.storage)]
    if basis.colorspace == "lrgb":
        out = np.zeros((3, 3 + basis.terms))
        out[:, 3:] = w
        return out
    out = np.zeros((3, 3 * basis.terms))
    for c in range(3):
        out[c, c::3] = w
    return out


def relight(planes, basis, light, theta_max=THETA_MAX):
    """(H, W, 3) float32 relit image from (H, W, P) coefficient planes (unclamped)."""
    weights = plane_weights(basis, light, theta_max).astype(np.float32)
    out = planes @ weights.T
    if basis.colorspace == "lrgb":
        out = out * planes[..., :3]
    return out


def read_level(face, layer_name, number=None):
    """Bytes of a layer's images at one level, assembled from tiles.

    Returns (H, W, 3 * images) uint8 and an (H, W) bool map of the pixels
    covered by a present tile.
    """
    level = face.level(number)
    layer = face.layers[layer_name]
    out = np.zeros((level.height, level.width, 3 * len(layer.images)), np.uint8)
    covered = np.zeros((level.height, level.width), bool)
    size, overlap = face.tile_size, face.overlap
    for row, col in zip(*np.nonzero(level.present)):
        x0, y0, x1, y1 = tile_box(col, row, level.width, level.height, size, overlap)
        cx0, cy0 = col * size, row * size
        cx1, cy1 = min(level.width, cx0 + size), min(level.height, cy0 + size)
        for j, image in enumerate(layer.images):
            tile = read_tile(tile_path(face.path, image, level.number, col, row, face.format))
            if tile.shape[:2] != (y1 - y0, x1 - x0):
                raise InputError(tile_path(face.path, image, level.number, col, row, face.format),
                                 f"tile is {tile.shape[1]}x{tile.shape[0]}, expected {x1 - x0}x{y1 - y0}")
            out[cy0:cy1, cx0:cx1, 3 * j : 3 * j + 3] = tile[cy0 - y0 : cy1 - y0, cx0 - x0 : cx1 - x0]
        covered[cy0:cy1, cx0:cx1] = True
    return out, covered


def render_float(face, light, number=None, mode="relight"):
    """(H, W, 3) float32 of a face at one level before the 8-bit output, and
    the (H, W) bool map of pixels under a stored tile."""
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r} (known: {', '.join(MODES)})")
    data, covered = read_level(face, mode, number)
    layer = face.layers[mode]
    texels = data.astype(np.float32) / np.float32(255)
    if mode == "relight":
        return shade(texels, layer.scale, layer.bias, face.basis, light, face.theta_max), covered
    values = texels * layer.scale.astype(np.float32) + layer.bias.astype(np.float32)
    return (values * 0.5 + 0.5 if mode == "normals" else values), covered


def render(face, light, number=None, mode="relight"):
    """(H, W, 4) uint8 RGBA of a face at one level, as the shader draws it.

    Pixels under no stored tile are transparent black.
    """
    rgb, covered = render_float(face, light, number, mode)
    rgba = np.zeros(rgb.shape[:2] + (4,), np.uint8)
    rgba[..., :3] = np.rint(np.clip(rgb, 0, 1) * 255)
    rgba[..., 3] = covered * 255
    rgba[~covered] = 0
    return rgba


def shade(texels, scale, bias, basis, light, theta_max):
    """The shader's arithmetic on texels in [0, 1]: (H, W, 3) float32.

    colour = texels . (weight * scale) + sum(weight * bias); for LRGB the
    same on the luminance planes, times the dequantised colour.
    """
    w = plane_weights(basis, light, theta_max)
    ws = (w * scale).astype(np.float32)
    wb = (w @ bias).astype(np.float32)
    out = texels @ ws.T + wb
    if basis.colorspace == "lrgb":
        out = out * (texels[..., :3] * scale[:3].astype(np.float32) + bias[:3].astype(np.float32))
    return out
