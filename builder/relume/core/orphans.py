"""No process of a build outlives it: each child asks Linux to kill it when its parent dies."""

import ctypes
import os
import signal
import sys

_PR_SET_PDEATHSIG = 1


def die_with_parent(parent):
    """Have this process killed when ``parent`` (its parent's pid, taken before it started) dies,
    and end it now if that already happened. Linux only; elsewhere, nothing."""
    if not sys.platform.startswith("linux"):
        return
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before the request took hold
        os._exit(1)
