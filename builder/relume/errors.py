"""The one exception that means "the user's input is wrong" (exit status 2)."""


class InputError(Exception):
    """Bad input: the message names the file (and line) and what is wrong.

    The command line prints ``str(error)`` as one line on stderr and exits
    with status 2; no traceback, nothing written.
    """

    def __init__(self, path, message, line=None):
        self.path = str(path)
        self.line = line
        self.message = message
        where = self.path if line is None else f"{self.path}:{line}"
        super().__init__(f"{where}: {message}")
