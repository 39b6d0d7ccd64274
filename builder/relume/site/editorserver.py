"""``relume edit``'s HTTP side: the editor's page and the kiosk over the
collection being edited, and the JSON API the page calls (``editor``).

It listens on 127.0.0.1 only and answers only requests addressed to
``127.0.0.1:PORT`` or ``localhost:PORT`` (a page elsewhere cannot reach it
through a name it rebinds to this machine), and every ``/api/`` request must
carry the session's token in ``X-Relume-Token``: a page of another origin can
neither read the token nor send that header without the server agreeing.

Static files are ``relume serve``'s: ``/content/`` is the collection's folder,
``/faces/`` and ``/thumbs/`` the built site's, ``/`` the web app; ``/preview/``
is all of it again with the last draft as ``content/collection.xml``.
"""

from functools import partial
import hmac
import json
import os
import secrets
import sys
import traceback
from urllib.parse import parse_qs, urlsplit

from ..core.errors import ContentErrors, InputError, OutputError, ReportedError
from ..core.paths import WEB
from . import uploads
from .content import parse
from .document import Changed, Unsavable
from .editor import Editor, default_site
from .serve import Handler, Server, url_path

TOKEN_HEADER = "X-Relume-Token"
PREVIEW = "/preview"
PREVIEW_COLLECTION = "/preview/content/collection.xml"
JSON_BYTES = 256 * 2**20  # a draft: far more than any collection (its texts are 10 MB at most each)


class BadRequest(InputError):
    """A request the API cannot take as it is (400, or the status it names)."""

    def __init__(self, message, status=400):
        super().__init__("request", message)
        self.status = status

    def __str__(self):
        return self.message  # about the request, not a file


# The status an API error answers, first match; the message is the error's one line.
STATUSES = ((BadRequest, None), (Changed, 409), (uploads.Outside, 403), (uploads.NotMedia, 400),
            (ContentErrors, 422), (Unsavable, 422), (OutputError, 500), (ReportedError, 400))


def edit(path, port=8000, site=None, ready=None):
    """Edit the collection at ``path`` until interrupted; ``ready(site, url)`` is called once listening.
    A file that is not well-formed is refused (ContentErrors) as ``relume validate`` refuses it."""
    tree, problems, _ = parse(path)
    if tree is None:
        raise ContentErrors(path, problems)
    site = os.path.abspath(site or default_site(path))
    editor = Editor(path, site)
    token = secrets.token_urlsafe(24)
    try:
        server = Server(("127.0.0.1", port), None)
    except OSError as e:
        raise InputError(f"127.0.0.1:{port}", f"cannot listen ({e.strerror})")
    port = server.server_address[1]
    server.RequestHandlerClass = partial(EditorHandler, table=mounts(path, site), editor=editor, token=token,
                                         hosts={f"127.0.0.1:{port}", f"localhost:{port}"})
    url = f"http://127.0.0.1:{port}/editor/?token={token}"
    (ready or (lambda site, url: print(url, flush=True)))(site, url)
    editor.builds.request()
    with server:
        try:
            server.run()
        except KeyboardInterrupt:
            pass


def mounts(path, site):
    """URL prefix -> real path, longest first: the web app, the collection, the built faces; all again
    under /preview/. The file is content/collection.xml whatever its name, as the app asks for that."""
    site = os.path.realpath(site)
    plain = [("/content/collection.xml/", os.path.realpath(path)),
             ("/content/", os.path.realpath(os.path.dirname(os.path.abspath(path)))),
             ("/faces/", os.path.join(site, "faces")), ("/thumbs/", os.path.join(site, "thumbs")), ("/", WEB)]
    table = plain + [(PREVIEW + prefix, root) for prefix, root in plain]
    return sorted(table, key=lambda mount: -len(mount[0]))


