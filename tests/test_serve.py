"""``relume serve`` as a user runs it: the face page, MIME types, nothing outside
the served folder and nothing hidden; ranges, validators, cache and security
headers; clients that stall."""

from contextlib import contextmanager
import http.client
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

import pytest

from conftest import relume
from relume.site.serve import CONTENT_SECURITY_POLICY


@pytest.fixture
def served(small_face, tmp_path):
    os.symlink("/etc", os.path.join(small_face, "escape"))
    try:
        with started(small_face) as (url, _):
            yield url
    finally:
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


@pytest.fixture(scope="module")
def site(small_face, tmp_path_factory):
    """A published site's shape: a face under faces/, curator media, and what must stay hidden."""
    root = tmp_path_factory.mktemp("site") / "site"
    shutil.copytree(small_face, root / "faces" / "coin")
    (root / "index.html").write_text("<!doctype html><title>site</title>")
    (root / "kiosk").mkdir()
    (root / "kiosk" / "index.html").write_text("kiosk")
    media = root / "content" / "media"
    media.mkdir(parents=True)
    (media / "clip.webm").write_bytes(os.urandom(10000))
    (media / "drawing.svg").write_text(SVG_WITH_SCRIPT)
    for hidden in (".env", ".git/config", "faces/coin/.coin.face.abc123/info.json", ".cache/tile.png"):
        (root / hidden).parent.mkdir(parents=True, exist_ok=True)
        (root / hidden).write_text("secret")
    os.symlink(".cache", root / "visible")  # a plain name leading to a hidden folder
    return root


SVG_WITH_SCRIPT = '<svg xmlns="http://www.w3.org/2000/svg"><script>document.title = "ran"</script></svg>'


@pytest.fixture(scope="module")
def site_server(site):
    with started(site) as (url, child):
        yield url, child


@contextmanager
def started(folder):
    """(URL, child process) of ``relume serve FOLDER`` on a free port."""
    child = subprocess.Popen([sys.executable, "-m", "relume", "serve", str(folder), "--port", "0"],
                             stdout=subprocess.PIPE, text=True)
    try:
        line = child.stdout.readline()
        yield re.search(r"(http://127\.0\.0\.1:\d+/)", line).group(1), child
    finally:
        child.terminate()
        child.wait(10)


def request(url, path, method="GET", **headers):
    """(status, headers, body) of one request on a fresh connection."""
    host, port = re.match(r"http://([\d.]+):(\d+)/", url).groups()
    connection = http.client.HTTPConnection(host, int(port), timeout=10)
    try:
        connection.request(method, path, headers={k.replace("_", "-"): v for k, v in headers.items()})
        response = connection.getresponse()
        return response.status, response.headers, response.read()
    finally:
        connection.close()


def test_a_range_answers_206_with_exactly_those_bytes(site, site_server):
    url, _ = site_server
    data = (site / "content/media/clip.webm").read_bytes()
    size = len(data)
    for header, first, last in (("bytes=100-199", 100, 199), ("bytes=9990-", 9990, size - 1),
                                ("bytes=-7", size - 7, size - 1), ("bytes=9000-20000", 9000, size - 1),
                                ("bytes=0-0", 0, 0)):
        status, headers, body = request(url, "/content/media/clip.webm", Range=header)
        assert status == 206, header
        assert body == data[first:last + 1], header
        assert headers["Content-Range"] == f"bytes {first}-{last}/{size}"
        assert headers["Content-Length"] == str(last - first + 1)
        assert headers["Content-Type"] == "video/webm"
    status, headers, body = request(url, "/content/media/clip.webm")
    assert status == 200 and body == data and headers["Accept-Ranges"] == "bytes"


@pytest.mark.parametrize("header", ["bytes=10000-", "bytes=20000-30000", "bytes=-0"])
def test_a_range_past_the_end_is_416(site_server, header):
    status, headers, body = request(site_server[0], "/content/media/clip.webm", Range=header)
    assert status == 416 and body == b""
    assert headers["Content-Range"] == "bytes */10000"


