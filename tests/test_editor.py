"""``relume edit`` as a curator's browser uses it: the token and the host name,
saves that keep the file's bytes and refuse to overwrite a change, drafts
checked as ``relume validate`` checks files, the preview, media uploads that
stay inside the collection's folder, and the faces built in the background."""

from contextlib import contextmanager
import http.client
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time
from urllib.parse import quote

import pytest

from conftest import relume
from relume.site import document
from relume.core.errors import ContentErrors

URL = re.compile(r"^http://127\.0\.0\.1:(\d+)/editor/\?token=([A-Za-z0-9_-]+)$")


class Session:
    """A running ``relume edit``: its port, token, file and output."""

    def __init__(self, child, lines, path, site):
        self.child, self.lines, self.path, self.site = child, lines, path, site
        port, self.token = URL.match(lines[-1]).groups()
        self.port = int(port)

    def call(self, method, path, body=None, token=True, **headers):
        """(status, headers, body: parsed JSON for JSON answers, else bytes)."""
        headers = {k.replace("_", "-"): v for k, v in headers.items()}
        if token:
            headers.setdefault("X-Relume-Token", self.token)
        if isinstance(body, dict):
            body = json.dumps(body).encode("utf-8")
            headers.setdefault("Content-Type", "application/json")
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
        try:
            connection.request(method, path, body=body, headers=headers)
            response = connection.getresponse()
            data = response.read()
        finally:
            connection.close()
        if response.headers["Content-Type"] == "application/json":
            data = json.loads(data)
        return response.status, response.headers, data

    def loaded(self):
        status, _, answer = self.call("GET", "/api/collection")
        assert status == 200, answer
        return answer

    def faces_when_settled(self, timeout=180):
        """The faces' state once no build is under way."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            faces = self.call("GET", "/api/status")[2]["faces"]
            if faces["state"] != "building":
                return faces
            time.sleep(0.2)
        raise AssertionError(f"the faces were still building after {timeout} s: {faces}")


@contextmanager
def editing(path, site):
    """A Session of ``relume edit PATH --port 0 --site SITE``, stopped at the end."""
    child = subprocess.Popen([sys.executable, "-m", "relume", "edit", str(path), "--port", "0", "--site", str(site)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lines = [child.stdout.readline().rstrip("\n"), child.stdout.readline().rstrip("\n")]
        assert URL.match(lines[-1]), (lines, child.stderr.read() if child.poll() is not None else "")
        yield Session(child, lines, str(path), str(site))
    finally:
        child.terminate()
        child.wait(20)


@pytest.fixture(scope="module")
def shared(collection_source, tmp_path_factory):
    """One editor for the tests that leave its file as it is."""
    root = tmp_path_factory.mktemp("edit")
    shutil.copytree(os.path.dirname(collection_source), root / "content")
    with editing(root / "content" / "collection.xml", root / "site") as session:
        yield session


@pytest.fixture
def own(collection, tmp_path):
    """An editor of a private copy, for the tests that change the file."""
    with editing(collection, tmp_path / "site") as session:
        yield session


def read(path):
    with open(path, "rb") as f:
        return f.read()


def tree(folder):
    """Every path under ``folder`` with its bytes (None for a folder)."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs:
            out[os.path.join(root, name)] = None
        for name in files:
            out[os.path.join(root, name)] = read(os.path.join(root, name))
    return out


def test_the_url_is_the_last_line_and_the_editor_listens_on_127_0_0_1_only(shared):
    assert len(shared.lines) == 2 and shared.path in shared.lines[0] and shared.site in shared.lines[0]
    assert shared.call("GET", "/api/status")[0] == 200
    try:
        mine = socket.gethostbyname(socket.gethostname())
    except OSError:
        mine = "127.0.0.1"
    for host in ("127.0.0.2", mine):
        if host != "127.0.0.1":
            with pytest.raises(OSError):
                socket.create_connection((host, shared.port), timeout=2).close()


def test_the_api_refuses_a_request_without_the_token(shared):
    before = read(shared.path)
    status, _, answer = shared.call("GET", "/api/collection", token=False)
    assert status == 403 and "token" in answer["error"]
    assert shared.call("GET", "/api/status", X_Relume_Token="not-" + shared.token)[0] == 403
    loaded = shared.loaded()
    draft = {"text": loaded["text"].replace("Alpha coin", "Stolen"), "digest": loaded["digest"]}
    status, _, _ = shared.call("POST", "/api/save", draft, token=False)
    assert status == 403 and read(shared.path) == before
    assert not os.path.exists(shared.path + ".bak")


