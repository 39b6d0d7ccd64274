"""Build time of one stack by two revisions of the builder, stage by stage.

    .venv/bin/python tools/bench-revisions.py OLD-REV STACK [RUNS]

OLD-REV is checked out (git worktree) beside the repository; each build runs in its own child process
(the old checkout's builder, then this one's, in turn, RUNS times: 3 by default), with the stack's
decode-only time measured between them. Prints medians as Markdown, with CPU time (less sensitive
than wall time to what else shares the machine, though not to its clock). The two builders share
this checkout's virtual environment, so OLD-REV must need nothing it lacks.
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = r"""
import json, resource, sys, time
from relume.make.build import Options, build
stages = {}
start = time.perf_counter()
build(sys.argv[1], sys.argv[2], Options(basis="hsh3"), timings=stages)
stages["whole build"] = time.perf_counter() - start
own, children = (resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
stages["CPU s (decoding child included)"] = sum(u.ru_utime + u.ru_stime for u in (own, children))
stages["peak RSS MiB"] = own.ru_maxrss / 1024
print(json.dumps(stages))
"""
DECODE = "import sys; from relume.bench.common import decode_only; print(decode_only(sys.argv[1]))"


def _run(code, builder, *args):
    env = {**os.environ, "PYTHONPATH": builder}
    out = subprocess.check_output([sys.executable, "-c", code, *args], env=env, stderr=subprocess.DEVNULL)
    return json.loads(out.splitlines()[-1])


def main(old, stack, runs=3):
    with tempfile.TemporaryDirectory() as work:
        checkout = os.path.join(work, "old")
        subprocess.run(["git", "-C", HERE, "worktree", "add", "-q", "--detach", checkout, old], check=True)
        try:
            builders = {old: os.path.join(checkout, "builder"), "this checkout": os.path.join(HERE, "builder")}
            times = {name: [] for name in builders}
            decode = []
            for _ in range(runs):
                decode.append(_run(DECODE, builders["this checkout"], stack))
                for name, builder in builders.items():
                    times[name].append(_run(BUILD, builder, stack, os.path.join(work, "face")))
        finally:
            subprocess.run(["git", "-C", HERE, "worktree", "remove", "--force", checkout], check=True)
    floor = statistics.median(decode)
    print(f"{stack}: decoding every image to bytes {floor:.3f} s (median of {runs})\n")
    print(f"| stage | {' | '.join(times)} |\n|---|{'---|' * len(times)}")
    for stage in times["this checkout"][0]:
        medians = (statistics.median(run.get(stage, 0.0) for run in builds) for builds in times.values())
        print(f"| {stage} | " + " | ".join(f"{m:.3f}" for m in medians) + " |")
    ratios = (statistics.median(run["whole build"] for run in builds) / floor for builds in times.values())
    print("| build / decode | " + " | ".join(f"{r:.2f}" for r in ratios) + " |")

if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__.strip().splitlines()[2].strip())
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) == 4 else 3)
