"""`relume site` in parallel: worker processes and a real Dask cluster (a scheduler and two worker
processes on 127.0.0.1) give the same files as one job; a build killed half way is resumed, never
leaving a half-written face; a worker killed mid-face has its face built elsewhere."""

import os
import signal
import socket
import subprocess
import sys
import time

import pytest

from conftest import relume

from relume.site.faces import STAMP, store_of


def tree(folder):
    """{relative path: bytes} of every file under ``folder``."""
    files = {}
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                files[os.path.relpath(path, folder)] = f.read()
    return files


@pytest.fixture(scope="module")
def one_job(collection_source, tmp_path_factory):
    """The test collection's site built with one job: what every other way must give, file for file."""
    out = tmp_path_factory.mktemp("one-job") / "site"
    result = relume("site", collection_source, "--out", out, "--jobs", "1")
    assert result.returncode == 0, result.stderr
    assert "3 built" in result.stdout and "1 job)" in result.stdout, result.stdout
    return tree(out)


def test_two_jobs_write_the_same_files_as_one(collection_source, one_job, tmp_path):
    result = relume("site", collection_source, "--out", tmp_path / "site", "--jobs", "2")
    assert result.returncode == 0, result.stderr
    assert "3 faces (3 built, 0 reused)" in result.stdout and "images/s, 2 jobs" in result.stdout, result.stdout
    assert tree(tmp_path / "site") == one_job
    assert os.listdir(tmp_path) == ["site"]  # the store of faces went with the build


def finished_faces(store):
    return [n for n in os.listdir(store) if os.path.isfile(os.path.join(store, n, STAMP))] if os.path.isdir(store) \
        else []


def holders(store):
    """Processes that hold a file or folder in the store open (a face build under way)."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            paths = [os.readlink(f"/proc/{pid}/fd/{fd}") for fd in os.listdir(f"/proc/{pid}/fd")]
        except OSError:
            continue
        if any(p.startswith(store) for p in paths):
            found.append(int(pid))
    return found


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_site_build_killed_half_way_redoes_only_the_unfinished_faces(collection_source, one_job, tmp_path, jobs):
    out = tmp_path / "site"
    build = subprocess.Popen([sys.executable, "-m", "relume", "site", collection_source, "--out", str(out),
                              "--jobs", jobs], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not finished_faces(store_of(out)) and build.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    build.send_signal(signal.SIGKILL)
    build.wait()
    done = finished_faces(store_of(out))
    assert 1 <= len(done) < 3, done
    assert not out.exists()  # no site, and so no half-written face in one
    deadline = time.monotonic() + 10
    while holders(store_of(out)) and time.monotonic() < deadline:  # the workers die with the build
        time.sleep(0.05)
    assert holders(store_of(out)) == []
    again = relume("site", collection_source, "--out", out)
    assert again.returncode == 0, again.stderr
    assert f"({3 - len(done)} built, 0 reused, {len(done)} resumed)" in again.stdout, again.stdout
    assert tree(out) == one_job
    assert os.listdir(tmp_path) == ["site"]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_face_s_warnings_reach_the_user_whatever_process_built_it(collection, tmp_path, jobs):
    ring = os.path.join(os.path.dirname(collection), "stacks", "ring")
    assert relume("synth", ring, "--size", "48", "--lights", "16", "--light-set", "ring", "--no-shadows",
                  "--test-lights", "1").returncode == 0
    with open(collection, encoding="utf-8") as f:
        text = f.read()
    with open(collection, "w", encoding="utf-8") as f:
        f.write(text.replace('<source stack="stacks/alpha-reverse"/>', '<source stack="stacks/ring" basis="hsh3"/>'))
    result = relume("site", collection, "--out", tmp_path / "site", "--jobs", jobs)
    assert result.returncode == 0, result.stderr
    warned = [line for line in result.stderr.splitlines() if "warning" in line]
    assert len(warned) == 1 and "ill-conditioned" in warned[0] and "ring" in warned[0], result.stderr


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def cluster(tmp_path):
    """A Dask scheduler and two single-threaded worker processes (no nanny: a killed worker stays
    dead); yields (address, worker processes)."""
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "dask.log", "w")
    started = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                stdout=log, stderr=log)]
    workers = [subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                 "--local-directory", str(tmp_path / f"worker{k}")], stdout=log, stderr=log)
               for k in range(2)]
    started += workers
    try:
        _wait_for_workers(address, 2)
        yield address, workers
    finally:
        for p in started:
            p.kill()
            p.wait()
        log.close()


def _wait_for_workers(address, count):
    from distributed import Client

    with Client(address, timeout="60s") as client:
        client.wait_for_workers(count, timeout=60)


def test_a_dask_cluster_writes_the_same_files_as_one_job(collection_source, one_job, cluster, tmp_path):
    address, _ = cluster
    result = relume("site", collection_source, "--out", tmp_path / "site", "--scheduler", address)
    assert result.returncode == 0, result.stderr
    assert f"images/s, on {address})" in result.stdout, result.stdout
    assert tree(tmp_path / "site") == one_job


def building_worker(workers, store):
    """The worker process that holds a face's hidden folder in the store open (it is building it), or None."""
    for worker in workers:
        try:
            held = [os.readlink(f"/proc/{worker.pid}/fd/{fd}") for fd in os.listdir(f"/proc/{worker.pid}/fd")]
        except OSError:
            continue
        if any(path.startswith(store) and path.endswith(".new") for path in held):
            return worker
    return None


def test_a_worker_killed_mid_face_has_its_face_built_by_another(collection_source, one_job, cluster, tmp_path):
    address, workers = cluster
    out = tmp_path / "site"
    build = subprocess.Popen([sys.executable, "-m", "relume", "site", collection_source, "--out", str(out),
                              "--scheduler", address], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    store, victim, deadline = store_of(out), None, time.monotonic() + 120
    while victim is None and build.poll() is None and time.monotonic() < deadline:
        victim = building_worker(workers, store)
    assert victim is not None, "no worker was seen building a face"
    victim.kill()
    stdout, stderr = build.communicate(timeout=300)
    assert build.returncode == 0, stderr
    assert "3 faces (3 built, 0 reused)" in stdout, stdout
    assert tree(out) == one_job


def test_a_scheduler_that_does_not_answer_is_one_line(collection_source, tmp_path):
    address = f"tcp://127.0.0.1:{free_port()}"
    result = relume("site", collection_source, "--out", tmp_path / "site", "--scheduler", address)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert address in result.stderr and "no Dask scheduler answers" in result.stderr
    assert not (tmp_path / "site").exists()
