"""Fitted faces as coefficient planes: the field's files, Relight's, and our own.

``Coefficients`` is what ``relume build`` starts from when its input is
already fitted (a ``.rti``, a ``.ptm``, a face written by Relight/OpenLIME
or by Relume), what ``relume render`` relights such a file with, and what
``relume export`` writes out. The planes are 8-bit, in the order and the
units of a Relume face: for 'rgb' bases plane 3j + c is colour c of stored
term j, for 'lrgb' planes 0-2 are the pixel's colour and 3 + j its stored
luminance terms; values are on a 0-1 scale.
"""

from dataclasses import dataclass
import math
import os

import numpy as np

from .bases import THETA_MAX, get_basis
from .errors import InputError
from .fit import LUMA, colour_ratio

BAND_ROWS = 256
FILE_SUFFIXES = (".rti", ".ptm")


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


def is_fitted(path):
    """Whether ``path`` names fitted input (a .rti/.ptm file or a face folder) rather than a stack."""
    if path.lower().endswith(FILE_SUFFIXES):
        return True
    if not os.path.isdir(path) or not os.path.isfile(os.path.join(path, "info.json")):
        return False
    return not any(name.lower().endswith(".lp") for name in os.listdir(path))  # a stack's folder has one


def open_coefficients(path):
    """The Coefficients of a .rti or .ptm file, or of a face folder
    (Relume's, or Relight/OpenLIME's in the Deep Zoom or the one-image-per-plane layout)."""
    lower = path.lower()
    if lower.endswith(".rti"):
        from .rtifile import read_rti
        return read_rti(path)
    if lower.endswith(".ptm"):
        from .ptmfile import read_ptm
        return read_ptm(path)
    from .faceplanes import read_face_coefficients
    return read_face_coefficients(path)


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


def basis_for_terms(path, terms):
    """The HSH basis with ``terms`` terms (1, 4, 9 or 16)."""
    order = math.isqrt(terms)
    if order * order != terms or not 1 <= order <= 4:
        raise InputError(path, f"{terms} HSH terms per colour; Relume reads 1, 4, 9 or 16 (orders 1-4)")
    return get_basis(f"hsh{order}")


class Header:
    """The text header of a .rti or .ptm file: whitespace-separated tokens
    read one by one, each failure naming the file and the line."""

    def __init__(self, path, head):
        self.path, self.text, self.pos, self.line = path, head, 0, 1

    def skip_comments(self):
        """Skip whole lines that start with '#'."""
        while self.text.startswith(b"#", self.pos):
            end = self.text.find(b"\n", self.pos)
            self.pos = len(self.text) if end < 0 else end + 1
            self.line += 1

    def token(self, what):
        while self.pos < len(self.text) and self.text[self.pos : self.pos + 1].isspace():
            self.line += self.text[self.pos] == 0x0A
            self.pos += 1
        start = self.pos
        while self.pos < len(self.text) and not self.text[self.pos : self.pos + 1].isspace():
            self.pos += 1
        if start == self.pos:
            raise InputError(self.path, f"header ends before {what}", self.line)
        return self.text[start : self.pos].decode("latin-1")

    def numbers(self, count, kind, what):
        out = []
        for _ in range(count):
            token = self.token(what)
            try:
                out.append(kind(token))
            except ValueError:
                raise InputError(self.path, f"expected {what}, found {token[:20]!r}", self.line) from None
        return out

    def data_offset(self):
        """Where the binary data starts: after the last token's line end."""
        while self.text[self.pos : self.pos + 1] in (b" ", b"\t"):
            self.pos += 1
        if self.text[self.pos : self.pos + 1] == b"\r":
            self.pos += 1
        if self.text[self.pos : self.pos + 1] == b"\n":
            self.pos += 1
        return self.pos


HEAD_BYTES = 1 << 16


def read_head(path):
    """(the first bytes of ``path``, its size); InputError when it cannot be read."""
    try:
        with open(path, "rb") as f:
            return f.read(HEAD_BYTES), os.fstat(f.fileno()).st_size
    except FileNotFoundError:
        raise InputError(path, "no such file") from None
    except OSError as e:
        raise InputError(path, f"cannot read file ({e.strerror})") from None


def check_size(path, size, needed, what):
    if size < needed:
        raise InputError(path, f"file is truncated: {what} needs {needed:,} bytes, the file has {size:,}")


def mapped(path, offset, shape, size):
    """A read-only memory map of ``shape`` uint8 at ``offset`` (checked against the file's ``size``)."""
    check_size(path, size, offset + int(np.prod(shape)), "the coefficient data")
    return np.memmap(path, np.uint8, "r", offset=offset, shape=tuple(shape))
