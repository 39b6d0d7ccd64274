"""Fitted faces as coefficient planes, whatever file or folder they came from.

``Coefficients`` is what the readers of fitted input (``formats``: a
``.rti``, a ``.ptm``, a face written by Relight/OpenLIME or by Relume) give,
what ``relume build`` tiles as it is, what ``relume render`` relights such a
file with, and what ``relume export`` writes out. The planes are 8-bit, in
the order and the units of a Relume face: for 'rgb' bases plane 3j + c is
colour c of stored term j, for 'lrgb' planes 0-2 are the pixel's colour and
3 + j its stored luminance terms; values are on a 0-1 scale.
"""

from dataclasses import dataclass

import numpy as np

from ..core.bases import THETA_MAX
from ..core.errors import InputError
from ..fit.solve import LUMA, colour_ratio

BAND_ROWS = 256


@dataclass
class Coefficients:
    """A fitted face held as bytes.

    read_bytes: (y0, y1) -> (y1 - y0, W, P) uint8, rows y0..y1 counted from
        the top (files are memory-mapped and read a band at a time);
        P = 3 * basis.images.
    scale, bias: (P,) float64; value = byte / 255 * scale + bias.
    colour: for 'lrgb', 'ratio' when planes 0-2 hold Relume's colour (whose
        luma is 1) or 'absolute' when they hold a colour that multiplies the
        luminance as PTM's LRGB does (converted by ``planes``).
    covered: (H, W) bool, the pixels that hold data, or None for all.
    lights: (N, 3) capture lights if the file records them, else None.
    pixel_size: mm a pixel, if the file records it (Relight's pixelSizeInMM).
    """

    path: str
    kind: str
    basis: object
    width: int
    height: int
    read_bytes: object
    scale: np.ndarray
    bias: np.ndarray
    theta_max: float = THETA_MAX
    colour: str = "ratio"
    covered: np.ndarray = None
    lights: np.ndarray = None
    pixel_size: float = None

    def planes(self, y0, y1):
        """(y1 - y0, W, P) float32 planes of rows y0..y1 in Relume's convention;
        pixels that hold no data are 0 (black whatever the light)."""
        values = self.read_bytes(y0, y1).astype(np.float32) * np.float32(1 / 255)
        values = values * self.scale.astype(np.float32) + self.bias.astype(np.float32)
        if self.basis.colorspace == "lrgb" and self.colour == "absolute":
            values = ratio_colour(values)
        if self.covered is not None:
            values[~self.covered[y0:y1]] = 0
        return values

    def bands(self, rows=BAND_ROWS):
        """Yield (y0, y1, planes) top to bottom."""
        for y0 in range(0, self.height, rows):
            y1 = min(self.height, y0 + rows)
            yield y0, y1, self.planes(y0, y1)


def ratio_colour(planes):
    """LRGB planes whose colour multiplies the luminance (PTM) -> Relume's,
    whose colour has luma 1 and whose luminance carries the brightness."""
    colour = planes[..., :3]
    luma = colour @ LUMA
    out = np.empty_like(planes)
    out[..., :3] = colour_ratio(colour, fallback=1.0)
    out[..., 3:] = planes[..., 3:] * luma[..., None]
    return out


def absolute_colour(planes):
    """Relume's LRGB planes -> a colour in [0, 1] (brightest channel 1) that
    multiplies the luminance, as PTM's LRGB stores it; the inverse of ``ratio_colour``."""
    colour = planes[..., :3]
    peak = np.maximum(colour.max(axis=-1), 1e-6)
    out = np.empty_like(planes)
    out[..., :3] = np.clip(colour / peak[..., None], 0, 1)
    out[..., 3:] = planes[..., 3:] * peak[..., None]
    return out


def byte_ranges(coefficients, planes_of):
    """(lo, hi) float64 arrays: each output value's extent over the face.

    planes_of(planes) maps Relume planes (h, W, P) to the values a writer
    stores (h, W, Q); pixels that hold no data are left out.
    """
    lo, hi = None, None
    for y0, y1, planes in coefficients.bands():
        values = planes_of(planes)
        if coefficients.covered is not None:
            values = values[coefficients.covered[y0:y1]]
        values = values.reshape(-1, values.shape[-1])
        if len(values) == 0:
            continue
        a, b = values.min(axis=0).astype(np.float64), values.max(axis=0).astype(np.float64)
        lo = a if lo is None else np.minimum(lo, a)
        hi = b if hi is None else np.maximum(hi, b)
    if lo is None:
        raise InputError(coefficients.path, "face holds no pixels to export")
    return lo, hi
