"""Modes: named recipes over a face's layers, the one table for
``relume render`` and the viewer (web/viewer/modes.js must agree with it:
tests/vectors/constants.json carries it to the JS tests).

A mode names the layers it reads, in the order the shader binds them
(``u_layer0``, ``u_layer1``), the fragment shader's branch that combines
them (``MODE_*`` in web/shaders/relight.frag), its parameters' defaults, and
the same arithmetic in numpy. A layer's values reach a mode already
evaluated: relit at the light for a layer with a weight rule (a basis),
dequantised for the others (normals, albedo).
"""

from dataclasses import dataclass, field

import numpy as np

from ..fit.solve import LUMA
from .false_colour import false_colour
from .neighbourhood import detail, detail_lights, luminance_unsharp, normals_unsharp, unsharp

EPSILON = 1e-4  # the least luminance ratio and luminance at the normal (relight.frag says the same)


@dataclass(frozen=True)
class Mode:
    """name; layers: layer names in binding order; shader: the fragment
    shader's branch number; combine(values, light, params, family) -> (H, W,
    3) float32, values being one (H, W, 3) float32 array per layer (then, for
    a mode ``at_normal``, the relight layer relit at each pixel's normal; for
    a mode with a ``field``, the field and its blur: ``neighbourhood``) and family
    the face's basis family ('hsh', 'ptm', 'rbf', 'bilinear'); params: the
    defaults of the mode's parameters; uniforms(params, family) -> the four
    numbers of the shader's ``u_params`` (web/viewer/modes.js restates it)."""

    name: str
    layers: tuple
    shader: int
    combine: object
    params: dict = field(default_factory=dict)
    uniforms: object = lambda params, family: (0.0, 0.0, 0.0, 0.0)
    ranges: dict = field(default_factory=dict)  # {param: (lowest, highest)} where it has bounds
    at_normal: bool = False  # values gain the relight layer relit at each pixel's normal (``atnormal``)
    # a neighbourhood mode's (shader branch, field(values, relit_at, light, params) -> (H, W, 3)), relit_at(light)
    # the relight layer at another light: then values gain the field and its blur
    field: tuple = None


# RTIViewer's specular enhancement (its specularenhanc.cpp): kd * relit +
# ks * s * B * clamp(n.h, 0, 1)^(exponent / d), with B the pixel's mean relit
# value, h halfway between the light and the viewer at +z, and (s, d) = (4,
# 5) for HSH, (2, 1) for RGB PTM. Its LRGB PTM lobe is the luminance L
# times ks (s = 1); Relume's LRGB, ycc and data-driven faces take RGB PTM's,
# B being L times the mean colour, so every face of a family shows the same
# highlight (they agree where the colour's mean is one half).
SPECULAR_LOBES = {"hsh": (4.0, 5.0)}
PTM_LOBE = (2.0, 1.0)


def specular_uniforms(params, family):
    """(kd, ks * s, exponent / d, 0): the specular mode's ``u_params``."""
    s, d = SPECULAR_LOBES.get(family, PTM_LOBE)
    return (params["kd"], params["ks"] * s, params["exponent"] / d, 0.0)


def specular(rgb, normals, light, params, family):
    """RTIViewer's specular enhancement of relit ``rgb`` (H, W, 3) with
    ``normals`` (H, W, 3, need not be unit length) at a unit ``light``."""
    kd, ks, exponent, _ = (np.float32(v) for v in specular_uniforms(params, family))
    half = np.asarray(light, np.float32) + np.float32([0, 0, 1])
    half /= np.linalg.norm(half)
    length = np.maximum(np.linalg.norm(normals, axis=-1), np.float32(1e-6))
    lobe = np.clip(normals @ half / length, 0, 1) ** exponent
    return kd * rgb + (ks * rgb.mean(axis=-1) * lobe)[..., None]


def diffuse_gain(relit, at_normal, gain):
    """The fitted function's curvature times ``gain`` about the pixel's
    normal n, the colour kept: I(l) * (Y(l) / Y(n))^(gain - 1), with I(l) the
    ``relit`` image, I(n) the face ``at_normal`` and Y their luminance.

    Malzbender et al. 2001 scale a PTM about its maximum additively, I(n) +
    gain * (I(l) - I(n)); the power has the same value, slope and gain times
    the curvature there, but where theirs falls below black at raking light
    (a flat field at 30 degrees elevation is black at gain 2) it only darkens.
    """
    ratio = np.maximum(relit @ LUMA, 0) / np.maximum(at_normal @ LUMA, np.float32(EPSILON))
    return relit * (np.maximum(ratio, np.float32(EPSILON)) ** np.float32(gain - 1))[..., None]


# measured on coins (README): the image's detail at radius 1 px half again, the normals' at 1.5 px doubled
UNSHARP = {"radius": 1.0, "amount": 0.5}
UNSHARP_NORMALS = {"radius": 1.5, "amount": 1.0}
# the static lights' detail at 2 px, 0.8 times: contrast 1.7-2.2x, clipping up 0.2-0.6 % on coins
DETAIL = {"radius": 2.0, "amount": 0.8, "follow": 0.0}
UNSHARP_RANGES = {"radius": (0.5, 10), "amount": (0, 10)}  # 10 px: MAX_TAPS is three radii


def unsharp_uniforms(params, family):
    """(amount, radius, 0, 0): an unsharp mode's ``u_params``."""
    return (params["amount"], params["radius"], 0.0, 0.0)


SHADING_GREY = 0.8  # n.l = 1 is light grey, not white: the relief, not a glare (relight.frag says the same)


