"""How stored pixel values relate to light: sRGB-encoded or linear.

Relighting fits the values as stored (what a viewer displays), as RTI tools
do; photometric stereo needs light, so it works on linearised values.
"""

import functools

import numpy as np

ENCODINGS = ("auto", "srgb", "linear")
ENCODE_STEPS = 1 << 20  # linear values resolved finer than a 16-bit sRGB step, even near black


def detect(colorspace, is_float):
    """'srgb' or 'linear' from OpenImageIO's ``oiio:ColorSpace`` name.

    Unnamed integer images are taken as sRGB (camera JPEG and TIFF are),
    unnamed float images as linear (EXR is).
    """
    name = (colorspace or "").lower()
    if "lin" in name:
        return "linear"
    if "srgb" in name or "gamma" in name:
        return "srgb"
    return "linear" if is_float else "srgb"


def to_linear(values, encoding):
    """Linear light from stored values (float array, any shape)."""
    values = np.asarray(values, np.float32)
    if encoding != "srgb":
        return values
    v = np.clip(values, 0, None)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)


def from_linear(values, encoding):
    """Stored values from linear light (float array, any shape)."""
    values = np.asarray(values, np.float32)
    if encoding != "srgb":
        return values
    v = np.clip(values, 0, None)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * v ** (1 / 2.4) - 0.055).astype(np.float32)


def srgb16(linear):
    """uint16 sRGB-encoded values of linear ones (clipped to 0-1), by table."""
    index = np.clip(linear, 0, 1) * np.float32(ENCODE_STEPS - 1) + np.float32(0.5)
    return np.take(_srgb16_table(), index.astype(np.uint32))


@functools.lru_cache(maxsize=1)
def _srgb16_table():
    return np.rint(from_linear(np.linspace(0, 1, ENCODE_STEPS, dtype=np.float32), "srgb") * 65535).astype(np.uint16)
