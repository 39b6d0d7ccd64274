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
    ``dtype``; an image that does not decode raises its InputError in the caller."""

    def __init__(self, paths, width, channels, dtype, spans):
        self.shape = (len(paths), width, channels)
        self.dtype, self.spans = np.dtype(dtype), spans
        size = len(paths) * max(y1 - y0 for y0, y1 in spans) * width * channels * self.dtype.itemsize
        self.buffers = [mmap.mmap(-1, max(size, 1)) for _ in range(2)]
        self.conn, child = multiprocessing.Pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        parent = os.getpid()
        with warnings.catch_warnings():  # the child only decodes: the threads it does not inherit are not its business
            warnings.simplefilter("ignore", DeprecationWarning)
            self.pid = os.fork()
        if self.pid == 0:  # the child: never returns into the caller's code
            code = 0
            try:
                die_with_parent(parent)  # a caller killed mid-band leaves no decoder behind
                self.conn.close()
                _serve(child, paths, self.buffers, self.shape, self.dtype, spans)
            except BaseException:
                code = 1
            finally:
                os._exit(code)
        child.close()
        if spans:
            self._ask(0)

    def band(self, k):
        """Band ``k`` (asked for in order, each once): a view of shared memory, valid until band k + 1 is asked for."""
        try:
            failed = self.conn.recv()
        except EOFError:
            raise RuntimeError("band reader: the decoding process died") from None
        if failed:
            raise failed
        if k + 1 < len(self.spans):
            self._ask(k + 1)
        y0, y1 = self.spans[k]
        n, w, c = self.shape
        return np.ndarray((n, y1 - y0, w, c), self.dtype, buffer=self.buffers[k % 2])

    def _ask(self, k):
        self.conn.send(k)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.conn.close()
        try:
            os.kill(self.pid, signal.SIGKILL)  # it may be decoding a band no one will read
        except ProcessLookupError:
            pass
        os.waitpid(self.pid, 0)
        for b in self.buffers:
            b.close()


def _serve(conn, paths, buffers, shape, dtype, spans):
    """The child's loop: decode each band asked for into its buffer; reply None, or the exception."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the caller's to handle; its death ends us
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    inputs = [RowReader(p) for p in paths]
    n, w, c = shape
    while True:
        try:
            k = conn.recv()
        except EOFError:
            return
        y0, y1 = spans[k]
        band = np.ndarray((n, y1 - y0, w, c), dtype, buffer=buffers[k % 2])
        try:
            for i, inp in enumerate(inputs):
                band[i] = inp.rows(y0, y1, c, dtype)
            conn.send(None)
        except ReportedError as e:
            conn.send(e)
        except Exception as e:  # a bug: the caller raises it, with the child's words
            conn.send(RuntimeError(f"band reader: {type(e).__name__}: {e}"))
