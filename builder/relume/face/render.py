"""Relighting: the numpy reference of what the shader draws.

``relight`` applies a light's plane weights (``uniforms.plane_weights``) to
dequantised planes; ``shade`` is the fragment shader's arithmetic
(web/shaders/relight.frag) on those uniforms: texels (bytes / 255) times
(weight * scale), plus the summed (weight * bias). ``relume render`` reads
the layers a mode names (``modes``) back from their tiles at one level,
evaluates each by its rule (relit for a layer with a basis, dequantised for
the others), lets the mode combine them, and clamps and rounds to 8 bit.
"""

import numpy as np

from ..core.bases import BASES, THETA_MAX, YCC_BASES, vector_lights
from ..core.errors import InputError
from ..core.lights import VIRTUAL_LIGHTS, light_directions
from ..fit.derive import band_surface
from ..fit.solve import LUMA
from .deepzoom import tile_box
from .atnormal import relit_at_normals
from .manifest import face_lights
from .modes import get_mode, mode_params
from .neighbourhood import blurred, half
from .uniforms import plane_offset, plane_weights, shader_uniforms

BAND = 128  # rows relit at once for derived normals: N lights of them at a time


def relight(planes, basis, light, theta_max=THETA_MAX):
    """(H, W, 3) float32 relit image from (H, W, P) coefficient planes (unclamped)."""
    weights = plane_weights(basis, light, theta_max).astype(np.float32)
    out = planes @ weights.T + plane_offset(basis, light).astype(np.float32)
    if basis.colorspace == "lrgb":
        out = out * planes[..., :3]
    return out


