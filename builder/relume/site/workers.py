"""Where a site's face builds run: in this process, in worker processes on this machine, or on a
Dask cluster (``dask scheduler`` and ``dask worker``, which read the stacks and write the store
through paths they share with this machine). Each runner yields the faces' names as they finish.
A failed build stops the others; faces that finished stay in the store for the next build.
"""

from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
import multiprocessing
import os
import signal
import socket
from urllib.parse import urlsplit

from ..core import progress
from ..core.errors import InputError, ReportedError
from ..core.orphans import die_with_parent
from .faces import make_face


class WorkerLost(ReportedError):
    """A worker died (killed, out of memory) and its face was not rebuilt."""


def run_faces(tasks, jobs=1, scheduler=None):
    """Yield the name of each face of ``tasks`` ([(FaceSource, stamp, store)]) as it finishes."""
    if scheduler:
        yield from _on_cluster(tasks, scheduler)
    elif jobs <= 1 or len(tasks) <= 1:
        for task in tasks:
            yield make_face(*task)
    else:
        yield from _in_processes(tasks, jobs)


def _in_processes(tasks, jobs):
    def lost(task):
        # the pool breaks every face under way at once: this one's worker, or another's, died
        return WorkerLost(task[0].name, "a worker process died while this face or another was being built "
                                        "(killed, or out of memory); the faces that finished are kept: build "
                                        "the site again to go on")

    for result in in_processes(_make_face_elsewhere, tasks, jobs, lost):
        yield _reported(result)


def in_processes(function, tasks, jobs, lost):
    """Yield ``function(*task)`` for each of ``tasks`` as it finishes, in up to ``jobs`` worker
    processes that die with this one; ``lost(task)`` is the error raised if a worker dies."""
    # spawn: fork would copy the caller's threads' locks half-held, and workers forked by a forkserver
    # outlive a killed build (their parent is the server, not the build)
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=context, initializer=_worker_started,
                               initargs=(os.getpid(),))
    running = {pool.submit(function, *task): task for task in tasks}
    finished = False
    try:
        for done in as_completed(running):
            try:
                yield done.result()
            except BrokenProcessPool:
                raise lost(running[done]) from None
        finished = True
    finally:
        if not finished:  # an interrupt or a failure: the tasks under way are not waited for
            for process in list(pool._processes.values()):  # concurrent.futures has no public way before 3.14
                process.kill()
        pool.shutdown(wait=finished, cancel_futures=True)


def _make_face_elsewhere(*task):
    """``make_face`` in a worker: (the face's name, the warnings its build gave)."""
    with progress.kept_warnings() as warnings:
        return make_face(*task), warnings


def _reported(result):
    name, warnings = result
    progress.say_warnings(warnings)
    return name


def _worker_started(parent):
    """A worker process's start: no bars of its own, Ctrl-C left to the process it works for, and
    death with it (a killed site build leaves no worker building on)."""
    progress.silence_bars()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent)


def _on_cluster(tasks, address):
    try:
        from distributed import Client, as_completed as finished
        from distributed.scheduler import KilledWorker
    except ImportError:
        raise InputError(address, "--scheduler needs Dask: pip install 'relume[cluster]'") from None
    _listening(address)
    try:
        client = Client(address, timeout="15s")
    except (OSError, TimeoutError, ValueError) as e:
        raise InputError(address, f"no Dask scheduler answers there ({e})") from None
    with client:
        names = {}
        for task in tasks:  # a dead worker's face is run again elsewhere (the scheduler's allowed-failures)
            names[client.submit(_make_face_elsewhere, *task, pure=False)] = task[0].name
        try:
            for done in finished(names):
                try:
                    yield _reported(done.result())
                except KilledWorker:
                    raise WorkerLost(names[done], "every Dask worker that built this face died; the faces that "
                                                  "finished are kept: build the site again to go on") from None
                except ModuleNotFoundError as e:
                    raise InputError(address, f"the Dask workers cannot import {e.name}: start them from "
                                              "Relume's environment (pip install 'relume[cluster]')") from None
        finally:
            client.cancel(list(names))


def _listening(address):
    """InputError at once where nothing listens at a ``tcp://`` address: Dask would retry it
    for its whole timeout. Where the port cannot be tried, Dask's own connection says why."""
    parts = urlsplit(address)
    try:
        port = parts.port
    except ValueError:
        return
    if parts.scheme != "tcp" or not parts.hostname or port is None:
        return
    try:
        socket.create_connection((parts.hostname, port), timeout=5).close()
    except ConnectionRefusedError:
        raise InputError(address, "no Dask scheduler answers there: nothing listens at that port "
                                  "(start one with: dask scheduler)") from None
    except OSError:
        return
