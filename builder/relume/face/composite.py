"""False-colour composites: three relit images of a face, one in each of the
red, green and blue channels, as multispectral studies show a band beside the
visible light (infrared false colour: infrared, visible red, visible green).
A source is a spectral band by name (its relit grey value), ``visible`` (the
visible light's relit luminance) or ``red``, ``green``, ``blue`` (one channel
of it). The viewer draws the same in three passes (web/viewer/composite.js)."""

import numpy as np

from ..core.errors import InputError
from ..fit.solve import LUMA
from .manifest import band_view, face_bands
from .render import render_float

# What a source takes of its relit image: a channel, or the luminance (PICK_LUMINANCE); the shader's u_params.x
PICKS = {"red": 0, "green": 1, "blue": 2, "visible": 3}
PICK_LUMINANCE = 3


def parse_composite(face, text):
    """(three source names) of 'ir,red,green'; InputError naming the face and what it can take."""
    sources = tuple(s.strip() for s in str(text).split(","))
    known = [*face_bands(face), "visible", "red", "green", "blue"]
    if len(sources) != 3 or any(s not in known for s in sources):
        raise InputError(face.path, f"--composite takes three sources, for red, green and blue, each one of "
                                    f"{', '.join(known)}; not {text!r}")
    return sources


def pick(source):
    """The channel a source takes of its relit image (PICK_LUMINANCE for a band and for visible)."""
    return PICKS.get(source, PICK_LUMINANCE)


def render_composite(face, sources, light, number=None):
    """(H, W, 4) uint8 RGBA: each source relit at ``light`` (clamped, as the viewer draws it) in its channel."""
    out, covered = None, None
    for k, source in enumerate(sources):
        view = face if source in PICKS else band_view(face, source)
        rgb, covered = render_float(view, light, number, "relight")
        rgb = np.clip(rgb, 0, 1)
        channel = rgb @ LUMA if pick(source) == PICK_LUMINANCE else rgb[..., pick(source)]
        if out is None:
            out = np.zeros(rgb.shape[:2] + (4,), np.uint8)
        out[..., k] = np.rint(channel * 255)
    out[..., 3] = covered * 255
    out[~covered] = 0
    return out
