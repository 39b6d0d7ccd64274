"""What an input path is, and its reader: a registry, asked in turn.

Each reader is a module that answers ``claims(path)`` (is this mine?) and
``read(path)``, and says what it gives: ``FITTED`` coefficients (tiled as
they are) or a stack to fit, ``TILED`` or not (levels and tiles that
``relume render`` reads, or one full-resolution level). A new kind of input
is one new module added to ``READERS``; nothing else names them.
"""

import os

from ..core.errors import InputError
from ..fit import stack
from . import facefolder, planeimages, ptmfile, rtifile

READERS = (stack, rtifile, ptmfile, planeimages, facefolder)


def reader_for(path):
    """The reader that claims ``path``; InputError when none does."""
    reader = _claimant(path)
    if reader is not None:
        return reader
    if not os.path.exists(path):
        raise InputError(path, "no such file or folder")
    if os.path.isdir(path):
        raise InputError(path, "folder holds no .lp light file and is not a face")
    known = "; ".join(r.NAME for r in READERS)
    raise InputError(path, f"Relume reads {known}")


def open_input(path):
    """A Stack or the Coefficients of fitted input, from whichever reader claims ``path``."""
    return reader_for(path).read(path)


def open_coefficients(path):
    """The Coefficients of fitted input; InputError when ``path`` is a stack (or nothing Relume reads)."""
    reader = reader_for(path)
    if not reader.FITTED:
        raise InputError(path, f"is {reader.NAME}, not a face or fitted file: relume build it first")
    return reader.read(path)


def is_fitted(path):
    """Whether ``path`` is fitted input (coefficients) rather than a stack or nothing Relume reads."""
    reader = _claimant(path)
    return reader is not None and reader.FITTED


def is_tiled(path):
    """Whether ``path`` has levels and tiles to render from (a face in the Deep Zoom or tarzoom layout)."""
    reader = _claimant(path)
    return reader is not None and reader.TILED


def _claimant(path):
    return next((r for r in READERS if r.claims(path)), None)
