"""Writing a folder atomically: build it hidden beside its destination, then
rename it into place, so that a failure or an interrupt leaves the old one
(or nothing) where it was."""

from contextlib import contextmanager
import os
import shutil
import tempfile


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
