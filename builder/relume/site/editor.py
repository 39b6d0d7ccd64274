"""``relume edit``: what the curator's visual editor does to a collection,
apart from HTTP (``editorserver``).

The page loads the file's text, has drafts checked by the rules of ``relume
validate``, shows a draft in the kiosk (``/preview/``) and saves it over the
file only if the file is still what it loaded. The faces are built into a
site folder by ``relume site``'s own code in a background thread, one build
at a time, after the editor starts and after each save.
"""

from dataclasses import asdict
import hashlib
import os
import sys
import threading
import traceback

from ..core.errors import ContentErrors, ReportedError
from ..face.manifest import MANIFEST
from ..fit import stack
from ..formats import is_fitted, is_tiled
from . import document, uploads
from .content import read_collection
from .site import build_site

MAX_SOURCES = 1000
WAITING = "the collection has problems; faces are built once it is valid"


def default_site(path):
    """Where a collection's faces are built when --site is not given: a folder of the user's cache
    for each collection file, so that its faces are reused from one editing session to the next."""
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    key = hashlib.sha256(os.path.abspath(path).encode("utf-8", "surrogateescape")).hexdigest()[:16]
    return os.path.join(cache, "relume", "edit", key)


class Editor:
    """One collection file being edited: the API's operations, each returning what it answers."""

    def __init__(self, path, site):
        self.path = path
        self.folder = os.path.dirname(os.path.abspath(path))
        self.site = os.path.abspath(site)
        self.document = document.read_document(path)  # the last one loaded: drafts are encoded as it is
        self.draft = None  # bytes of the last draft posted, for /preview/
        self.builds = FaceBuilds(path, self.site)

    def collection(self):
        """The file as the page edits it."""
        try:
            self.document = loaded = document.read_document(self.path)
        except ReportedError as e:
            raise document.Changed(self.path, f"{e.message} (it was open in the editor)") from None
        why = loaded.cannot_save and f"{self.path}: {loaded.cannot_save}"
        return {"name": os.path.basename(self.path), "text": loaded.text, "encoding": loaded.encoding,
                "bom": bool(loaded.bom), "digest": loaded.digest, "cannot_save": why}

    def check(self, text):
        """The draft's problems and warnings, as ``relume validate`` finds them in the file."""
        try:
            collection = read_collection(self.path, document.encode(self.document, text))
        except ContentErrors as e:
            return _problems(e.problems, e.warnings)
        return _problems([], collection.warnings)

    def save(self, text, loaded):
        """Write the draft (see ``document.save``), then build the faces from it."""
        new_digest, backup = document.save(self.path, text, loaded)
        self.document = document.read_document(self.path)
        self.builds.request()
        return {"digest": new_digest, "backup": backup, **self.check(text)}

    def keep_draft(self, text):
        """Keep the draft for /preview/ (written as the file would be, whatever it holds)."""
        self.draft = document.encode(self.document, text, lenient=True)

    def preview(self):
        """The bytes /preview/ shows as the collection: the last draft, else the file."""
        return self.draft if self.draft is not None else document.read_bytes(self.path)

    def add_media(self, name, chunks, folder=None):
        """Store an uploaded file (see ``uploads.store``)."""
        return {"src": uploads.store(self.folder, name, chunks, folder)}

    def sources(self):
        """What a new coin face could be made from, under the collection's folder."""
        return {"sources": face_sources(self.folder, skip=(self.site,))}

    def status(self):
        """The file's digest now (the page tells a change on disk by it) and the faces' build."""
        try:
            current = document.digest(document.read_bytes(self.path))
        except ReportedError:
            current = None
        return {"digest": current, "faces": self.builds.status()}


def _problems(problems, warnings):
    return {"problems": [asdict(p) for p in problems], "warnings": [asdict(w) for w in warnings]}


class FaceBuilds:
    """The site's faces, built from the file on disk in a background thread, one build at a time:
    a request during a build is met by one more build after it. Between builds the last site
    stays where it is (``build_site`` swaps a finished one in)."""

    def __init__(self, path, site):
        self.path, self.site = path, site
        self.lock = threading.Lock()
        self.wanted = self.running = False
        self.state = {"state": "waiting", "done": 0, "total": 0, "current": None, "message": "not built yet"}

    def request(self):
        """Build soon: now, or after the build under way."""
        with self.lock:
            self.wanted = True
            if self.running:
                return
            self.running = True
            self.state = _building()  # at once, so that a status just after a save does not say ready
        threading.Thread(target=self._run, name="faces", daemon=True).start()

    def status(self):
        with self.lock:
            return dict(self.state)

    def _run(self):
        while True:
            with self.lock:
                if not self.wanted:
                    self.running = False
                    return
                self.wanted = False
                self.state = _building()
            outcome = self._build()
            with self.lock:  # with another build to come, the state stays "building"
                self.state = _building() if self.wanted else {**self.state, **outcome, "current": None}

    def _progress(self, done, total, name):
        with self.lock:
            self.state = {**self.state, "done": done, "total": total, "current": name,
                          "message": f"building {name}" if name else "putting the site in place"}

    def _build(self):
        """What the build came to, for the state."""
        try:
            # here, in this thread: the editor's builds are one changed face at a time, and a process
            # pool would outlive a server that is stopped
            summary = build_site(self.path, self.site, self._progress, jobs=1)
        except ContentErrors:
            return {"state": "waiting", "message": WAITING}
        except ReportedError as e:
            return {"state": "failed", "message": str(e)}
        except Exception as e:  # a bug: the editor goes on, the terminal has the traceback
            traceback.print_exc(file=sys.stderr)
            return {"state": "failed", "message": f"the face build failed ({type(e).__name__}: {e}); "
                                                  "see the terminal that runs relume edit"}
        return {"state": "ready", "message": summary}


def _building():
    return {"state": "building", "done": 0, "total": 0, "current": None, "message": "reading the collection"}


def face_sources(folder, skip=(), limit=MAX_SOURCES):
    """[{"kind": "stack" | "fitted" | "face", "path": POSIX path relative to ``folder``}]: stacks (folders
    holding a .lp file), fitted files (.rti, .ptm, Relight's folders) and built faces, hidden folders
    and links skipped, nothing looked for inside a stack or a face, at most ``limit``, by path."""
    found = []
    skip = {os.path.realpath(s) for s in skip}
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and os.path.realpath(os.path.join(root, d)) not in skip)
        relative = os.path.relpath(root, folder).replace(os.sep, "/")
        kind = _folder_kind(root, files) if root != folder else None
        if kind:
            found.append({"kind": kind, "path": relative})
            dirs[:] = []
            continue
        for name in sorted(files):
            path = os.path.join(root, name)
            if not name.startswith(".") and name.lower().endswith((".rti", ".ptm")) and is_fitted(path):
                found.append({"kind": "fitted", "path": name if root == folder else f"{relative}/{name}"})
        if len(found) >= limit:
            break
    return sorted(found[:limit], key=lambda source: source["path"])


def _folder_kind(path, files):
    """"stack", "face" or "fitted" for a folder that is one of them, else None."""
    try:
        if MANIFEST in files:
            return "face" if is_tiled(path) else "fitted" if is_fitted(path) else None
        return "stack" if stack.claims(path) else None
    except (ReportedError, OSError, ValueError):  # a damaged manifest: not something to offer
        return None
