"""``serve``: requests/s and latency of ``relume serve``
on a small site under 32 concurrent clients (a new connection per request,
keep-alive, and with 300 silent connections open), optionally against
another checkout's server for a ratio. Measurements, not tests.
"""

from contextlib import ExitStack, contextmanager
import http.client
import os
import re
import socket
import statistics
import subprocess
import sys
import threading
import time

from ..core.paths import BUILDER
from ..make.build import Options, build
from .common import Section, synth_case, table


def serving(ctx):
    """Requests/s and latency of ``relume serve`` on a small site under 32 concurrent clients: a new
    connection per request, keep-alive, and a new connection per request while 300 connections that
    send nothing are open. With RELUME_BENCH_SERVE_BASELINE (a folder holding another ``relume``
    package, e.g. an older checkout's builder/), that one is measured too, interleaved, for a ratio."""
    quick, work = ctx.quick, ctx.work
    site = os.path.join(work, "site")
    stack = synth_case(work, "serve", size=512, lights=16, test_lights=0, format="jpg")[0][1]
    build(stack, os.path.join(site, "faces", "coin"), Options(tile_size=128, format="jpg"))
    paths = sorted("/" + os.path.relpath(os.path.join(d, f), site) + ("?v=bench" if f.endswith(".jpg") else "")
                   for d, _, files in os.walk(site) for f in files)
    servers = {"this": BUILDER}
    if os.environ.get("RELUME_BENCH_SERVE_BASELINE"):
        servers["baseline"] = os.environ["RELUME_BENCH_SERVE_BASELINE"]
    loads = (("32 clients, a connection per request", False, 0), ("32 clients, keep-alive", True, 0),
             ("32 clients, a connection per request, 300 stalled", False, 300))
    seconds, runs = (3, 1) if quick else (10, 3)
    measured = {}
    with ExitStack() as running:
        ports = {name: running.enter_context(served_site(site, path)) for name, path in servers.items()}
        for _ in range(runs):  # interleaved, so that both see the same noise
            for load, keep_alive, stalled in loads:
                for name, (port, pid) in ports.items():
                    row = serve_load(port, pid, paths, 32, seconds, keep_alive, stalled)
                    measured.setdefault((name, load), []).append(row)
                    print(f"  serve {name}, {load}: {row[0]:.0f} req/s, p99 {row[2]:.1f} ms", file=sys.stderr)
    rows = []
    for (name, load), results in measured.items():
        rps, p50, p99, mean, errors, threads, closed = (statistics.median(r[i] for r in results) for i in range(7))
        base = measured.get(("baseline", load)) if name == "this" else None
        ratio = f"{statistics.median(r[2] for r in base) / p99:.1f}x" if base else ""
        rows.append((name, load, f"{rps:.0f}", f"{p50:.1f}", f"{p99:.1f}", f"{mean:.1f}", f"{errors:.0f}",
                     f"{threads:.0f}", f"{closed:.0f}" if "stalled" in load else "", ratio))
    return (f"{len(paths)} files of a 512x512 face (tiles of 128 px, JPEG); each client fetches them in turn for "
            f"{seconds} s; median of {runs} run(s); server threads counted with the stalled connections open\n\n"
            + table(("server", "load", "requests/s", "p50 ms", "p99 ms", "mean ms", "errors", "server threads",
                     "stalled closed by the server", "p99 baseline / this"), sorted(rows, key=lambda r: r[1])))


@contextmanager
def served_site(site, pythonpath):
    """(port, pid) of ``relume serve SITE`` run with the ``relume`` package found on ``pythonpath``."""
    child = subprocess.Popen([sys.executable, "-m", "relume", "serve", site, "--port", "0"], stdout=subprocess.PIPE,
                             text=True, env=dict(os.environ, PYTHONPATH=pythonpath))
    try:
        yield int(re.search(r"127\.0\.0\.1:(\d+)/", child.stdout.readline()).group(1)), child.pid
    finally:
        child.terminate()
        child.wait(10)


def serve_load(port, pid, paths, clients, seconds, keep_alive, stalled=0):
    """(requests/s, p50 ms, p99 ms, mean ms, errors, server threads, stalled connections the server closed) of
    ``clients`` threads fetching ``paths`` in turn for ``seconds``, after opening ``stalled`` silent
    connections (held open until the end)."""
    silent = []
    for _ in range(stalled):
        try:
            silent.append(socket.create_connection(("127.0.0.1", port), timeout=5))
        except OSError:
            pass
    time.sleep(0.5)  # let the server take them in
    threads = server_threads(pid)
    latencies, errors = [], []
    stop = time.monotonic() + seconds

    def client(first):
        connection, i = None, first
        while time.monotonic() < stop:
            started = time.perf_counter()
            try:
                connection = connection or http.client.HTTPConnection("127.0.0.1", port, timeout=10)
                connection.request("GET", paths[i % len(paths)])
                response = connection.getresponse()
                response.read()
                ok = response.status == 200
            except (OSError, http.client.HTTPException):
                ok = False
            (latencies if ok else errors).append(time.perf_counter() - started)
            if connection and not (ok and keep_alive):
                connection.close()
                connection = None
            i += 1
        if connection:
            connection.close()

    workers = [threading.Thread(target=client, args=(k * len(paths) // clients,)) for k in range(clients)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    closed = sum(map(closed_by_peer, silent))
    for s in silent:
        s.close()
    cuts = statistics.quantiles(latencies, n=100) if len(latencies) > 1 else [float("nan")] * 99
    mean = statistics.fmean(latencies) if latencies else float("nan")
    return len(latencies) / seconds, 1000 * cuts[49], 1000 * cuts[98], 1000 * mean, len(errors), threads, closed


def server_threads(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            return int(next(line.split()[1] for line in f if line.startswith("Threads:")))
    except OSError:  # not Linux
        return float("nan")


def closed_by_peer(connection):
    connection.setblocking(False)
    try:
        return connection.recv(1) == b""
    except BlockingIOError:
        return False
    except OSError:  # reset
        return True


SERVE = Section("serve", serving, "requests/s and latency of relume serve under load, optionally against a baseline")
