"""CHI's universal ``.rti`` files with hemispherical harmonics, read and written.

Layout (RTIBuilder and RTIViewer): text lines, those starting with '#'
being comments (``#HSH1.2`` first); then ``3`` (the HSH type), ``WIDTH
HEIGHT 3`` (colour bands), ``TERMS BASIS_TYPE 1`` (element size in bytes);
then binary: TERMS float32 scales, TERMS float32 biases (little-endian),
and the pixels, rows top to bottom, each pixel its red terms, green terms,
blue terms, one byte each; value = byte / 255 * scale + bias, on a 0-1 scale.
"""

import itertools
import math

import numpy as np

from ..core.atomic import write_file
from ..core.bases import get_basis
from ..core.errors import InputError
from ..face.coefficients import Coefficients, byte_ranges
from .fileheader import Header, check_size, mapped, read_head

HSH_TYPE = 3
BASIS_TYPE = 2  # what RTIBuilder writes for HSH; readers ignore it
NAME = "a .rti file (HSH)"
FITTED, TILED = True, False  # coefficients, at one resolution


def claims(path):
    return path.lower().endswith(".rti")


def basis_for_terms(path, terms):
    """The HSH basis with ``terms`` terms (1, 4, 9 or 16)."""
    order = math.isqrt(terms)
    if order * order != terms or not 1 <= order <= 4:
        raise InputError(path, f"{terms} HSH terms per colour; Relume reads 1, 4, 9 or 16 (orders 1-4)")
    return get_basis(f"hsh{order}")


def read_rti(path):
    """The Coefficients of an HSH ``.rti`` file (memory-mapped)."""
    head, size = read_head(path)
    if not head.startswith(b"#"):
        raise InputError(path, "not an RTI file (expected a first line such as #HSH1.2)", 1)
    h = Header(path, head)
    h.skip_comments()
    (kind,) = h.numbers(1, int, "the RTI type")
    if kind != HSH_TYPE:
        raise InputError(path, f"RTI type {kind} is not HSH (type {HSH_TYPE}); Relume reads HSH .rti files", h.line)
    width, height, bands = h.numbers(3, int, "width, height and colour bands")
    terms, _, element = h.numbers(3, int, "terms, basis type and element size")
    if width <= 0 or height <= 0:
        raise InputError(path, f"size {width}x{height} has no pixels", h.line)
    if bands != 3:
        raise InputError(path, f"{bands} colour bands; Relume reads RGB (3) .rti files", h.line)
    if element != 1:
        raise InputError(path, f"element size {element}; Relume reads one byte per coefficient", h.line)
    basis = basis_for_terms(path, terms)
    offset = h.data_offset()
    check_size(path, size, offset + 8 * terms, f"{terms} scales and biases")
    ranges = np.fromfile(path, "<f4", 2 * terms, offset=offset)
    if not np.all(np.isfinite(ranges)):
        raise InputError(path, "scales or biases are not finite numbers")
    raw = mapped(path, offset + 8 * terms, (height, width, 3, terms), size)

    def read_bytes(y0, y1):
        return raw[y0:y1].transpose(0, 1, 3, 2).reshape(y1 - y0, width, 3 * terms)

    scale, bias = (np.repeat(r.astype(np.float64), 3) for r in (ranges[:terms], ranges[terms:]))
    return Coefficients(path, f".rti HSH, {terms} terms", basis, width, height, read_bytes, scale, bias)


read = read_rti


def write_rti(path, coefficients):
    """Write HSH Coefficients as a ``.rti`` file (atomically)."""
    basis = coefficients.basis
    if basis.family != "hsh":
        raise InputError(path, f"{coefficients.path} holds {basis.name} (PTM) coefficients and a .rti file holds HSH: "
                               "export to .ptm, or build the stack again with --basis hsh3")
    terms = basis.terms
    lo, hi = byte_ranges(coefficients, lambda planes: planes)
    lo, hi = lo.reshape(terms, 3).min(axis=1), hi.reshape(terms, 3).max(axis=1)
    scale = np.maximum(hi - lo, 1e-12)
    header = f"#HSH1.2\n{HSH_TYPE}\n{coefficients.width} {coefficients.height} 3\n{terms} {BASIS_TYPE} 1\n"

    def rows():
        step = np.repeat(255 / scale, 3).astype(np.float32)
        offset = np.repeat(lo, 3).astype(np.float32)
        for _, _, planes in coefficients.bands():
            q = np.clip(np.rint((planes - offset) * step), 0, 255).astype(np.uint8)
            h, w, _ = q.shape
            yield q.reshape(h, w, terms, 3).transpose(0, 1, 3, 2).tobytes()

    chunks = [header.encode("ascii"), scale.astype("<f4").tobytes(), lo.astype("<f4").tobytes()]
    write_file(path, itertools.chain(chunks, rows()))