def shading(normals, light):
    """The relief alone: n.l (clamped at 0) on a neutral grey of SHADING_GREY."""
    length = np.maximum(np.linalg.norm(normals, axis=-1), np.float32(1e-6))
    lit = np.maximum(normals @ np.asarray(light, np.float32) / length, 0) * np.float32(SHADING_GREY)
    return np.repeat(lit[..., None], 3, axis=-1)


MODES = {m.name: m for m in (
    Mode("relight", ("relight",), 0, lambda v, light, p, family: v[0]),
    Mode("normals", ("normals",), 1, lambda v, light, p, family: v[0] * np.float32(0.5) + np.float32(0.5)),
    Mode("specular", ("relight", "normals"), 2, lambda v, light, p, family: specular(v[0], v[1], light, p, family),
         {"kd": 0.6, "ks": 0.1, "exponent": 75.0}, specular_uniforms,
         {"kd": (0, 10), "ks": (0, 10), "exponent": (1, 1000)}),  # exponent 0 would be 0^0 in the shader
    Mode("albedo", ("albedo",), 3, lambda v, light, p, family: v[0]),
    Mode("shading", ("normals",), 4, lambda v, light, p, family: shading(v[0], light)),
    # gain 1.5: local contrast 1.6-2.3x, clipping up 0.3-0.5 % on coins at 30 degrees elevation (2: up 1.5 %)
    Mode("diffuse-gain", ("relight", "normals"), 5, lambda v, light, p, family: diffuse_gain(v[0], v[2], p["gain"]),
         {"gain": 1.5}, lambda p, family: (p["gain"], 0.0, 0.0, 0.0), {"gain": (0, 10)}, at_normal=True),
    # the field is the clamped relit image, the relit image as it comes (planes sharpened: the blur is
    # linear, so sharpening each plane and relighting is sharpening the relit value), or the normals
    Mode("unsharp-image", ("relight",), 6, lambda v, light, p, family: unsharp(v[-2], v[-1], p["amount"]),
         UNSHARP, unsharp_uniforms, UNSHARP_RANGES, field=(20, lambda v, *_: np.clip(v[0], 0, 1))),
    Mode("unsharp-luminance", ("relight",), 7, lambda v, light, p, family: luminance_unsharp(v[-2], v[-1], p["amount"]),
         UNSHARP, unsharp_uniforms, UNSHARP_RANGES, field=(20, lambda v, *_: np.clip(v[0], 0, 1))),
    Mode("unsharp-coefficients", ("relight",), 8, lambda v, light, p, family: unsharp(v[-2], v[-1], p["amount"]),
         UNSHARP, unsharp_uniforms, UNSHARP_RANGES, field=(21, lambda v, *_: v[0])),
    Mode("unsharp-normals", ("relight", "normals"), 9,
         lambda v, light, p, family: normals_unsharp(v[0], v[2], v[-2], v[-1], light, p["amount"]),
         UNSHARP_NORMALS, unsharp_uniforms, UNSHARP_RANGES, at_normal=True, field=(22, lambda v, *_: v[1])),
    # the field: the clamped luminance at the three detail lights, one a channel
    Mode("detail", ("relight",), 10, lambda v, light, p, family: detail(v[0], v[-2], v[-1], p["amount"]),
         DETAIL, lambda p, family: (p["amount"], p["radius"], p["follow"], 0.0), {**UNSHARP_RANGES, "follow": (0, 1)},
         field=(23, lambda v, relit_at, light, p: np.stack(
             [np.clip(relit_at(l), 0, 1) @ LUMA for l in detail_lights(light, p["follow"])], axis=-1))),
    # an analysis map in false colour: its one layer is the map chosen (manifest.map_view), low and high the
    # ends of the colour scale as fractions of the range it is stored over
    Mode("map", ("map",), 11, lambda v, light, p, family: false_colour(
        (v[0][..., 0] - p["low"]) / max(p["high"] - p["low"], EPSILON)),
         {"low": 0.0, "high": 1.0}, lambda p, family: (p["low"], p["high"], 0.0, 0.0), {"low": (0, 1), "high": (0, 1)}),
)}


def get_mode(name):
    """The Mode called ``name`` (KeyError lists the known ones)."""
    try:
        return MODES[name]
    except KeyError:
        raise KeyError(f"unknown mode {name!r} (known: {', '.join(MODES)})") from None


def mode_params(mode, given=None):
    """The mode's parameters: its defaults updated by ``given`` ({name:
    number or numeric text}). KeyError for a name the mode does not take,
    ValueError for a value that is not a number within the mode's ranges."""
    given = dict(given or {})
    unknown = sorted(set(given) - set(mode.params))
    if unknown:
        raise KeyError(f"mode {mode.name} has no parameter {', '.join(unknown)} "
                       f"(it takes: {', '.join(mode.params) or 'none'})")
    out = dict(mode.params)
    for key, value in given.items():
        try:
            out[key] = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{mode.name}'s {key} must be a number, not {value!r}") from None
        lo, hi = mode.ranges.get(key, (-np.inf, np.inf))
        if not (np.isfinite(out[key]) and lo <= out[key] <= hi):
            raise ValueError(f"{mode.name}'s {key} must be a number from {lo:g} to {hi:g}, not {value!r}")
    return out


def parse_params(items):
    """{KEY: 'VALUE'} of 'KEY=VALUE' texts (the command line's --param, a
    deep link's or a curator's parameters); ValueError names a text without '='."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"a mode parameter is KEY=VALUE, not {item!r}")
        out[key.strip()] = value.strip()
    return out