def read_level(face, layer_name, number=None, within=None):
    """Bytes of a layer's images at one level, assembled from tiles (read
    through ``face.tiles``: Deep Zoom files or Relight's tarzoom).

    Returns (H, W, 3 * images) uint8 and an (H, W) bool map of the pixels
    covered by a present tile. ``within``: (x0, y0, x1, y1) level pixels, the
    only tiles read are those that reach into it (the rest stay zero, uncovered).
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
        if within and not (cx0 < within[2] and within[0] < cx1 and cy0 < within[3] and within[1] < cy1):
            continue
        for j, image in enumerate(layer.images):
            if image in layer.constant:
                continue  # scale 0: any byte is the constant
            tile = face.tiles.read(image, level.number, col, row)
            if tile.shape[:2] != (y1 - y0, x1 - x0):
                raise InputError(face.tiles.where(image, level.number, col, row),
                                 f"tile is {tile.shape[1]}x{tile.shape[0]}, expected {x1 - x0}x{y1 - y0}")
            out[cy0:cy1, cx0:cx1, 3 * j : 3 * j + 3] = tile[cy0 - y0 : cy1 - y0, cx0 - x0 : cx1 - x0]
        covered[cy0:cy1, cx0:cx1] = True
    return out, covered


def render_float(face, light, number=None, mode="relight", params=None):
    """(H, W, 3) float32 of a face at one level before the 8-bit output, and
    the (H, W) bool map of pixels under a stored tile.

    mode: a name of ``modes.MODES``; params: its parameters (defaults for
    those not given). Each layer the mode names is read and evaluated by its
    own rule (normals a face does not store are derived: ``derived_normals``),
    then the mode combines them.
    """
    mode = get_mode(mode)
    params = mode_params(mode, params)
    levels = {}  # each layer's bytes, read once (derived normals read the relight layer too)
    values = []
    for name in mode.layers:
        derive = name == "normals" and name not in face.layers and "relight" in face.layers
        source = "relight" if derive else name
        if source not in face.layers:
            raise InputError(face.path, f"face has no {name} layer, which --mode {mode.name} needs "
                                        f"(it has: {', '.join(face.layers)}); relume build it into a Relume face")
        if source not in levels:
            levels[source] = read_level(face, source, number)
        data, covered = levels[source]
        values.append(derived_normals(face, data) if derive else
                      layer_values(face.layers[name], data.astype(np.float32) / np.float32(255), light, face.theta_max))
    if mode.at_normal:
        texels = levels["relight"][0].astype(np.float32) / np.float32(255)
        values.append(relit_at_normals(face.layers["relight"], texels, values[mode.layers.index("normals")], face.theta_max))
    if mode.field:
        texels = levels["relight"][0].astype(np.float32) / np.float32(255)

        def relit_at(other):
            return layer_values(face.layers["relight"], texels, other, face.theta_max)

        field = half(mode.field[1](values, relit_at, light, params))
        values += [field, blurred(field, covered, params["radius"])]
    return mode.combine(values, light, params, face.basis.family), covered


def derived_normals(face, data):
    """(H, W, 3) normals of a face that stores none (Relight's), from its
    relight layer's bytes at one level (``read_level``): photometric stereo
    (``fit.derive``) on them relit at its capture lights, or at a virtual
    dome when it records none, as ``relume build`` derives them for fitted input."""
    lights = face_lights(face.info)
    lights = light_directions(VIRTUAL_LIGHTS) if lights is None else lights
    layer = face.layers["relight"]
    out = np.zeros(data.shape[:2] + (3,), np.float32)
    for y0 in range(0, len(data), BAND):
        texels = data[y0 : y0 + BAND].astype(np.float32) / np.float32(255)
        luminance = np.maximum(relit_luminance(layer, texels, lights, face.theta_max), 0).transpose(2, 0, 1)
        # a fitted face's values are what a viewer displays: sRGB, as FittedSource takes them
        out[y0 : y0 + BAND] = band_surface(np.ascontiguousarray(luminance)[..., None], 1.0, "srgb", lights)[0]
    return out


def relit_luminance(layer, texels, lights, theta_max):
    """(h, W, N) float32 luminance (LUMA) of a layer's texels (h, W, P) in
    [0, 1] relit at each of N lights, as ``shade`` relights them: all the
    lights in one product rather than one light at a time."""
    matrices, offsets = shader_uniforms(layer.basis, layer.scale, layer.bias, lights, theta_max)
    weights = matrices.reshape(len(lights), -1, 3)  # (N, P, 3): each texel's share of each colour
    if layer.basis.colorspace != "lrgb":  # the colour is linear in the texels: LUMA folds into the weights
        return texels @ (weights @ LUMA).T + offsets @ LUMA
    per_light = weights.transpose(1, 0, 2).reshape(weights.shape[1], -1)  # (P, N * 3)
    relit = (texels @ per_light).reshape(*texels.shape[:2], *offsets.shape)
    colour = texels[..., :3] * layer.scale[:3].astype(np.float32) + layer.bias[:3].astype(np.float32)
    return ((relit + offsets) * colour[..., None, :]) @ LUMA


def render(face, light, number=None, mode="relight", params=None):
    """(H, W, 4) uint8 RGBA of a face at one level, as the shader draws it.

    Pixels under no stored tile are transparent black.
    """
    rgb, covered = render_float(face, light, number, mode, params)
    rgba = np.zeros(rgb.shape[:2] + (4,), np.uint8)
    rgba[..., :3] = np.rint(np.clip(rgb, 0, 1) * 255)
    rgba[..., 3] = covered * 255
    rgba[~covered] = 0
    return rgba


def render_layer(face, name, number=None):
    """(H, W, 4) uint8 RGBA of a layer's first image as stored: an analysis map grey over its range,
    the normals as a normal map. InputError naming the face for a layer it does not hold."""
    if name not in face.layers:
        raise InputError(face.path, f"has no layer {name!r} (layers: {', '.join(face.layers)})")
    texels, covered = read_level(face, name, number)
    rgba = np.zeros(texels.shape[:2] + (4,), np.uint8)
    rgba[..., :3], rgba[..., 3] = texels[..., :3], covered * 255
    rgba[~covered] = 0
    return rgba


def layer_values(layer, texels, light, theta_max):
    """(H, W, 3) float32 values of a layer from its texels (H, W, P) in [0, 1]:
    relit at ``light`` when the layer has a weight rule (a basis), dequantised otherwise."""
    if layer.basis is not None:
        return shade(texels, layer.scale, layer.bias, layer.basis, light, theta_max)
    return dequantised(texels, layer)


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


def shade(texels, scale, bias, basis, light, theta_max):
    """The shader's relighting of texels (H, W, P) in [0, 1]: (H, W, 3) float32."""
    matrices, offset = shader_uniforms(basis, scale, bias, light, theta_max)
    out = texels @ matrices.reshape(-1, 3) + offset
    if basis.colorspace == "lrgb":
        out = out * (texels[..., :3] * scale[:3].astype(np.float32) + bias[:3].astype(np.float32))
    return out


def made_up_layer(basis):
    """(scale, bias) per stored plane of a made-up layer of ``basis``, for the test vectors."""
    planes = 3 * basis.images
    return 0.5 + 0.1 * np.arange(planes), -0.2 + 0.03 * np.arange(planes)


def reference_uniforms():
    """Lights -> relight uniforms for every basis on a made-up layer, for the JS tests."""
    out = {"theta_max": THETA_MAX, "lights": vector_lights().round(12).tolist(), "bases": {}}
    for name, basis in {**BASES, **YCC_BASES}.items():
        scale, bias = made_up_layer(basis)
        cases = [shader_uniforms(basis, scale, bias, light, THETA_MAX) for light in vector_lights()]
        out["bases"][name] = {
            "storage": list(basis.storage), "colorspace": basis.colorspace,
            "scale": scale.round(12).tolist(), "bias": bias.round(12).tolist(),
            "matrices": [m.ravel().astype(float).round(6).tolist() for m, _ in cases],
            "offsets": [b.astype(float).round(6).tolist() for _, b in cases],
        }
    return out

