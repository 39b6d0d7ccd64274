"""What the terminal shows: progress bars (silence when piped), warnings, and
nothing of what C libraries print by themselves."""

from contextlib import contextmanager
import os
import sys

_SILENT = False  # a worker's bars would fight the one bar of the process it works for
_KEPT = None  # a list while a worker keeps its warnings to send back (its stderr is not the user's)


def bar(iterable=None, total=None, desc=None, unit=""):
    """A tqdm bar on stderr, disabled unless stderr is a terminal."""
    from tqdm import tqdm  # here: its import is 0.1 s of every command that shows no bar (render, validate)

    return tqdm(iterable, total=total, desc=desc, unit=unit, leave=False, file=sys.stderr,
                disable=_SILENT or not sys.stderr.isatty(), dynamic_ncols=True)


def silence_bars():
    """No bars in this process from now on (a worker process's initializer)."""
    global _SILENT
    _SILENT = True


def warn(message):
    """One warning line on stderr (kept instead, inside ``kept_warnings``)."""
    line = f"relume: warning: {message}"
    if _KEPT is not None:
        _KEPT.append(line)
    else:
        print(line, file=sys.stderr)


@contextmanager
def kept_warnings():
    """The warnings of the block, as lines, kept for the process the work is for (a worker
    process's or a Dask worker's stderr is not the terminal the user watches)."""
    global _KEPT
    outer, _KEPT = _KEPT, []
    try:
        yield _KEPT
    finally:
        _KEPT = outer


def say_warnings(lines):
    """Print warning lines that another process kept (``kept_warnings``)."""
    for line in lines:
        print(line, file=sys.stderr)


@contextmanager
def quiet_libraries():
    """Keep C decoders (libpng prints its own 'libpng error' lines) off the
    terminal: file descriptor 2 goes to /dev/null while Python's sys.stderr,
    which carries our messages, progress bars and any traceback, keeps the
    real one."""
    sys.stderr.flush()
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 2)
    os.close(null)
    stream = sys.stderr
    sys.stderr = os.fdopen(os.dup(saved), "w", buffering=1)
    try:
        yield
    finally:
        sys.stderr.flush()
        sys.stderr.close()
        sys.stderr = stream
        os.dup2(saved, 2)
        os.close(saved)