def test_a_request_addressed_to_another_host_is_refused(shared):
    assert shared.call("GET", "/api/collection", Host=f"attacker.example:{shared.port}")[0] == 403
    assert shared.call("GET", "/index.html", Host=f"attacker.example:{shared.port}")[0] == 403
    assert shared.call("GET", "/api/collection", Host=f"127.0.0.1:{shared.port + 1}")[0] == 403
    assert shared.call("GET", "/index.html", Host=f"localhost:{shared.port}")[0] == 200


def test_the_collection_is_its_text_and_the_digest_of_its_bytes(shared):
    loaded = shared.loaded()
    data = read(shared.path)
    assert loaded["name"] == "collection.xml" and loaded["encoding"] == "UTF-8" and loaded["cannot_save"] is None
    assert loaded["text"].encode("utf-8") == data and loaded["digest"] == document.digest(data)
    assert shared.call("GET", "/content/collection.xml")[2] == data
    assert shared.call("GET", "/content/media/legend.svg")[0] == 200


def problems_of_validate(path):
    """[(line, column, message)] that ``relume validate`` prints for the file at ``path``."""
    result = relume("validate", path)
    assert result.returncode == 2
    return [tuple(re.match(rf"{re.escape(path)}:(\d+):(\d+): (.*)$", line).groups())
            for line in result.stderr.strip().splitlines()]


@pytest.mark.parametrize("old, new", [
    ('categories="second">', 'categories="second third">'),
    ('<link coin="beta">', '<link coin="gamma">'),
    ('<weight unit="g">9</weight>', '<weight unit="g">heavy</weight>'),
    ("<name xml:lang=\"en\">Beta coin</name>", "<name xml:lang=\"en\">Beta coin</nam>"),
])
def test_a_draft_is_checked_as_relume_validate_checks_the_file(shared, old, new):
    text = shared.loaded()["text"]
    assert old in text
    draft = text.replace(old, new)
    beside = os.path.join(os.path.dirname(shared.path), "draft.xml")  # same folder: the same relative paths
    with open(beside, "w", encoding="utf-8") as f:
        f.write(draft)
    try:
        expected = problems_of_validate(beside)
    finally:
        os.remove(beside)
    status, _, answer = shared.call("POST", "/api/check", {"text": draft})
    assert status == 200 and answer["warnings"] == []
    assert [(str(p["line"]), str(p["column"]), p["message"]) for p in answer["problems"]] == expected
    assert shared.call("POST", "/api/check", {"text": text})[2] == {"problems": [], "warnings": []}


def test_the_preview_shows_the_last_draft_and_the_rest_of_the_site(shared):
    data = read(shared.path)
    draft = shared.loaded()["text"].replace("Test cabinet", "Probekabinett é")
    status, _, body = shared.call("POST", "/api/draft", {"text": draft})
    assert status == 204 and body == b""
    status, headers, body = shared.call("GET", "/preview/content/collection.xml")
    assert status == 200 and headers["Content-Type"] == "application/xml" and body == draft.encode("utf-8")
    assert shared.call("GET", "/content/collection.xml")[2] == data == read(shared.path)
    assert shared.call("GET", "/preview/index.html")[2] == shared.call("GET", "/index.html")[2]
    assert shared.call("GET", "/preview/kiosk/main.js")[0] == 200
    assert shared.call("GET", "/preview/content/media/legend.svg")[0] == 200


def test_the_faces_are_built_and_served(shared):
    faces = shared.faces_when_settled()
    assert faces["state"] == "ready" and faces["done"] == faces["total"] == 3, faces
    status, headers, info = shared.call("GET", "/faces/alpha-obverse/info.json")
    assert status == 200 and info["width"] == 128
    assert shared.call("GET", "/preview/faces/beta-obverse/info.json")[0] == 200
    assert shared.call("GET", "/thumbs/alpha-reverse.png")[1]["Content-Type"] == "image/png"
    status, _, answer = shared.call("POST", "/api/build")
    assert status == 202 and answer["faces"]["state"] == "building"
    assert shared.faces_when_settled()["state"] == "ready"
    connection = http.client.HTTPConnection("127.0.0.1", shared.port, timeout=30)
    try:  # a body the call does not need is read all the same: the connection carries the next request
        connection.request("POST", "/api/build", body=b"{}", headers={"X-Relume-Token": shared.token})
        assert connection.getresponse().read() and connection.sock is not None
        connection.request("GET", "/api/status", headers={"X-Relume-Token": shared.token})
        assert connection.getresponse().status == 200
    finally:
        connection.close()
    assert shared.faces_when_settled()["state"] == "ready"


