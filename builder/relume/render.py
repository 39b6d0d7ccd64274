"""Relighting: the numpy reference of what the shader draws.

``plane_weights`` turns a light into one weight per stored plane and output
channel; ``relight`` applies them to dequantised planes. ``shader_uniforms``
folds them into the dequantisation, as the viewer does before each frame
(web/viewer/light.js), and ``shade`` is the fragment shader's arithmetic
(web/shaders/relight.frag) on those uniforms: texels (bytes / 255) times
(weight * scale), plus the summed (weight * bias). ``relume render`` reads a
level back from its tiles, shades it, clamps and rounds it to 8 bit.
"""

import numpy as np

from .bases import THETA_MAX
from .errors import InputError
from .tiles import read_tile, tile_box, tile_path

MODES = ("relight", "normals", "specular", "albedo")
# Blinn-Phong on the normal layer added to the relit colour: kd, ks, exponent.
SPECULAR = (1.0, 0.35, 30.0)
_LAYERS = {"relight": ("relight",), "normals": ("normals",), "specular": ("relight", "normals"),
           "albedo": ("albedo",)}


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
            if image in layer.constant:
                continue  # scale 0: any byte is the constant
            tile = read_tile(tile_path(face.path, image, level.number, col, row, face.format))
            if tile.shape[:2] != (y1 - y0, x1 - x0):
                raise InputError(tile_path(face.path, image, level.number, col, row, face.format),
                                 f"tile is {tile.shape[1]}x{tile.shape[0]}, expected {x1 - x0}x{y1 - y0}")
            out[cy0:cy1, cx0:cx1, 3 * j : 3 * j + 3] = tile[cy0 - y0 : cy1 - y0, cx0 - x0 : cx1 - x0]
        covered[cy0:cy1, cx0:cx1] = True
    return out, covered


def render_float(face, light, number=None, mode="relight", specular=SPECULAR):
    """(H, W, 3) float32 of a face at one level before the 8-bit output, and
    the (H, W) bool map of pixels under a stored tile."""
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r} (known: {', '.join(MODES)})")
    texels, covered = {}, None
    for name in _LAYERS[mode]:
        data, covered = read_level(face, name, number)
        texels[name] = data.astype(np.float32) / np.float32(255)
    if "normals" in texels:
        normals = dequantised(texels["normals"], face.layers["normals"])
    if mode == "normals":
        return normals * np.float32(0.5) + np.float32(0.5), covered
    if mode == "albedo":
        return dequantised(texels["albedo"], face.layers["albedo"]), covered
    layer = face.layers["relight"]
    rgb = shade(texels["relight"], layer.scale, layer.bias, face.basis, light, face.theta_max)
    if mode == "specular":
        rgb = blinn_phong(rgb, normals, light, specular)
    return rgb, covered


def render(face, light, number=None, mode="relight", specular=SPECULAR):
    """(H, W, 4) uint8 RGBA of a face at one level, as the shader draws it.

    Pixels under no stored tile are transparent black.
    """
    rgb, covered = render_float(face, light, number, mode, specular)
    rgba = np.zeros(rgb.shape[:2] + (4,), np.uint8)
    rgba[..., :3] = np.rint(np.clip(rgb, 0, 1) * 255)
    rgba[..., 3] = covered * 255
    rgba[~covered] = 0
    return rgba


def render_coefficients(coefficients, light):
    """(H, W, 4) uint8 RGBA of fitted input (``Coefficients``) relit at its
    one, full resolution: ``relight`` on its dequantised planes, band by band."""
    out = np.zeros((coefficients.height, coefficients.width, 4), np.uint8)
    for y0, y1, planes in coefficients.bands():
        rgb = relight(planes, coefficients.basis, light, coefficients.theta_max)
        out[y0:y1, :, :3] = np.rint(np.clip(rgb, 0, 1) * 255)
    out[..., 3] = 255 if coefficients.covered is None else coefficients.covered * 255
    return out


def dequantised(texels, layer):
    """(H, W, 3) values of a one-image layer from its texels in [0, 1]."""
    return texels * layer.scale.astype(np.float32) + layer.bias.astype(np.float32)


def shader_uniforms(basis, scale, bias, light, theta_max):
    """The relight pass's uniforms for one light.

    Returns matrices (images, 3, 3) float32, M[j, c_in, c_out] (flattened in
    C order, GLSL's column-major mat3), and bias (3,) float32, such that
    colour = sum_j texel_j @ M[j] + bias (times the colour image for LRGB).
    """
    w = plane_weights(basis, light, theta_max)  # (3 outputs, P planes)
    ws = w * np.asarray(scale)
    matrices = ws.reshape(3, -1, 3).transpose(1, 2, 0)
    return matrices.astype(np.float32), (w @ np.asarray(bias)).astype(np.float32)


def shade(texels, scale, bias, basis, light, theta_max):
    """The shader's relighting of texels (H, W, P) in [0, 1]: (H, W, 3) float32."""
    matrices, offset = shader_uniforms(basis, scale, bias, light, theta_max)
    out = texels @ matrices.reshape(-1, 3) + offset
    if basis.colorspace == "lrgb":
        out = out * (texels[..., :3] * scale[:3].astype(np.float32) + bias[:3].astype(np.float32))
    return out


def blinn_phong(rgb, normals, light, specular=SPECULAR):
    """kd * rgb plus a white Blinn-Phong lobe ks * (n.h)^exponent, the viewer
    at +z; normals (H, W, 3) need not be unit length."""
    kd, ks, exponent = (np.float32(v) for v in specular)
    half = np.asarray(light, np.float32) + np.float32([0, 0, 1])
    half /= np.linalg.norm(half)
    length = np.maximum(np.linalg.norm(normals, axis=-1), np.float32(1e-6))
    lobe = np.maximum(normals @ half / length, 0) ** exponent
    return kd * rgb + ks * lobe[..., None]


def reference_uniforms():
    """Lights -> relight uniforms for every basis on a made-up layer, for the JS tests."""
    from .bases import BASES, vector_lights

    out = {"theta_max": THETA_MAX, "lights": vector_lights().round(12).tolist(), "bases": {}}
    for name, basis in BASES.items():
        planes = 3 * basis.images
        scale = 0.5 + 0.1 * np.arange(planes)
        bias = -0.2 + 0.03 * np.arange(planes)
        cases = [shader_uniforms(basis, scale, bias, light, THETA_MAX) for light in vector_lights()]
        out["bases"][name] = {
            "storage": list(basis.storage), "colorspace": basis.colorspace,
            "scale": scale.round(12).tolist(), "bias": bias.round(12).tolist(),
            "matrices": [m.ravel().astype(float).round(6).tolist() for m, _ in cases],
            "offsets": [b.astype(float).round(6).tolist() for _, b in cases],
        }
    return out


if __name__ == "__main__":
    # python -m relume.render tests/vectors/uniforms.json
    import json
    import sys

    with open(sys.argv[1], "w") as f:
        json.dump(reference_uniforms(), f)
        f.write("\n")
