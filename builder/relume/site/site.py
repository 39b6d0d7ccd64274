"""``relume site``: a collection XML in, a static site out.

The site is the web app (``web/``: kiosk, viewer, shaders) plus the content
(``content/``: the XML and its media, at the same relative paths) plus every
face it names (``faces/COIN-SIDE/``) and a thumbnail of each
(``thumbs/COIN-SIDE.png``). Nothing in it points outside it. The faces are
built first, in parallel (``workers``), into a store beside the site
(``faces``); a face whose inputs and options are unchanged since the last
build of the site, or that a killed build had finished, is taken as it is.
Then the site is written atomically, like a face, and the store removed.
"""

from contextlib import contextmanager
import os
import shutil
import sys
import time

from ..core.atomic import folder_beside
from ..core.errors import OutputError
from ..core.paths import WEB
from ..core.progress import bar
from .content import read_collection
from .faces import (adopt, face_folder, fingerprint, finished, held_store, image_count, link_or_copy,
                    thumb_file)
from .workers import run_faces


def build_site(content_path, out, progress=None, jobs=None, scheduler=None):
    """Validate, build and write the site; returns a one-line summary.

    jobs: faces built at once on this machine (default: one per core); scheduler: a Dask
    scheduler's address (``tcp://HOST:PORT``) to build them on its workers instead.
    ``progress(done, total, name)`` is told as faces finish (``name``: one still building) and
    once at the end (``name`` None), for a caller that shows it elsewhere than the terminal."""
    collection = read_collection(content_path)
    for line in collection.warning_lines():
        print(line, file=sys.stderr)
    out, faces, jobs = os.path.abspath(out), collection.faces, jobs or os.cpu_count() or 1
    with held_store(out) as store:
        with _named_as_site(store, out):
            tasks, kept = _faces_to_build(faces, out, store)
            started = time.perf_counter()
            images = _build_faces(tasks, len(faces), progress, jobs, scheduler)
            seconds = time.perf_counter() - started
        with folder_beside(out) as tmp:
            shutil.copytree(WEB, tmp, dirs_exist_ok=True, ignore=shutil.ignore_patterns("editor"))  # the editor needs its server
            _copy_content(collection, os.path.join(tmp, "content"))
            _put_faces(faces, store, tmp)
        if progress:
            progress(len(faces), len(faces), None)
        shutil.rmtree(store, ignore_errors=True)  # while held: a build that starts now finds no store to resume
    return _summary(collection, tasks, kept, images, seconds, jobs, scheduler)


@contextmanager
def _named_as_site(store, site):
    """A face that cannot be written into the store is the site that cannot be written: the user named it."""
    try:
        yield
    except OutputError as e:
        if not e.path.startswith(store):
            raise
        raise OutputError(site, e.message) from None


def _faces_to_build(faces, site, store):
    """([(source, stamp, store)] to build, {'reused': n, 'resumed': n}): a face a killed build of
    this site finished is resumed; one the old site holds, built from the same inputs, reused."""
    tasks, kept = [], {"reused": 0, "resumed": 0}
    for source in faces:
        stamp = fingerprint(source)
        if finished(face_folder(store, source.name), thumb_file(store, source.name), stamp):
            kept["resumed"] += 1
        elif adopt(site, store, source.name, stamp):
            kept["reused"] += 1
        else:
            tasks.append((source, stamp, store))
    return tasks, kept


def _build_faces(tasks, total, progress, jobs, scheduler):
    """Run the builds, with one bar across them (images decoded per second, time left); returns
    how many images they decoded."""
    images = {source.name: image_count(source) for source, _, _ in tasks}
    waiting = [source.name for source, _, _ in tasks]
    done = total - len(tasks)
    if progress and tasks:
        progress(done, total, waiting[0])
    with bar(total=sum(images.values()) or None, desc=f"faces {done}/{total}", unit=" images") as shown:
        for name in run_faces(tasks, jobs, scheduler):
            done += 1
            waiting.remove(name)
            shown.set_description(f"faces {done}/{total}")
            shown.update(images[name])
            if progress and waiting:
                progress(done, total, waiting[0])
    return sum(images.values())


def _put_faces(faces, store, site):
    os.makedirs(os.path.join(site, "faces"))
    os.makedirs(os.path.join(site, "thumbs"))
    for source in faces:
        shutil.copytree(face_folder(store, source.name), os.path.join(site, "faces", source.name),
                        copy_function=link_or_copy)
        link_or_copy(thumb_file(store, source.name), os.path.join(site, "thumbs", f"{source.name}.png"))


def _summary(collection, tasks, kept, images, seconds, jobs, scheduler):
    line = (f"{len(collection.faces)} faces ({len(tasks)} built, {kept['reused']} reused"
            + (f", {kept['resumed']} resumed" if kept["resumed"] else "") + f"), {len(collection.media)} media files")
    if images:
        where = f"on {scheduler}" if scheduler else f"{jobs} job{'s' if jobs > 1 else ''}"
        line += f"; {images} images in {seconds:.1f} s ({images / max(seconds, 1e-9):.1f} images/s, {where})"
    return line


def _copy_content(collection, folder):
    """The collection as UTF-8 (what the app reads, whatever the curator saved it in) and its media."""
    os.makedirs(folder)
    source = os.path.dirname(collection.path)
    with open(os.path.join(folder, "collection.xml"), "wb") as f:
        f.write(collection.utf8)
    for relative in collection.media:
        os.makedirs(os.path.dirname(os.path.join(folder, relative)), exist_ok=True)
        shutil.copy2(os.path.join(source, relative), os.path.join(folder, relative))
