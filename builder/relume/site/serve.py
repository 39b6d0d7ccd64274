"""``relume serve``: a face or a site on 127.0.0.1, for looking and testing.

A face folder (one with ``info.json``) is served inside the viewer page: ``/``
is ``web/face.html``, ``/viewer`` and ``/shaders`` the viewer, ``/face`` the
face. Any other folder (a site) is served as it is. Requests resolve through
real paths, so nothing outside the served folders is reachable, symbolic
links included, and no hidden file or folder (a name starting with ``.``).

It answers as a production server should, so that what works here works when
published: byte ranges (media seek), validators (``ETag``, ``Last-Modified``,
304), long caching only for versioned tiles, and a Content-Security-Policy.
A connection takes a thread only once it has sent something, and is dropped
after ``TIMEOUT`` seconds of silence.
"""

from email.utils import formatdate, mktime_tz, parsedate_tz
from functools import partial
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
import mimetypes
import os
import posixpath
import re
import selectors
import sys
import threading
import time
from urllib.parse import parse_qs, quote, unquote, urlsplit

from ..core.errors import InputError
from ..core.paths import WEB
from ..face.manifest import MANIFEST

TYPES = {
    ".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8", ".mjs": "text/javascript",
    ".css": "text/css; charset=utf-8", ".json": "application/json", ".dzi": "application/xml",
    ".xml": "application/xml", ".xsd": "application/xml", ".vert": "text/plain; charset=utf-8",
    ".frag": "text/plain; charset=utf-8", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".png": "image/png",
    ".webp": "image/webp", ".svg": "image/svg+xml", ".mp3": "audio/mpeg", ".ogg": "audio/ogg",
    ".mp4": "video/mp4", ".webm": "video/webm", ".vtt": "text/vtt", ".woff2": "font/woff2",
}
# The site's policy: the app's scripts and styles are files of the site, nothing inline, nothing from
# elsewhere. The site's pages carry the same one, less frame-ancestors, in a <meta> tag for static hosting.
CONTENT_SECURITY_POLICY = ("default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
                           "media-src 'self' blob:; connect-src 'self'; font-src 'self'; object-src 'none'; "
                           "base-uri 'self'; form-action 'none'; frame-ancestors 'none'")
# An SVG (a curator's media, opened by itself) is a document that could run script: none may run.
SVG_POLICY = "default-src 'none'; style-src 'unsafe-inline'; img-src data:; sandbox"
# A tile URL with ?v=REVISION (the face's content hash) names bytes that never change.
VERSIONED_TILE = re.compile(r"/[^/]+_files/\d+/\d+_\d+\.(?:jpe?g|png|webp)$")
IMMUTABLE = "public, max-age=31536000, immutable"
TIMEOUT = 5  # seconds of silence after which a connection is dropped: stalled, slow or idle keep-alive
THREADS = 128  # connections served at once; the next one waits until a thread is free
BACKLOG = 1024  # connections the kernel queues before accept: 5 (the default) made clients retry after 1 s
WHOLE, UNSATISFIABLE = None, ()  # what byte_range answers besides (first, last)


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


def url_path(url):
    """The decoded path of a URL, normalised so that no ".." climbs above "/" (query and fragment dropped)."""
    return posixpath.normpath("/" + unquote(urlsplit(url).path).lstrip("/"))


def resolve(table, url):
    """The real path a URL names, or "" where it lies outside every mount or is hidden."""
    path = url_path(url)
    for prefix, root in table:
        mount = prefix.rstrip("/")
        if prefix != "/" and path != mount and not path.startswith(prefix):
            continue
        parts = [p for p in path[len(mount):].split("/") if p]
        try:
            found = os.path.realpath(os.path.join(root, *parts))
        except ValueError:  # a NUL byte
            return ""
        inside = found == root or found.startswith(root + os.sep)
        hidden = any(p.startswith(".") for p in parts + found[len(root):].split(os.sep))  # .git, .env, .NAME.tmp
        return found if inside and not hidden else ""
    return ""


