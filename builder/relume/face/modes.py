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


@dataclass(frozen=True)
class Mode:
    """name; layers: layer names in binding order; shader: the fragment
    shader's branch number; combine(values, light, params) -> (H, W, 3)
    float32, values being one (H, W, 3) float32 array per layer; params:
    the defaults of the mode's parameters."""

    name: str
    layers: tuple
    shader: int
    combine: object
    params: dict = field(default_factory=dict)


def blinn_phong(rgb, normals, light, kd, ks, exponent):
    """kd * rgb plus a white Blinn-Phong lobe ks * (n.h)^exponent, the viewer
    at +z; normals (H, W, 3) need not be unit length."""
    kd, ks, exponent = np.float32(kd), np.float32(ks), np.float32(exponent)
    half = np.asarray(light, np.float32) + np.float32([0, 0, 1])
    half /= np.linalg.norm(half)
    length = np.maximum(np.linalg.norm(normals, axis=-1), np.float32(1e-6))
    lobe = np.maximum(normals @ half / length, 0) ** exponent
    return kd * rgb + ks * lobe[..., None]


MODES = {m.name: m for m in (
    Mode("relight", ("relight",), 0, lambda v, light, p: v[0]),
    Mode("normals", ("normals",), 1, lambda v, light, p: v[0] * np.float32(0.5) + np.float32(0.5)),
    Mode("specular", ("relight", "normals"), 2, lambda v, light, p: blinn_phong(v[0], v[1], light, **p),
         {"kd": 1.0, "ks": 0.35, "exponent": 30.0}),
    Mode("albedo", ("albedo",), 3, lambda v, light, p: v[0]),
)}


def get_mode(name):
    """The Mode called ``name`` (KeyError lists the known ones)."""
    try:
        return MODES[name]
    except KeyError:
        raise KeyError(f"unknown mode {name!r} (known: {', '.join(MODES)})") from None


def mode_params(mode, given=None):
    """The mode's parameters: its defaults updated by ``given`` (names checked)."""
    given = dict(given or {})
    unknown = sorted(set(given) - set(mode.params))
    if unknown:
        raise KeyError(f"mode {mode.name} has no parameter {', '.join(unknown)} "
                       f"(it takes: {', '.join(mode.params) or 'none'})")
    return {**mode.params, **{k: float(v) for k, v in given.items()}}
