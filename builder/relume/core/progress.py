"""Progress bars on a terminal, silence when piped."""

import sys

from tqdm import tqdm


def bar(iterable=None, total=None, desc=None):
    """A tqdm bar on stderr, disabled unless stderr is a terminal."""
    return tqdm(iterable, total=total, desc=desc, unit="", leave=False, file=sys.stderr,
                disable=not sys.stderr.isatty(), dynamic_ncols=True)


def warn(message):
    """One warning line on stderr."""
    print(f"relume: warning: {message}", file=sys.stderr)
