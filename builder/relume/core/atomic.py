"""Writing atomically: a folder, a file or an image is made under a hidden
name beside its destination, then swapped into place, so that a failure, an
interrupt or a kill leaves the old one (or the new one) where it was.

A folder is swapped with one exchange rename (``renameat2`` with
``RENAME_EXCHANGE``) where the kernel and file system have it; elsewhere
with two renames, and a kill between them leaves the old folder under a
hidden ``.old`` name that the next write of the same destination puts back.
Every writer holds a lock on its hidden copy (``flock``: the kernel drops it
when the process dies, even by ``kill -9``), so the next writer of the same
destination can tell a dead build's leftovers from a live one's and remove
them.
"""

from contextlib import contextmanager
import ctypes
import errno
import fcntl
import os
import re
import shutil
import signal
import tempfile

from .errors import OutputError, ReportedError

_AT_FDCWD = -100
_RENAME_EXCHANGE = 2
_LIBC = ctypes.CDLL(None, use_errno=True)
_SIGNALS = {signal.SIGINT, signal.SIGTERM}
_HELD = set()  # this process's hidden copies: files written inside them need no lock (and must not wait on ours)


@contextmanager
def folder_beside(out):
    """Yield a new hidden folder beside ``out``; on success it replaces ``out``.

    Any OSError while making or swapping it names ``out``, never the hidden folder.
    """
    out = os.path.abspath(out)
    tmp = hold = None
    try:
        with _reported(out):
            parent = _parent(out)
            with locked(parent), _signals_held():  # an interrupt lands once tmp is known, to be removed
                _recover(out)
                tmp = tempfile.mkdtemp(prefix=_prefix(out), suffix=".new", dir=parent)
                hold = _hold(tmp)
        with _reported(out, tmp):
            yield tmp
            os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp made it private
            with _signals_held():
                with locked(parent):  # no other writer recovers between our renames
                    replaced = _swap(tmp, out)
                if replaced:
                    shutil.rmtree(replaced, ignore_errors=True)
    except BaseException:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        if hold is not None:
            _release(hold, tmp)


@contextmanager
def file_beside(path):
    """Yield a hidden path beside ``path`` (same suffix, for writers that go
    by it); on success it replaces ``path``."""
    path = os.path.abspath(path)
    hold = tmp = None
    try:
        with _reported(path):
            parent = _parent(path)
            with locked(parent), _signals_held():  # an interrupt lands once tmp is known, to be removed
                _recover(path)
                hold, tmp = tempfile.mkstemp(prefix=_prefix(path), suffix=f".new{os.path.splitext(path)[1]}",
                                             dir=parent)
                fcntl.flock(hold, fcntl.LOCK_EX)
        with _reported(path, tmp):
            yield tmp
            os.chmod(tmp, 0o666 & ~_umask())
            with _signals_held():
                os.replace(tmp, path)
    finally:
        if hold is not None:
            os.close(hold)
        if tmp and os.path.exists(tmp):
            os.remove(tmp)


@contextmanager
def scratch_folder(prefix):
    """Yield a new folder in the temporary directory (``TMPDIR``) named ``prefix`` + 8 characters,
    removed after the block; the ones that killed processes left under the prefix are removed first."""
    parent = tempfile.gettempdir()
    with locked(parent):  # no other process takes ours for a dead one's before we hold it
        for name in os.listdir(parent):
            path = os.path.join(parent, name)
            if name.startswith(prefix) and os.path.isdir(path) and not _is_held(path):
                shutil.rmtree(path, ignore_errors=True)
        tmp = tempfile.mkdtemp(prefix=prefix)
        hold = _hold(tmp)
    try:
        yield tmp
    finally:
        _release(hold, tmp)
        shutil.rmtree(tmp, ignore_errors=True)


def recover(path):
    """Before reading ``path``: put back a folder that a killed swap left
    hidden (where ``path`` is writable; a reader that cannot write skips it)."""
    path = os.path.abspath(path)
    try:
        with locked(os.path.dirname(path)):
            _recover(path)
    except OSError:
        pass


