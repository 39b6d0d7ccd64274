"""The relume command line for a browser test file's many renders, in one
process: each line on stdin is a JSON list of arguments, run through
``relume.cli.main`` as ``python -m relume`` runs them; each answer is a JSON
line {"status", "stdout", "stderr"}. A render then costs its own work, not
the 0.6 s of starting Python and importing numpy, OpenCV and OpenImageIO.
"""

import contextlib
import io
import json
import os
import sys

from relume.cli import main


def serve():
    answers = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)  # what a library prints at file level lands in stderr, never among the answers
    for line in sys.stdin:
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                status = main(json.loads(line))
            except SystemExit as e:  # argparse's refusals
                status = e.code
        answers.write(json.dumps({"status": status, "stdout": out.getvalue(), "stderr": err.getvalue()}) + "\n")
        answers.flush()


if __name__ == "__main__":
    serve()
