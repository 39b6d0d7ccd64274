"""``relume serve``: a face or a site on 127.0.0.1, for looking and testing.

A face folder (one with ``info.json``) is served inside the viewer page: ``/``
is ``web/face.html``, ``/viewer`` and ``/shaders`` the viewer, ``/face`` the
face. Any other folder (a site) is served as it is. Requests resolve through
real paths, so nothing outside the served folders is reachable, symbolic
links included.
"""

from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
import os
import posixpath
from urllib.parse import unquote, urlsplit

from .errors import InputError
from .manifest import MANIFEST

WEB = os.path.realpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "web"))
TYPES = {
    ".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8", ".mjs": "text/javascript",
    ".css": "text/css; charset=utf-8", ".json": "application/json", ".dzi": "application/xml",
    ".xml": "application/xml", ".xsd": "application/xml", ".vert": "text/plain; charset=utf-8",
    ".frag": "text/plain; charset=utf-8", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".png": "image/png",
    ".webp": "image/webp", ".svg": "image/svg+xml", ".mp3": "audio/mpeg", ".ogg": "audio/ogg",
    ".mp4": "video/mp4", ".webm": "video/webm", ".vtt": "text/vtt", ".woff2": "font/woff2",
}


def mounts(path):
    """URL prefix -> folder, longest prefix first, for what ``path`` is."""
    path = os.path.realpath(path)
    if not os.path.isdir(path):
        raise InputError(path, "no such folder to serve")
    if os.path.isfile(os.path.join(path, MANIFEST)):
        if not os.path.isdir(WEB):
            raise InputError(WEB, "the viewer's files are missing (serve from a Relume checkout)")
        return [("/face/", path), ("/", WEB)]
    return [("/", path)]


def resolve(table, url_path):
    """The real path a URL path names, or "" where it lies outside every mount."""
    path = posixpath.normpath("/" + unquote(urlsplit(url_path).path).lstrip("/"))  # no ".." above "/"
    for prefix, root in table:
        mount = prefix.rstrip("/")
        if prefix != "/" and path != mount and not path.startswith(prefix):
            continue
        parts = [p for p in path[len(mount):].split("/") if p]
        try:
            found = os.path.realpath(os.path.join(root, *parts))
        except ValueError:  # a NUL byte
            return ""
        return found if found == root or found.startswith(root + os.sep) else ""
    return ""


class Handler(SimpleHTTPRequestHandler):
    """Static files from the mounts; the face page at the root of a face."""

    def __init__(self, *args, table, **kwargs):
        self.table = table
        super().__init__(*args, directory=table[-1][1], **kwargs)

    def translate_path(self, path):
        found = resolve(self.table, path)
        if found == WEB and self.table[0][0] == "/face/":
            return os.path.join(WEB, "face.html")
        return found  # "" answers 404

    def list_directory(self, path):
        self.send_error(404, "No listing")
        return None

    def guess_type(self, path):
        return TYPES.get(os.path.splitext(path)[1].lower()) or super().guess_type(path)

    def end_headers(self):
        self.send_header("Cache-Control", "no-cache")
        self.send_header("X-Content-Type-Options", "nosniff")
        super().end_headers()

    def log_message(self, format, *args):
        pass  # quiet: the server prints its URL and nothing per request


def serve(path, port=8000, ready=None):
    """Serve until interrupted; ``ready(url)`` is called once listening."""
    table = mounts(path)
    try:
        server = ThreadingHTTPServer(("127.0.0.1", port), partial(Handler, table=table))
    except OSError as e:
        raise InputError(f"127.0.0.1:{port}", f"cannot listen ({e.strerror})")
    url = f"http://127.0.0.1:{server.server_address[1]}/"
    (ready or print)(url)
    with server:
        try:
            server.serve_forever()
        except KeyboardInterrupt:
            pass