@pytest.mark.parametrize("header", ["bytes=0-9,20-29", "bytes=50-10", "lines=1-2", "bytes=x-"])
def test_a_range_not_honoured_answers_the_whole_file(site, site_server, header):
    status, _, body = request(site_server[0], "/content/media/clip.webm", Range=header)
    assert status == 200 and body == (site / "content/media/clip.webm").read_bytes()


def test_if_range_with_a_stale_validator_answers_the_whole_file(site, site_server):
    url, _ = site_server
    etag = request(url, "/content/media/clip.webm")[1]["ETag"]
    assert request(url, "/content/media/clip.webm", Range="bytes=0-9", If_Range=etag)[0] == 206
    status, _, body = request(url, "/content/media/clip.webm", Range="bytes=0-9", If_Range='"stale"')
    assert status == 200 and len(body) == 10000


def test_head_answers_the_headers_of_get_without_a_body(site_server):
    url, _ = site_server
    _, got, body = request(url, "/content/media/clip.webm")
    status, headers, nothing = request(url, "/content/media/clip.webm", method="HEAD")
    assert status == 200 and nothing == b""
    assert headers["Content-Length"] == str(len(body)) and headers["ETag"] == got["ETag"]
    status, headers, nothing = request(url, "/content/media/clip.webm", method="HEAD", Range="bytes=10-19")
    assert status == 206 and nothing == b"" and headers["Content-Length"] == "10"


def test_validators_answer_304_until_the_file_changes(site, site_server):
    url, _ = site_server
    path = site / "content" / "notes.html"
    path.write_text("notes")
    _, headers, _ = request(url, "/content/notes.html")
    etag, modified = headers["ETag"], headers["Last-Modified"]
    for condition in ({"If_None_Match": etag}, {"If_None_Match": f'"other", W/{etag}'}, {"If_None_Match": "*"},
                      {"If_Modified_Since": modified}):
        status, headers, body = request(url, "/content/notes.html", **condition)
        assert status == 304 and body == b"", condition
        assert headers["ETag"] == etag
    assert request(url, "/content/notes.html", If_None_Match='"other"')[0] == 200
    # If-None-Match wins over If-Modified-Since
    assert request(url, "/content/notes.html", If_None_Match='"other"', If_Modified_Since=modified)[0] == 200
    path.write_text("notes, rebuilt")
    os.utime(path, (time.time() + 10, time.time() + 10))
    status, headers, body = request(url, "/content/notes.html", If_None_Match=etag)
    assert status == 200 and body == b"notes, rebuilt" and headers["ETag"] != etag
    assert request(url, "/content/notes.html", If_Modified_Since=modified)[0] == 200


def test_only_a_versioned_tile_is_cached_for_long(site_server):
    url, _ = site_server
    tile = "/faces/coin/plane_0_files/0/0_0.png"
    status, versioned, body = request(url, tile + "?v=0123abcd")
    assert status == 200 and versioned["Cache-Control"] == "public, max-age=31536000, immutable"
    status, plain, same = request(url, tile)
    assert status == 200 and same == body and plain["Cache-Control"] == "no-cache"
    revalidated = request(url, tile + "?v=0123abcd", If_None_Match=versioned["ETag"])
    assert revalidated[0] == 304 and revalidated[1]["Cache-Control"] == versioned["Cache-Control"]
    for path in ("/faces/coin/info.json?v=0123abcd", "/faces/coin/plane_0.dzi?v=0123abcd", "/index.html?v=1",
                 "/faces/coin/plane_0_files/0/9_9.png?v=0123abcd", tile + "?x=1"):
        status, headers, _ = request(url, path)
        assert headers["Cache-Control"] == "no-cache", path


@pytest.mark.parametrize("path", ["/.env", "/.git/config", "/%2egit/config", "/faces/coin/.coin.face.abc123/info.json",
                                  "/.cache/tile.png", "/visible/tile.png", "/faces/../.env"])
def test_hidden_files_and_folders_are_not_served(site_server, path):
    status, _, body = request(site_server[0], path)
    assert status == 404 and b"secret" not in body


