"""``memory`` and ``sizes``: peak memory of a build in a child process, and
build against decode time from small to large stacks."""

import os
import shutil
import statistics
import subprocess
import sys

from ..synth.stack import SynthOptions, synth
from .common import Section, decode_only, table


def memory(ctx):
    """Peak resident memory of ``relume build`` in a child process, for hsh3 and rbf."""
    quick, work = ctx.quick, ctx.work
    count, size = (30, 1024) if quick else (100, 2048)
    folder = os.path.join(work, "memory")
    synth(folder, SynthOptions(size=size, lights=count, format="jpg", shadows=False, test_lights=1, noise=0))
    rows = []
    for basis in ("hsh3", "rbf"):
        seconds, peak = measured_build(folder, os.path.join(work, "memory.face"), basis)
        rows.append((f"{count} x {size}x{size} JPEG", basis, f"{peak:.0f}", f"{seconds:.1f}"))
    return table(("stack", "basis", "peak RSS MiB", "build s"), rows)


def measured_build(stack_dir, out, basis="hsh3"):
    """(seconds, peak resident MiB) of one build in a fresh child process.

    The peak is the child's own VmHWM: getrusage's ru_maxrss survives exec on
    Linux and would report the benchmark's own size whenever that is larger.
    """
    code = ("import re, sys, time; from relume.make.build import Options, build; t = time.perf_counter(); "
            "build(sys.argv[1], sys.argv[2], Options(basis=sys.argv[3])); seconds = time.perf_counter() - t; "
            "status = open('/proc/self/status').read(); "
            "print(seconds, re.search(r'VmHWM:\\s+(\\d+) kB', status).group(1))")
    out_text = subprocess.run([sys.executable, "-c", code, stack_dir, out, basis], check=True, capture_output=True,
                              text=True).stdout.split()
    shutil.rmtree(out, ignore_errors=True)
    return float(out_text[-2]), int(out_text[-1]) / 1024


def sizes(ctx):
    """Build against decode time, and peak memory, from small to large stacks."""
    quick, work = ctx.quick, ctx.work
    stacks = ([(512, 49), (1024, 49), (512, 12), (512, 105)] if quick else
              [(512, 49), (1024, 49), (2048, 49), (4096, 49), (1024, 12), (1024, 260)])
    rows = []
    for size, count in stacks:
        folder = os.path.join(work, f"size-{size}-{count}")
        synth(folder, SynthOptions(size=size, lights=count, format="jpg", shadows=False, test_lights=1, noise=0))
        decode = statistics.median(decode_only(folder) for _ in range(3))
        seconds, peak = measured_build(folder, os.path.join(work, "size.face"))
        rows.append((f"{count} x {size}x{size}", f"{size * size / 1e6:.2f}", f"{decode:.2f}", f"{seconds:.2f}",
                     f"{seconds / decode:.1f}", f"{peak:.0f}"))
        shutil.rmtree(folder)
        print(f"  {size}px x {count}: decode {decode:.2f} s, build {seconds:.2f} s, {peak:.0f} MiB", file=sys.stderr)
    return table(("JPEG stack", "MP", "decode s (median of 3)", "build s", "build / decode", "peak RSS MiB"), rows)


MEMORY = Section("memory", memory, "peak resident memory of a build in a child process")
SIZES = Section("sizes", sizes, "build against decode time, and peak memory, from small to large stacks")