def test_the_sources_are_the_stacks_fitted_files_and_faces_under_the_collection(shared):
    folder = os.path.dirname(shared.path)
    assert shared.faces_when_settled()["state"] == "ready"
    added = [os.path.join(folder, name) for name in ("built", ".hidden", "coin.ptm")]
    shutil.copytree(os.path.join(shared.site, "faces", "alpha-obverse"), os.path.join(folder, "built", "alpha.face"))
    shutil.copytree(os.path.join(folder, "stacks", "beta-obverse"), os.path.join(folder, ".hidden", "beta"))
    shutil.copytree(os.path.join(folder, "stacks", "beta-obverse"),
                    os.path.join(folder, "stacks", "beta-obverse", "inner"))  # inside a stack: not looked for
    with open(added[-1], "wb") as f:
        f.write(b"PTM_1.2\n")
    added.append(os.path.join(folder, "stacks", "beta-obverse", "inner"))
    try:
        status, _, answer = shared.call("GET", "/api/sources")
    finally:
        for path in added:
            shutil.rmtree(path) if os.path.isdir(path) else os.remove(path)
    assert status == 200
    assert answer["sources"] == [{"kind": "face", "path": "built/alpha.face"}, {"kind": "fitted", "path": "coin.ptm"},
                                 *({"kind": "stack", "path": f"stacks/{name}"}
                                   for name in ("alpha-obverse", "alpha-reverse", "beta-obverse"))]


def upload(session, name, data, folder=None):
    path = f"/api/media?name={quote(name)}" + (f"&folder={quote(folder)}" if folder is not None else "")
    return session.call("POST", path, data, Content_Type="application/octet-stream")


def test_media_lands_in_media_under_a_safe_name_and_is_reused(shared):
    folder = os.path.dirname(shared.path)
    picture = b"\x89PNG\r\n\x1a\n" + os.urandom(1000)
    status, _, answer = upload(shared, "Légende Münze (1).PNG", picture)
    assert status == 200 and answer == {"src": "media/legende-munze-1.png"}
    assert read(os.path.join(folder, "media", "legende-munze-1.png")) == picture
    before = tree(folder)
    assert upload(shared, "Légende Münze (1).PNG", picture)[2] == answer  # the same file: reused
    assert tree(folder) == before
    other = picture + b"more"
    assert upload(shared, "légende münze (1).png", other)[2] == {"src": "media/legende-munze-1-2.png"}
    assert read(os.path.join(folder, "media", "legende-munze-1.png")) == picture
    assert upload(shared, "ßüd.mp3", b"ID3", folder="media/sound")[2] == {"src": "media/sound/ssud.mp3"}
    assert upload(shared, "★.vtt", b"WEBVTT\n")[2] == {"src": "media/media.vtt"}
    assert shared.call("GET", "/content/media/legende-munze-1-2.png")[2] == other


def test_media_outside_the_collection_folder_is_refused_and_nothing_is_written(shared, tmp_path):
    folder = os.path.dirname(shared.path)
    outside = tmp_path / "outside"
    outside.mkdir()
    os.symlink(outside, os.path.join(folder, "elsewhere"))
    try:
        watched = os.path.dirname(os.path.dirname(folder))  # the collection's folder's parent's parent
        before = tree(watched), tree(outside)
        for name, where in (("../../x.png", None), ("x.png", "../.."), ("x.png", "/tmp"), ("x.png", "elsewhere"),
                            ("x.png", "media/../../x"), ("..", None), ("x.png", ".git")):
            status, _, answer = upload(shared, name, b"\x89PNG", folder=where)
            assert status == 403, (name, where, answer)
        status, _, answer = upload(shared, "setup.exe", b"MZ")
        assert status == 400 and ".png" in answer["error"]
        assert upload(shared, "empty.png", b"")[0] == 400
        assert too_large(shared) == 413
        assert (tree(watched), tree(outside)) == before
    finally:
        os.unlink(os.path.join(folder, "elsewhere"))