def byte_range(header, size):
    """(first, last) byte of a single ``Range: bytes=...`` within ``size``; WHOLE where there is no range
    header, or one this server does not honour (several ranges, bad syntax); UNSATISFIABLE past the end."""
    m = re.fullmatch(r"\s*bytes\s*=\s*(\d*)\s*-\s*(\d*)\s*", header or "")
    if not m or m.groups() == ("", ""):
        return WHOLE
    first, last = m.groups()
    if not first:  # the last N bytes
        count = int(last)
        return (max(size - count, 0), size - 1) if count and size else UNSATISFIABLE
    start, end = int(first), int(last) if last else None
    if end is not None and end < start:  # malformed: ignored, as RFC 9110 allows
        return WHOLE
    if start >= size:
        return UNSATISFIABLE
    return start, size - 1 if end is None else min(end, size - 1)


class Handler(BaseHTTPRequestHandler):
    """Static files from the mounts; the face page at the root of a face."""

    protocol_version = "HTTP/1.1"  # keep-alive: a view's tiles come over a few connections, not one each
    timeout = TIMEOUT
    disable_nagle_algorithm = True  # the body follows the headers at once, not a delayed ACK later

    def __init__(self, *args, table, **kwargs):
        self.table = table
        super().__init__(*args, **kwargs)

    def handle_one_request(self):
        self.policy, self.cache = CONTENT_SECURITY_POLICY, "no-cache"  # until a file found says otherwise
        super().handle_one_request()

    def do_GET(self, body=True):
        path = self.file_for(self.path)
        if path is None:
            return
        try:
            file = open(path, "rb")
        except OSError:
            return self.send_error(404)
        with file:
            self.send_opened(file, path, body)

    def do_HEAD(self):
        self.do_GET(body=False)

    def file_for(self, url):
        """The real path of the file a URL names; None once a 404 or a redirect is sent."""
        found = resolve(self.table, url)
        if os.path.isdir(found):
            if not urlsplit(url).path.endswith("/"):
                return self.redirect_to_folder(url)
            face_page = found == WEB and self.table[0][0] == "/face/"
            found = resolve(self.table, quote(posixpath.join(url_path(url), "face.html" if face_page else "index.html")))
        if not os.path.isfile(found):
            return self.send_error(404)
        return found

    def redirect_to_folder(self, url):
        """301 to the folder's URL with its slash, which relative links inside it need."""
        query = urlsplit(url).query
        location = quote(url_path(url).rstrip("/") + "/") + (f"?{query}" if query else "")
        self.send_status(301, {"Location": location, "Content-Length": "0"})

    def send_opened(self, file, path, body):
        """200, 206, 304 or 416 for an open file, as the request's validators and range ask."""
        stat = os.fstat(file.fileno())
        size = stat.st_size
        headers = {"ETag": f'"{size:x}-{stat.st_mtime_ns:x}"', "Last-Modified": formatdate(stat.st_mtime, usegmt=True)}
        kind = TYPES.get(os.path.splitext(path)[1].lower()) or mimetypes.guess_type(path)[0] or "application/octet-stream"
        self.choose_policies(kind)
        if self.not_modified(headers["ETag"], stat.st_mtime):
            return self.send_status(304, headers)
        span = byte_range(self.headers["Range"], size) if self.headers["If-Range"] in (None, *headers.values()) else WHOLE
        if span == UNSATISFIABLE:
            self.cache = "no-cache"
            return self.send_status(416, {"Content-Range": f"bytes */{size}", "Content-Length": "0"})
        first, last = span or (0, size - 1)
        headers.update({"Content-Type": kind, "Content-Length": str(last - first + 1), "Accept-Ranges": "bytes"})
        if span:
            headers["Content-Range"] = f"bytes {first}-{last}/{size}"
        self.send_status(206 if span else 200, headers)
        if body and last >= first:
            self.connection.sendfile(file, first, last - first + 1)  # the kernel copies; bounded by the timeout

    def choose_policies(self, kind):
        """The stricter policy for an SVG; the long cache for a versioned tile."""
        if kind == "image/svg+xml":
            self.policy = SVG_POLICY
        if VERSIONED_TILE.search(url_path(self.path)) and parse_qs(urlsplit(self.path).query).get("v"):
            self.cache = IMMUTABLE

    def not_modified(self, etag, mtime):
        """Whether the client's copy is current (If-None-Match wins over If-Modified-Since, as RFC 9110 says)."""
        tags = self.headers["If-None-Match"]
        if tags is not None:
            return tags.strip() == "*" or etag in (t.strip().removeprefix("W/") for t in tags.split(","))
        since = parsedate_tz(self.headers["If-Modified-Since"] or "")
        return since is not None and int(mtime) <= mktime_tz(since)

    def send_status(self, code, headers):
        self.send_response(code)
        for name, value in headers.items():
            self.send_header(name, value)
        self.end_headers()

    def end_headers(self):
        self.send_header("Cache-Control", self.cache)
        self.send_header("Content-Security-Policy", self.policy)
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Referrer-Policy", "same-origin")
        super().end_headers()

    def log_message(self, format, *args):
        pass  # quiet: the server prints its URL and nothing per request


