"""The exceptions that mean "not a bug" (exit status 2): the user's input is
wrong (``InputError``), an output cannot be written (``OutputError``), or a
collection file has problems (``ContentErrors``, a line each).

The command line prints ``str(error)`` as one line on stderr and exits with
status 2; no traceback, nothing half-written.
"""


class ReportedError(Exception):
    """A failure the user can act on: the message names the file (and line) and what is wrong."""

    def __init__(self, path, message, line=None):
        self.path = str(path)
        self.line = line
        self.message = message
        where = self.path if line is None else f"{self.path}:{line}"
        super().__init__(f"{where}: {message}")

    def __reduce__(self):  # raised in a worker process or on a cluster, it must cross back whole
        return type(self), (self.path, self.message, self.line)


class InputError(ReportedError):
    """Bad input: a missing or corrupt file, a wrong value, a bad option."""


class OutputError(ReportedError):
    """An output that cannot be written (a full or read-only disk, a suffix
    no writer takes): the message names the output as the user gave it."""


class ContentErrors(Exception):
    """Every problem of a collection file, one ``FILE:LINE:COL: message`` line each
    (and the warnings found on the way, for the editor, which shows them too)."""

    def __init__(self, path, problems, warnings=()):
        self.path, self.problems, self.warnings = path, problems, list(warnings)
        super().__init__("\n".join(f"{path}:{p.line}:{p.column}: {p.message}" for p in problems))