def too_large(session):
    """The status of an upload that says it is over 1 GiB (and sends nothing)."""
    connection = http.client.HTTPConnection("127.0.0.1", session.port, timeout=30)
    try:
        connection.putrequest("POST", "/api/media?name=big.mp4")
        connection.putheader("X-Relume-Token", session.token)
        connection.putheader("Content-Length", str(2**30 + 1))
        connection.endheaders()
        return connection.getresponse().status
    finally:
        connection.close()


def test_faces_go_to_a_folder_of_the_cache_for_each_collection(monkeypatch, tmp_path):
    from relume.site.editor import default_site

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    first = default_site("a/collection.xml")
    assert os.path.dirname(first) == str(tmp_path / "relume" / "edit") and re.fullmatch(r"[0-9a-f]{16}",
                                                                                         os.path.basename(first))
    assert first == default_site(os.path.abspath("a/collection.xml")) != default_site("b/collection.xml")


def test_saving_the_loaded_text_gives_the_same_bytes(own):
    before = read(own.path)
    assert own.call("GET", "/preview/content/collection.xml")[2] == before  # no draft yet: the file
    loaded = own.loaded()
    status, _, answer = own.call("POST", "/api/save", {"text": loaded["text"], "digest": loaded["digest"]})
    assert status == 200, answer
    assert read(own.path) == before and answer["digest"] == loaded["digest"] and answer["problems"] == []
    assert answer["backup"] == "collection.xml.bak" and read(own.path + ".bak") == before


@pytest.mark.parametrize("variant", ["iso-8859-1", "utf-8 with a mark", "crlf", "utf-16"])
def test_saving_the_loaded_text_keeps_the_encoding_mark_and_line_ends(collection, tmp_path, variant):
    text = read(collection).decode("utf-8")
    if variant == "iso-8859-1":
        data = text.replace('encoding="UTF-8"', 'encoding="ISO-8859-1"').encode("iso-8859-1")
    elif variant == "utf-8 with a mark":
        data = b"\xef\xbb\xbf" + text.encode("utf-8")
    elif variant == "crlf":
        data = text.replace("\n", "\r\n").encode("utf-8")
    else:
        data = b"\xfe\xff" + text.replace('encoding="UTF-8"', 'encoding="UTF-16"').encode("utf-16-be")
    with open(collection, "wb") as f:
        f.write(data)
    os.chmod(collection, 0o640)
    with editing(collection, tmp_path / "site") as session:
        loaded = session.loaded()
        assert "Münze" in loaded["text"] and "\ufeff" not in loaded["text"]
        status, _, answer = session.call("POST", "/api/save", {"text": loaded["text"], "digest": loaded["digest"]})
        assert status == 200 and answer["problems"] == [], answer
        assert read(collection) == data and read(collection + ".bak") == data
        edited = loaded["text"].replace("Alpha coin", "Alpha coin €").replace("\r\n", "\n")  # as a page may send it
        status, _, answer = session.call("POST", "/api/save", {"text": edited, "digest": answer["digest"]})
        assert status == 200 and answer["problems"] == [], answer
    saved = read(collection)
    assert saved.startswith(data[:3]) and (b"\r\n" in saved) == (variant == "crlf")
    assert os.stat(collection).st_mode & 0o777 == 0o640
    assert ("Alpha coin &#8364;" if variant == "iso-8859-1" else "Alpha coin €") in saved.decode(
        {"iso-8859-1": "iso-8859-1", "utf-16": "utf-16"}.get(variant, "utf-8-sig"))


def test_an_edited_save_keeps_the_old_bytes_and_a_stale_digest_is_refused(own):
    before = read(own.path)
    loaded = own.loaded()
    edited = loaded["text"].replace("Test cabinet", "The cabinet")
    status, _, answer = own.call("POST", "/api/save", {"text": edited, "digest": loaded["digest"]})
    assert status == 200, answer
    assert read(own.path) == edited.encode("utf-8") and read(own.path + ".bak") == before
    assert answer["digest"] == document.digest(read(own.path)) == own.call("GET", "/api/status")[2]["digest"]
    # A second editor (or page) that loaded the old file: refused, the first one's save stays.
    status, _, answer = own.call("POST", "/api/save", {"text": loaded["text"], "digest": loaded["digest"]})
    assert status == 409 and "collection.xml" in answer["error"] and "reload" in answer["error"]
    assert read(own.path) == edited.encode("utf-8")


