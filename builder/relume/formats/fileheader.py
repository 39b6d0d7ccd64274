"""The field's binary files (``.rti``, ``.ptm``): a text header read token
by token, then binary data read or memory-mapped, every failure naming the
file (and the header's line)."""

import os

import numpy as np

from ..core.errors import InputError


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