def _recover(out):
    """Put back a folder that a killed swap left hidden, and remove the hidden
    copies of writes of ``out`` that died; leaves those of live ones."""
    parent, pattern = os.path.dirname(out), _leftover_pattern(out)
    try:
        names = sorted(n for n in os.listdir(parent) if pattern.match(n))
    except FileNotFoundError:
        return
    dead = [os.path.join(parent, n) for n in names if not _is_held(os.path.join(parent, n))]
    for path in dead:
        if path.endswith(".old") and not os.path.lexists(out):
            os.rename(path, out)  # the old folder, whole: the swap never got to put the new one in
    for path in dead:
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, ignore_errors=True)
        elif os.path.lexists(path):
            os.remove(path)


def _swap(tmp, out):
    """Move the finished folder ``tmp`` to ``out``; returns where the old one now is (None if there was none)."""
    if not os.path.lexists(out):
        os.rename(tmp, out)
        return None
    if _exchange(tmp, out):
        return tmp  # tmp now holds the old folder
    old = tmp[: -len(".new")] + ".old"
    os.rename(out, old)
    os.rename(tmp, out)
    return old


def _exchange(a, b):
    """Swap two paths in one step; False where the kernel or file system cannot."""
    if os.environ.get("RELUME_NO_EXCHANGE"):  # for testing the two-rename path
        return False
    if _LIBC.renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), b)


@contextmanager
def _signals_held():
    """Hold SIGINT and SIGTERM until the block ends, so that no interrupt lands between two renames."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextmanager
def locked(folder):
    """Hold ``folder``'s lock: writers beside each other take turns to recover, create and swap."""
    if os.path.realpath(folder) in _HELD:
        yield
        return
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _hold(path):
    """A descriptor of ``path`` holding its lock, which marks it as a live build's."""
    fd = os.open(path, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)
    _HELD.add(os.path.realpath(path))
    return fd


def _release(fd, path):
    _HELD.discard(os.path.realpath(path))
    os.close(fd)


def _is_held(path):
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except BlockingIOError:
        return True
    finally:
        os.close(fd)


def _prefix(out):
    return f".{os.path.basename(out)}."


def _leftover_pattern(out):
    """Names of hidden copies of ``out``: ``.NAME.`` + mkdtemp's 8 characters + ``.new`` or ``.old``."""
    return re.compile(rf"^{re.escape(_prefix(out))}[a-z0-9_]{{8}}\.(new|old)({re.escape(os.path.splitext(out)[1])})?$")


def _parent(out):
    parent = os.path.dirname(out)
    os.makedirs(parent, exist_ok=True)
    return parent


def _umask():
    umask = os.umask(0)
    os.umask(umask)
    return umask


# Conditions of the disk written to, whichever file met them first.
_DISK_ERRORS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EFBIG}


@contextmanager
def _reported(out, tmp=None):
    """Report a failure to write as one line that names ``out`` (the user's
    path), never the hidden copy; errors of reading pass through."""
    try:
        yield
    except ReportedError as e:
        if tmp and tmp in e.path:
            raise type(e)(e.path.replace(tmp, out), e.message, e.line) from None
        raise
    except OSError as e:
        if tmp and not _about_output(e, tmp):
            raise
        raise OutputError(out, f"cannot write ({_reason(e, tmp or out, out)})") from None


def _reason(error, hidden, out):
    """Why a write failed, in a few words: shutil.copytree's error lists every file that failed, each
    with its reason; the first reason says it (a full disk fails them all alike)."""
    if isinstance(error, shutil.Error) and error.args and isinstance(error.args[0], list) and error.args[0]:
        why = str(error.args[0][0][-1])
        return re.sub(r"^\[Errno \d+\] ", "", why).split(":")[0]
    return error.strerror or str(error).replace(hidden, out)


def _about_output(error, tmp):
    names = [str(n) for n in (error.filename, error.filename2) if n is not None]
    return error.errno in _DISK_ERRORS or any(n.startswith(tmp) for n in names) or tmp in str(error)


def write_file(path, chunks):
    """Write byte strings to ``path``."""
    with file_beside(path) as tmp, open(tmp, "wb") as f:
        for chunk in chunks:
            f.write(chunk)

