"""Builds that survive any kill and any disk: faults injected with strace
(a SIGKILL at each rename of the swap, ENOSPC and EROFS on writes), SIGTERM,
and the leftovers of dead builds cleaned by the next one."""

import fcntl
import json
import os
import signal
import subprocess
import sys

import pytest

from conftest import assert_refused, relume

RENAMES = "rename,renameat,renameat2"


def traced(*args, inject, env=None, preexec_fn=None):
    """Run the command line under strace with one fault injected."""
    command = ["strace", "-f", "-qq", "-o", os.devnull, "-e", f"inject={inject}", sys.executable, "-m", "relume",
               *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=600,
                          env={**os.environ, **(env or {})}, preexec_fn=preexec_fn)


def hidden(folder):
    return sorted(n for n in os.listdir(folder) if n.startswith("."))


def basis_of(face):
    with open(os.path.join(face, "info.json"), encoding="utf-8") as f:
        return json.load(f)["relume"]["basis"]


@pytest.fixture
def old_face(tmp_path, small_stack):
    """A built face (hsh2) in a folder of its own; rebuilding it as ptm gives a new one."""
    out = tmp_path / "out" / "coin.face"
    assert relume("build", small_stack, "--out", out, "--basis", "hsh2", "--tile-size", "32").returncode == 0
    return out


@pytest.mark.parametrize("exchange, kill_at", [(True, 1), (False, 1), (False, 2)],
                         ids=["the exchange rename", "the first of two renames", "the second of two renames"])
def test_a_kill_at_each_rename_of_the_swap_loses_neither_face(old_face, small_stack, exchange, kill_at):
    env = {} if exchange else {"RELUME_NO_EXCHANGE": "1"}
    killed = traced("build", small_stack, "--out", old_face, "--basis", "ptm", "--tile-size", "32",
                    inject=f"{RENAMES}:signal=KILL:when={kill_at}", env=env)
    assert killed.returncode == -signal.SIGKILL or killed.returncode == 128 + signal.SIGKILL, killed.stderr
    # The next command, whatever it is, finds the old face or the new one, whole.
    info = relume("info", old_face)
    assert info.returncode == 0, info.stderr
    assert basis_of(old_face) in ("hsh2", "ptm")
    assert relume("render", old_face, "--light", "0.3", "0.2", "0.9", "-o", old_face.parent.parent / "r.png").returncode == 0
    rebuilt = relume("build", small_stack, "--out", old_face, "--basis", "hsh3", "--tile-size", "32")
    assert rebuilt.returncode == 0, rebuilt.stderr
    assert basis_of(old_face) == "hsh3"
    assert hidden(old_face.parent) == []


def test_a_build_killed_midway_is_cleaned_up_by_the_next(old_face, small_stack):
    killed = traced("build", small_stack, "--out", old_face, "--basis", "ptm", "--tile-size", "32",
                    inject="mkdir,mkdirat:signal=KILL:when=5")
    assert killed.returncode in (-signal.SIGKILL, 128 + signal.SIGKILL), killed.stderr
    assert len(hidden(old_face.parent)) == 1  # what the dead build left
    assert basis_of(old_face) == "hsh2"
    assert relume("build", small_stack, "--out", old_face, "--basis", "ptm", "--tile-size", "32").returncode == 0
    assert hidden(old_face.parent) == [] and basis_of(old_face) == "ptm"


def test_a_live_build_s_folder_is_left_alone(old_face, small_stack):
    live = old_face.parent / ".coin.face.abcd1234.new"
    live.mkdir()
    fd = os.open(live, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)  # as a running build holds it
        assert relume("build", small_stack, "--out", old_face, "--tile-size", "32").returncode == 0
        assert live.exists()
    finally:
        os.close(fd)
    assert relume("build", small_stack, "--out", old_face, "--tile-size", "32").returncode == 0
    assert not live.exists()