def test_a_hidden_file_inside_a_face_is_not_served(small_face, served):
    (small_face / ".notes").write_text("secret")
    try:
        assert get(served + "face/.notes")[0] == 404
    finally:
        (small_face / ".notes").unlink()


def test_every_response_carries_the_content_security_policy(site_server):
    url, _ = site_server
    etag = request(url, "/index.html")[1]["ETag"]
    for path, headers in (("/index.html", {}), ("/nothing-here", {}), ("/kiosk", {}),
                          ("/content/media/clip.webm", {"Range": "bytes=0-1"}), ("/index.html", {"If_None_Match": etag})):
        status, got, _ = request(url, path, **headers)
        assert got["Content-Security-Policy"] == CONTENT_SECURITY_POLICY, (path, status)
        assert got["X-Content-Type-Options"] == "nosniff" and got["Referrer-Policy"] == "same-origin"
    directives = dict(d.strip().split(" ", 1) for d in CONTENT_SECURITY_POLICY.split(";"))
    assert directives["script-src"] == "'self'" and directives["frame-ancestors"] == "'none'"


def test_an_svg_gets_a_policy_under_which_no_script_runs(site, site_server):
    status, headers, body = request(site_server[0], "/content/media/drawing.svg")
    assert status == 200 and headers["Content-Type"] == "image/svg+xml" and b"<script>" in body
    directives = dict((d.strip().split(" ", 1) + [""])[:2] for d in headers["Content-Security-Policy"].split(";"))
    assert directives["default-src"] == "'none'" and "script-src" not in directives and "sandbox" in directives


def test_a_folder_without_its_slash_is_redirected_to_it(site_server):
    status, headers, _ = request(site_server[0], "/kiosk?lang=fr")
    assert status == 301 and headers["Location"] == "/kiosk/?lang=fr"
    assert request(site_server[0], "/kiosk/")[2] == b"kiosk"  # the folder's index.html


def test_one_connection_carries_several_requests(site_server):
    host, port = re.match(r"http://([\d.]+):(\d+)/", site_server[0]).groups()
    connection = http.client.HTTPConnection(host, int(port), timeout=10)
    sockets = []
    try:
        for path in ("/index.html", "/faces/coin/info.json", "/content/media/clip.webm"):
            connection.request("GET", path)
            response = connection.getresponse()
            assert response.status == 200 and response.version == 11
            response.read()
            sockets.append(connection.sock)
        assert sockets[0] is not None and sockets == [sockets[0]] * 3  # kept open, not reconnected
    finally:
        connection.close()


def read_to_end(connection):
    data = b""
    try:
        while chunk := connection.recv(65536):
            data += chunk
    except ConnectionResetError:
        pass
    return data


def threads(child):
    with open(f"/proc/{child.pid}/status") as f:
        return int(re.search(r"Threads:\s+(\d+)", f.read()).group(1))


def test_silent_slow_and_idle_clients_are_dropped_and_block_nobody(site_server):
    url, child = site_server
    host, port = re.match(r"http://([\d.]+):(\d+)/", url).groups()
    silent = [socket.create_connection((host, int(port)), timeout=30) for _ in range(50)]
    slow = socket.create_connection((host, int(port)), timeout=30)
    slow.sendall(b"GET /index.html HTTP/1.1\r\nHost: x\r\n")  # and never the blank line
    idle = socket.create_connection((host, int(port)), timeout=30)
    idle.sendall(b"GET /index.html HTTP/1.1\r\nHost: x\r\n\r\n")
    try:
        assert request(url, "/index.html")[0] == 200  # answered while 52 connections hang
        if os.path.exists(f"/proc/{child.pid}/status"):
            assert threads(child) < 25  # a silent connection holds no thread
        # each is closed by the server (one still open after 30 s raises socket.timeout)
        assert read_to_end(idle).startswith(b"HTTP/1.1 200")
        assert [read_to_end(connection) for connection in silent + [slow]] == [b""] * 51
    finally:
        for connection in silent + [slow, idle]:
            connection.close()
