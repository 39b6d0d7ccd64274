"""A stack's bands of rows decoded in a child process, one band ahead of the caller.

OpenImageIO's Python binding holds the GIL while it reads scanlines, so a reader thread stops
every other thread of the build (the fit, the photometric stereo) while it decodes: on two cores
the build ran one stage at a time. A forked child decodes instead, into two buffers of shared
memory that it and the caller take in turns. Anonymous shared memory dies with the processes, so
a killed build leaves nothing behind; the child exits when the caller closes its end or dies.
"""

import mmap
import multiprocessing
import os
import signal
import sys
import warnings

import numpy as np

from ..core.errors import ReportedError
from ..core.imageio import RowReader
from ..core.orphans import die_with_parent


class BandReader:
    """Decodes ``spans`` ([(y0, y1)]) of the images ``paths`` as ``(N, y1 - y0, W, C)`` arrays of
    ``dtype``; an image that does not decode raises its InputError in the caller. ``decoders``
    children share the images between them, for a caller that only waits (a sampling pass)."""

    def __init__(self, paths, width, channels, dtype, spans, decoders=1):
        self.shape = (len(paths), width, channels)
        self.dtype, self.spans = np.dtype(dtype), spans
        size = len(paths) * max(y1 - y0 for y0, y1 in spans) * width * channels * self.dtype.itemsize
        self.buffers = [mmap.mmap(-1, max(size, 1)) for _ in range(2)]
        self.conns, self.pids = [], []
        sys.stdout.flush()
        sys.stderr.flush()
        for images in np.array_split(np.arange(len(paths)), max(1, min(decoders, len(paths)))):
            self._fork(paths, images, spans)
        if spans:
            self._ask(0)

    def _fork(self, paths, images, spans):
        """A child decoding ``images`` (indices into ``paths``) of each band asked for."""
        conn, child = multiprocessing.Pipe()
        parent = os.getpid()
        with warnings.catch_warnings():  # the child only decodes: the threads it does not inherit are not its business
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
        if pid == 0:  # the child: never returns into the caller's code
            code = 0
            try:
                die_with_parent(parent)  # a caller killed mid-band leaves no decoder behind
                for end in (conn, *self.conns):  # the caller's ends: closing them must reach the children
                    end.close()
                _serve(child, paths, images, self.buffers, self.shape, self.dtype, spans)
            except BaseException:
                code = 1
            finally:
                os._exit(code)
        child.close()
        self.conns.append(conn)
        self.pids.append(pid)

    def band(self, k):
        """Band ``k`` (asked for in order, each once): a view of shared memory, valid until band k + 1 is asked for."""
        replies = []
        for conn in self.conns:
            try:
                replies.append(conn.recv())
            except EOFError:
                raise RuntimeError("band reader: the decoding process died") from None
        failed = next((reply for reply in replies if reply), None)  # the first image's failure, as one reader says
        if failed:
            raise failed
        if k + 1 < len(self.spans):
            self._ask(k + 1)
        y0, y1 = self.spans[k]
        n, w, c = self.shape
        return np.ndarray((n, y1 - y0, w, c), self.dtype, buffer=self.buffers[k % 2])

    def _ask(self, k):
        for conn in self.conns:
            conn.send(k)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        for conn in self.conns:
            conn.close()
        for pid in self.pids:
            try:
                os.kill(pid, signal.SIGKILL)  # it may be decoding a band no one will read
            except ProcessLookupError:
                pass
            os.waitpid(pid, 0)
        for b in self.buffers:
            b.close()


def _serve(conn, paths, images, buffers, shape, dtype, spans):
    """The child's loop: decode its ``images`` of each band asked for into its buffer; reply None, or the exception."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the caller's to handle; its death ends us
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    inputs = {i: RowReader(paths[i]) for i in images}
    n, w, c = shape
    while True:
        try:
            k = conn.recv()
        except EOFError:
            return
        y0, y1 = spans[k]
        band = np.ndarray((n, y1 - y0, w, c), dtype, buffer=buffers[k % 2])
        try:
            for i, inp in inputs.items():
                band[i] = inp.rows(y0, y1, c, dtype)
            conn.send(None)
        except ReportedError as e:
            conn.send(e)
        except Exception as e:  # a bug: the caller raises it, with the child's words
            conn.send(RuntimeError(f"band reader: {type(e).__name__}: {e}"))