class Server(ThreadingHTTPServer):
    """Accepted connections wait in one selector, without a thread, until they send something (silent
    ones are closed after TIMEOUT); then at most THREADS of them are served at once."""

    request_queue_size = BACKLOG
    block_on_close = False  # Ctrl-C stops at once, not after every keep-alive connection's timeout

    def __init__(self, address, handler):
        super().__init__(address, handler)
        self.socket.setblocking(False)  # a connection reset before accept() must not block the loop
        self.slots = threading.BoundedSemaphore(THREADS)

    def run(self):
        """Serve until interrupted."""
        with selectors.DefaultSelector() as waiting:
            waiting.register(self.socket, selectors.EVENT_READ)
            while True:
                for key, _ in waiting.select(1):
                    if key.fileobj is self.socket:
                        self.admit(waiting)
                    else:
                        waiting.unregister(key.fileobj)
                        self.slots.acquire()  # all THREADS busy: wait; new connections queue in the backlog
                        self.process_request(key.fileobj, key.data[0])
                self.close_silent(waiting)

    def admit(self, waiting):
        try:
            connection, address = self.socket.accept()
        except (BlockingIOError, ConnectionError):  # gone before accepted
            return
        except OSError:  # out of file descriptors: wait for some to close rather than spin
            return time.sleep(0.1)
        waiting.register(connection, selectors.EVENT_READ, (address, time.monotonic() + TIMEOUT))

    def close_silent(self, waiting):
        now = time.monotonic()
        for key in [k for k in waiting.get_map().values() if k.data and k.data[1] < now]:
            waiting.unregister(key.fileobj)
            self.shutdown_request(key.fileobj)

    def process_request_thread(self, request, client_address):
        try:
            super().process_request_thread(request, client_address)
        finally:
            self.slots.release()

    def handle_error(self, request, client_address):
        if not isinstance(sys.exc_info()[1], OSError):  # a client gone mid-reply is not an error
            super().handle_error(request, client_address)


def end_stopped():
    """End a stopped server's process without the libraries' exit handlers: OpenBLAS 0.3.31 (numpy 2.4's)
    can deadlock joining its idle threads at exit, which left a stopped ``relume edit`` running for good.
    A stopped server has nothing left to write (a face build under way is in a scratch folder)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def serve(path, port=8000, ready=None):
    """Serve until interrupted; ``ready(url)`` is called once listening."""
    table = mounts(path)
    try:
        server = Server(("127.0.0.1", port), partial(Handler, table=table))
    except OSError as e:
        raise InputError(f"127.0.0.1:{port}", f"cannot listen ({e.strerror})")
    url = f"http://127.0.0.1:{server.server_address[1]}/"
    (ready or print)(url)
    with server:
        try:
            server.run()
        except KeyboardInterrupt:
            pass
