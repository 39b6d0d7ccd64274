"""``relume serve`` as a user runs it: the face page, MIME types, and nothing
outside the served folder."""

import os
import re
import socket
import subprocess
import sys
import urllib.error
import urllib.request

import pytest

from conftest import relume


@pytest.fixture
def served(small_face, tmp_path):
    os.symlink("/etc", os.path.join(small_face, "escape"))
    child = subprocess.Popen([sys.executable, "-m", "relume", "serve", str(small_face), "--port", "0"],
                             stdout=subprocess.PIPE, text=True)
    try:
        line = child.stdout.readline()
        url = re.search(r"(http://127\.0\.0\.1:\d+/)", line).group(1)
        yield url
    finally:
        child.terminate()
        child.wait(10)
        os.unlink(os.path.join(small_face, "escape"))


def get(url, raw_path=None):
    """(status, content type, body) of a GET; raw_path is sent as it is."""
    if raw_path is not None:
        host, port = re.match(r"http://([\d.]+):(\d+)/", url).groups()
        with socket.create_connection((host, int(port)), timeout=10) as s:
            s.sendall(f"GET {raw_path} HTTP/1.0\r\nHost: {host}\r\n\r\n".encode())
            reply = b""
            while chunk := s.recv(65536):
                reply += chunk
        return int(reply.split()[1]), None, reply
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.headers["Content-Type"], r.read()
    except urllib.error.HTTPError as e:
        return e.code, None, b""


def test_a_face_opens_in_the_viewer_page(served):
    status, kind, body = get(served)
    assert status == 200 and kind.startswith("text/html") and b"viewer/index.js" in body
    assert get(served + "viewer/index.js")[1].startswith("text/javascript")
    assert get(served + "shaders/relight.frag")[0] == 200
    assert get(served + "face/info.json")[1] == "application/json"
    assert get(served + "face/plane_0.dzi")[1] == "application/xml"
    assert get(served + "face/plane_0_files/0/0_0.png")[1] == "image/png"


@pytest.mark.parametrize("path", ["/../../../../etc/passwd", "/face/../../../etc/passwd", "/face/%2e%2e/%2e%2e/etc/passwd",
                                  "/face/escape/passwd", "/face/..%2f..%2f..%2fetc%2fpasswd", "/%00"])
def test_nothing_outside_the_served_folders_is_reachable(served, path):
    status, _, body = get(served, raw_path=path)
    assert status in (400, 404) and b"root:" not in body


def test_a_busy_port_is_one_clear_line(small_face):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        result = relume("serve", small_face, "--port", port)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [f"relume: 127.0.0.1:{port}: cannot listen (Address already in use)"]


def test_a_missing_folder_is_one_clear_line(tmp_path):
    result = relume("serve", tmp_path / "nope")
    assert result.returncode == 2 and "no such folder to serve" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
