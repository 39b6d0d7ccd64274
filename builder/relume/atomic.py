"""Writing atomically: a folder, a file or an image is made under a hidden
name beside its destination, then renamed into place, so that a failure or
an interrupt leaves the old one (or nothing) where it was."""

from contextlib import contextmanager
import os
import shutil
import tempfile

import numpy as np
import OpenImageIO as oiio

from .errors import InputError


@contextmanager
def folder_beside(out):
    """Yield a new hidden folder beside ``out``; on success it replaces ``out``."""
    parent = os.path.dirname(os.path.abspath(out))
    os.makedirs(parent, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(os.path.abspath(out))}.", dir=parent)
    try:
        yield tmp
        _replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _replace(tmp, out):
    """Move the finished folder into place, then drop the old one."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)  # mkdtemp made it private
    old = None
    if os.path.exists(out):
        old = tmp + ".old"
        os.rename(out, old)
    os.rename(tmp, out)
    if old:
        shutil.rmtree(old, ignore_errors=True)


@contextmanager
def file_beside(path):
    """Yield a hidden path beside ``path`` (same suffix, for writers that go
    by it); on success it replaces ``path``."""
    folder, name = os.path.split(os.path.abspath(path))
    tmp = os.path.join(folder, f".{os.getpid()}.{name}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_file(path, chunks):
    """Write byte strings to ``path``."""
    with file_beside(path) as tmp, open(tmp, "wb") as f:
        for chunk in chunks:
            f.write(chunk)


OIIO_TYPES = {np.dtype(np.uint8): oiio.UINT8, np.dtype(np.uint16): oiio.UINT16}


def write_image(path, pixels, attributes=()):
    """Write (H, W, C) uint8 or uint16 pixels through OpenImageIO, with
    ``attributes`` ((name, value) pairs) on its spec."""
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], OIIO_TYPES[pixels.dtype])
    for name, value in attributes:
        spec.attribute(name, value)
    with file_beside(path) as tmp:
        out = oiio.ImageOutput.create(tmp)
        if out is None or not out.open(tmp, spec):
            raise InputError(path, f"cannot write image ({oiio.geterror().strip()})")
        ok = out.write_image(np.ascontiguousarray(pixels))
        out.close()
        if not ok:
            raise InputError(path, f"cannot write image ({out.geterror().strip()})")