class EditorHandler(Handler):
    """``relume serve``'s static files, the preview's draft, and the API."""

    def __init__(self, *args, editor, token, hosts, **kwargs):
        self.editor, self.token, self.hosts = editor, token, hosts
        super().__init__(*args, **kwargs)

    def parse_request(self):
        """Refuse, before anything else, a request addressed to another host name."""
        if not super().parse_request():
            return False
        if (self.headers["Host"] or "").strip().lower() not in self.hosts:
            self.send_json(403, {"error": "this editor answers only requests to its own address, "
                                          f"http://{min(self.hosts)}/"})
            return False
        return True

    def do_GET(self, body=True):
        path = url_path(self.path)
        if path == "/api" or path.startswith("/api/"):
            return self.api(path) if body else self.send_json(405, {"error": "HEAD is not part of the API"})
        if path == PREVIEW_COLLECTION:
            try:
                return self.send_bytes(200, "application/xml", self.editor.preview(), body)
            except ReportedError:  # no draft, and the file is gone
                return self.send_error(404)
        super().do_GET(body)

    def do_POST(self):
        path = url_path(self.path)
        if not path.startswith("/api/"):
            return self.send_json(405, {"error": "only the editor's API (/api/...) takes POST"})
        self.api(path)

    def api(self, path):
        """Answer an API request, refused without the token, nothing changed."""
        given = (self.headers[TOKEN_HEADER] or "").encode("utf-8", "surrogateescape")
        if not hmac.compare_digest(given, self.token.encode("ascii")):
            return self.send_json(403, {"error": f"this request lacks the editor's token ({TOKEN_HEADER}); open "
                                                 "the editor from the URL that relume edit printed"})
        route = ROUTES.get((self.command, path))
        if route is None:
            known = any(p == path for _, p in ROUTES)
            return self.send_json(405 if known else 404, {"error": f"{self.command} {path} is not part of the API"})
        try:
            status, answer = route(self)
        except Exception as e:
            status, answer = self.failure(e)
        if status == 204:
            return self.send_status(204, {})
        self.send_json(status, answer)

    def failure(self, error):
        """(status, answer) for an error of an API call."""
        for kind, status in STATUSES:
            if isinstance(error, kind):
                answer = {"error": str(error).splitlines()[0] if isinstance(error, ContentErrors) else str(error)}
                if isinstance(error, ContentErrors):
                    answer["problems"] = [vars(p) for p in error.problems]
                return status or error.status, answer
        if isinstance(error, OSError):
            return 500, {"error": f"{error.filename or 'the editor'}: {error.strerror or error}"}
        traceback.print_exc(file=sys.stderr)  # a bug: the terminal shows it, the page says so
        return 500, {"error": f"the editor failed ({type(error).__name__}: {error}); see its terminal"}

    def query(self, name):
        values = parse_qs(urlsplit(self.path).query, keep_blank_values=True).get(name)
        return values[0] if values else None

    def length(self, limit):
        """The request body's length, at most ``limit``."""
        if self.headers["Transfer-Encoding"]:
            raise BadRequest("send the body with a Content-Length, not in chunks", 411)
        given = self.headers["Content-Length"]
        if given is None or not given.strip().isdigit():
            raise BadRequest("the request needs a Content-Length", 411)
        if int(given) > limit:
            raise BadRequest(f"the body is {int(given):,} bytes; the editor takes at most {limit:,}", 413)
        return int(given)

    def chunks(self, length):
        """The request body, a MiB at a time."""
        left = length
        while left:
            chunk = self.rfile.read(min(left, 2**20))
            if not chunk:
                raise BadRequest("the body ended before its Content-Length")
            left -= len(chunk)
            yield chunk

    def json_body(self, *fields):
        """The values of ``fields`` in a JSON object body (each a string)."""
        data = b"".join(self.chunks(self.length(JSON_BYTES)))
        try:
            body = json.loads(data)
        except ValueError as e:
            raise BadRequest(f"the body is not JSON ({e})") from None
        if not isinstance(body, dict) or not all(isinstance(body.get(f), str) for f in fields):
            raise BadRequest(f"the body must be a JSON object with {', '.join(fields)} as strings")
        return [body[f] for f in fields]

    def drain(self):
        """Read a body the call has no use for, so that the connection can carry the next request."""
        if self.headers["Content-Length"] or self.headers["Transfer-Encoding"]:
            for _ in self.chunks(self.length(JSON_BYTES)):
                pass

    def send_json(self, status, answer):
        data = json.dumps(answer, ensure_ascii=False).encode("utf-8")
        self.send_bytes(status, "application/json", data)

    def send_bytes(self, status, kind, data, body=True):
        """One whole response; the connection closes after an error to a POST, whose body may be unread."""
        self.cache = "no-store" if kind == "application/json" else "no-cache"
        headers = {"Content-Type": kind, "Content-Length": str(len(data))}
        if status >= 400 and self.command == "POST" or status == 403:
            headers["Connection"] = "close"
        self.send_status(status, headers)
        if body and self.command != "HEAD":
            self.wfile.write(data)


def _collection(handler):
    return 200, handler.editor.collection()


def _sources(handler):
    return 200, handler.editor.sources()


def _status(handler):
    return 200, handler.editor.status()


def _check(handler):
    return 200, handler.editor.check(*handler.json_body("text"))


def _save(handler):
    return 200, handler.editor.save(*handler.json_body("text", "digest"))


def _draft(handler):
    handler.editor.keep_draft(*handler.json_body("text"))
    return 204, None


def _media(handler):
    name = handler.query("name")
    if name is None:
        raise BadRequest("name the file: /api/media?name=FILE.EXT")
    uploads.safe_name(name)  # a bad name or folder is refused before the body is read
    uploads.target_folder(handler.editor.folder, handler.query("folder"))
    length = handler.length(uploads.MAX_BYTES)
    return 200, handler.editor.add_media(name, handler.chunks(length), handler.query("folder"))


def _build(handler):
    handler.drain()  # the page may send {}
    handler.editor.builds.request()
    return 202, {"faces": handler.editor.builds.status()}


ROUTES = {("GET", "/api/collection"): _collection, ("GET", "/api/sources"): _sources,
          ("GET", "/api/status"): _status, ("POST", "/api/check"): _check, ("POST", "/api/save"): _save,
          ("POST", "/api/draft"): _draft, ("POST", "/api/media"): _media, ("POST", "/api/build"): _build}
