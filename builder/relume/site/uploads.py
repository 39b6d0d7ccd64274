"""Media a curator adds in the editor: written under the collection's folder
(``media/`` unless another subfolder is named) under a name that any web
server and any file system take, never over another file.

A name is a file name, not a path; a folder stays inside the collection's
folder (``..``, absolute paths and links leading out are refused), so an
upload can put nothing anywhere else.
"""

import hashlib
import itertools
import os
import re
import tempfile
import unicodedata

from ..core.errors import InputError, ReportedError
from .document import sync_folder

EXTENSIONS = ("jpg", "jpeg", "png", "webp", "svg", "mp3", "ogg", "mp4", "webm", "vtt")  # what the kiosk shows
MAX_BYTES = 2**30
DEFAULT_FOLDER = "media"
LONGEST_STEM = 80
# Letters that NFKD does not take apart into ASCII and a mark.
LETTERS = str.maketrans({"ß": "ss", "æ": "ae", "Æ": "ae", "œ": "oe", "Œ": "oe", "ø": "o", "Ø": "o", "ł": "l",
                         "Ł": "l", "đ": "d", "Đ": "d", "ð": "d", "Ð": "d", "þ": "th", "Þ": "th", "ı": "i"})


def _umask():
    """The process's umask, read once (on import, before the editor's threads start): reading it means
    setting it, which is not safe while other threads create files."""
    umask = os.umask(0)
    os.umask(umask)
    return umask


UMASK = _umask()


class Outside(ReportedError):
    """A name or folder that would put a file outside the collection's folder."""


class NotMedia(InputError):
    """A file of a kind the kiosk does not show."""


def safe_name(name):
    """``name`` as lowercase ASCII letters, digits, '-' and '_' with one allowed '.ext'."""
    if not name or any(c in name for c in "/\\\0") or name in (".", ".."):
        raise Outside(name or "(no name)", "a media file's name is a file name, not a path")
    stem, dot, extension = name.rpartition(".")
    extension = extension.lower() if dot else ""
    if extension not in EXTENSIONS:
        raise NotMedia(name, f"not a kind of media the kiosk shows (it shows .{', .'.join(EXTENSIONS)} files)")
    ascii_stem = unicodedata.normalize("NFKD", stem.translate(LETTERS)).encode("ascii", "ignore").decode("ascii")
    stem = re.sub(r"[^a-z0-9_-]+", "-", ascii_stem.lower())
    stem = re.sub(r"-{2,}", "-", stem).strip("-_")[:LONGEST_STEM].strip("-_")
    return f"{stem or 'media'}.{extension}"


def target_folder(collection_folder, folder=None):
    """(absolute folder, its POSIX path relative to the collection's folder) where an upload goes."""
    given = DEFAULT_FOLDER if folder is None else folder
    parts = [p for p in given.replace("\\", "/").split("/") if p not in ("", ".")]
    root = os.path.realpath(collection_folder)
    if given.startswith(("/", "\\")) or "\0" in given or any(p == ".." or p.startswith(".") for p in parts):
        raise Outside(given, "the folder must be a plain folder inside the collection's folder")
    found = os.path.realpath(os.path.join(root, *parts))
    if found != root and not found.startswith(root + os.sep):
        raise Outside(given, "leads outside the collection's folder")
    return found, "/".join(parts)


def store(collection_folder, name, chunks, folder=None):
    """Write the uploaded bytes (an iterable of byte strings) under a safe ``name`` in ``folder``; returns
    the file's POSIX path relative to the collection's folder. A different file of that name is kept and
    the upload gets a ``-2``, ``-3``... suffix; an identical one is reused."""
    safe = safe_name(name)
    where, relative = target_folder(collection_folder, folder)
    os.makedirs(where, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".upload.", suffix=".tmp", dir=where)
    try:
        with os.fdopen(fd, "wb") as f:
            hashed = hashlib.sha256()
            for chunk in chunks:
                hashed.update(chunk)
                f.write(chunk)
            f.flush()
            os.fchmod(f.fileno(), 0o666 & ~UMASK)
            os.fsync(f.fileno())
        size = os.path.getsize(tmp)
        if not size:
            raise NotMedia(name, "the file is empty")
        stored = _claim(tmp, where, safe, size, hashed.digest())
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    sync_folder(where)
    return f"{relative}/{stored}" if relative else stored


def _claim(tmp, where, safe, size, digest):
    """The name ``tmp`` ends up under: the first free one (linked, so nothing is overwritten) or an identical file's."""
    stem, extension = safe.rsplit(".", 1)
    for n in itertools.count(1):
        name = safe if n == 1 else f"{stem}-{n}.{extension}"
        path = os.path.join(where, name)
        if os.path.lexists(path):
            if _same(path, size, digest):
                return name
            continue
        try:
            os.link(tmp, path)  # fails where the name was taken meanwhile, unlike a rename
        except FileExistsError:
            continue
        except OSError:  # a file system without hard links
            os.rename(tmp, path)
        return name


def _same(path, size, digest):
    if os.path.islink(path) or not os.path.isfile(path) or os.path.getsize(path) != size:
        return False
    hashed = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 20):
            hashed.update(chunk)
    return hashed.digest() == digest