@pytest.mark.parametrize("sent", [signal.SIGINT, signal.SIGTERM], ids=["Ctrl-C", "SIGTERM"])
def test_an_interrupted_build_keeps_the_old_face_and_leaves_nothing(old_face, small_stack, sent):
    # strace sends the signal at the build's fifth mkdir, midway, however fast or loaded the machine;
    # a shell's background job ignores SIGINT, and a Python started so never raises KeyboardInterrupt
    interrupted = traced("build", small_stack, "--out", old_face, "--basis", "ptm", "--tile-size", "32",
                         inject=f"mkdir,mkdirat:signal={sent.name[3:]}:when=5",
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert interrupted.returncode == 128 + sent, interrupted.stderr
    assert interrupted.stderr.strip().splitlines() == ["relume: interrupted; nothing was written"]
    assert hidden(old_face.parent) == [] and basis_of(old_face) == "hsh2"


def on_small_disk(tmp_path, script, size_kb):
    """Run a shell script with a ``size_kb`` tmpfs mounted at $DISK, in a
    private mount namespace: a real full (or read-only) disk that no other
    process sees. Returns (CompletedProcess of the script's last command, disk folder)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    wrapper = f'mount -t tmpfs -o size={size_kb}k relume-test "$DISK" && cd "$DISK" && {script}'
    env = {**os.environ, "DISK": str(disk), "RELUME": f"{sys.executable} -m relume"}
    return subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c", wrapper],
                          capture_output=True, text=True, timeout=600, env=env)


FILL = 'head -c "$(($(stat -f -c %a .) * $(stat -f -c %S .) - 20000))" /dev/zero > fill 2>/dev/null; '
AFTER = '; code=$?; echo "hidden: $(ls -A | grep "^\\." | tr "\\n" " ")"; ' \
        'echo "basis: $(grep -o "\\"basis\\":\\"[a-z0-9]*" coin.face/info.json | head -1)"; exit $code'


@pytest.mark.parametrize("fault, words", [(FILL, "No space left on device"),
                                          ('mount -o remount,ro "$DISK"; ', "Read-only file system")],
                         ids=["full", "read-only"])
def test_a_full_or_read_only_disk_names_the_output(tmp_path, small_stack, fault, words):
    build = f'$RELUME build {small_stack} --out coin.face --tile-size 32'
    result = on_small_disk(tmp_path, f"{build} --basis hsh2 >/dev/null && {fault}{build} --basis ptm 2>&1{AFTER}",
                           size_kb=1024)
    lines = result.stdout.strip().splitlines()
    assert result.returncode == 2, result.stdout + result.stderr
    assert len(lines) == 3, lines  # one line of error, then what the disk holds
    assert lines[0].startswith(f"relume: {tmp_path / 'disk' / 'coin.face'}: cannot write"), lines[0]
    assert words in lines[0] and ".new" not in lines[0]
    assert lines[1:] == ["hidden: ", 'basis: "basis":"hsh2'], lines


def test_a_full_disk_during_a_site_is_one_short_line(collection, tmp_path):
    result = on_small_disk(tmp_path, f"$RELUME site {collection} --out site", size_kb=300)
    assert_refused(result, f"relume: {tmp_path / 'disk' / 'site'}", "cannot write", "No space left on device")
    assert len(result.stderr) < 300


def test_an_export_killed_before_its_rename_leaves_nothing_next_time(small_face, tmp_path):
    out = tmp_path / "coin.rti"
    killed = traced("export", small_face, "-o", out, inject=f"{RENAMES}:signal=KILL:when=1")
    assert killed.returncode in (-signal.SIGKILL, 128 + signal.SIGKILL)
    assert not out.exists() and len(hidden(tmp_path)) == 1
    assert relume("export", small_face, "-o", out).returncode == 0
    assert out.exists() and hidden(tmp_path) == []


@pytest.mark.parametrize("exchange", [True, False], ids=["exchange rename", "two renames"])
def test_builds_of_the_same_face_at_once_leave_one_whole_face(old_face, small_stack, exchange):
    env = {**os.environ, **({} if exchange else {"RELUME_NO_EXCHANGE": "1"})}
    builds = [subprocess.Popen([sys.executable, "-m", "relume", "build", small_stack, "--out", old_face,
                                "--basis", basis, "--tile-size", "32"], stderr=subprocess.PIPE, text=True, env=env)
              for basis in ("ptm", "hsh3", "lptm")]
    for child in builds:
        _, err = child.communicate(timeout=600)
        assert child.returncode == 0, err
    assert basis_of(old_face) in ("ptm", "hsh3", "lptm") and hidden(old_face.parent) == []
    assert relume("render", old_face, "--light", "0.3", "0.2", "0.9", "-o", old_face.parent.parent / "r.png").returncode == 0


def test_scratch_a_killed_process_left_is_removed_and_a_live_ones_kept(tmp_path, monkeypatch):
    import tempfile

    from relume.core.atomic import scratch_folder

    monkeypatch.setenv("TMPDIR", str(tmp_path))  # the children's
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # this process's, cached at its first use
    hold = ("import sys, time\nfrom relume.core.atomic import scratch_folder\n"
            "with scratch_folder('relume-raw-') as f:\n    print(f, flush=True)\n    time.sleep(60)\n")
    dead, live = (subprocess.Popen([sys.executable, "-c", hold], stdout=subprocess.PIPE, text=True) for _ in range(2))
    folders = [dead.stdout.readline().strip(), live.stdout.readline().strip()]
    dead.kill()
    dead.wait()
    try:
        with scratch_folder("relume-raw-") as mine:
            assert not os.path.exists(folders[0]) and os.path.isdir(folders[1])
        assert not os.path.exists(mine)
    finally:
        live.kill()
        live.wait()