def test_a_change_on_disk_is_not_overwritten(own):
    loaded = own.loaded()
    changed = read(own.path).replace(b"Test cabinet", b"Changed elsewhere")
    with open(own.path, "wb") as f:
        f.write(changed)
    status, _, answer = own.call("POST", "/api/save", {"text": loaded["text"], "digest": loaded["digest"]})
    assert status == 409 and own.path in answer["error"]
    assert read(own.path) == changed and not os.path.exists(own.path + ".bak")
    assert own.call("GET", "/api/status")[2]["digest"] == document.digest(changed) == own.loaded()["digest"]


def test_a_draft_that_is_not_well_formed_is_not_saved(own):
    before, listing = read(own.path), sorted(os.listdir(os.path.dirname(own.path)))
    loaded = own.loaded()
    broken = loaded["text"].replace("<title xml:lang=\"en\">Test cabinet</title>", "<title xml:lang=\"en\">Test")
    status, _, answer = own.call("POST", "/api/save", {"text": broken, "digest": loaded["digest"]})
    assert status == 422 and re.match(rf"{re.escape(own.path)}:\d+:\d+: ", answer["error"]), answer
    assert answer["problems"] and read(own.path) == before
    assert sorted(os.listdir(os.path.dirname(own.path))) == listing  # no backup, no temporary file


def test_a_file_with_problems_opens_and_its_faces_wait(collection, tmp_path):
    with open(collection, "rb") as f:
        data = f.read().replace(b'<weight unit="g">9</weight>', b'<weight unit="g">heavy</weight>')
    with open(collection, "wb") as f:
        f.write(data)
    with editing(collection, tmp_path / "site") as session:
        assert session.loaded()["text"].encode("utf-8") == data
        faces = session.faces_when_settled()
        assert faces["state"] == "waiting" and "problems" in faces["message"]
        problems = session.call("POST", "/api/check", {"text": session.loaded()["text"]})[2]["problems"]
        assert len(problems) == 1 and "heavy" in problems[0]["message"]


def test_a_file_that_is_not_well_formed_is_refused_at_start_as_validate_refuses_it(collection, tmp_path):
    with open(collection, "rb") as f:
        data = f.read().replace(b"Beta coin</name>", b"Beta coin</nam>")
    with open(collection, "wb") as f:
        f.write(data)
    result = relume("edit", collection, "--port", "0", "--site", tmp_path / "site")
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr == relume("validate", collection).stderr
    assert re.match(rf"{re.escape(collection)}:\d+:\d+: ", result.stderr)
    missing = relume("edit", tmp_path / "nope.xml", "--port", "0")
    assert missing.returncode == 2 and len(missing.stderr.strip().splitlines()) == 1 and "nope.xml" in missing.stderr
    assert not os.path.exists(tmp_path / "site")


def test_a_file_whose_bytes_are_not_its_encoding_is_never_saved(tmp_path):
    path = str(tmp_path / "collection.xml")
    data = b'<?xml version="1.0" encoding="UTF-8"?>\n<collection>caf\xe9</collection>\n'
    with open(path, "wb") as f:
        f.write(data)
    loaded = document.read_document(path)
    assert loaded.cannot_save and "UTF-8" in loaded.cannot_save
    with pytest.raises(document.Unsavable):
        document.save(path, loaded.text, loaded.digest)
    assert read(path) == data and os.listdir(tmp_path) == ["collection.xml"]


def test_a_character_the_encoding_lacks_is_a_reference_where_one_means_it(tmp_path):
    path = str(tmp_path / "collection.xml")
    with open(path, "wb") as f:
        f.write(b'<?xml version="1.0" encoding="ISO-8859-1"?>\n<a b="x">\xe9</a>\n')
    loaded = document.read_document(path)
    assert loaded.cannot_save is None and loaded.text.endswith("<a b=\"x\">é</a>\n")
    assert document.encode(loaded, '<?xml version="1.0" encoding="ISO-8859-1"?>\n<a b="€">é€</a>') == \
        b'<?xml version="1.0" encoding="ISO-8859-1"?>\n<a b="&#8364;">\xe9&#8364;</a>'
    with pytest.raises(ContentErrors) as caught:
        document.encode(loaded, '<?xml version="1.0" encoding="ISO-8859-1"?>\n<a><!-- € --></a>')
    assert (caught.value.problems[0].line, caught.value.problems[0].column) == (2, 9)
