"""``relume site``: a collection XML in, a static site out.

The site is the web app (``web/``: kiosk, viewer, shaders) plus the content
(``content/``: the XML and its media, at the same relative paths) plus every
face it names (``faces/COIN-SIDE/``) and a thumbnail of each
(``thumbs/COIN-SIDE.png``). Nothing in it points outside it. A face whose
stack, basis and builder are unchanged since the last build of the same site
is reused, not rebuilt. The site is written atomically, like a face.
"""

import hashlib
import json
import os
import shutil
import sys

import numpy as np

from .. import __version__
from ..core.atomic import folder_beside
from ..core.imageio import write_image
from ..core.paths import WEB
from ..core.progress import bar
from ..face.manifest import read_face
from ..face.render import render
from ..fit.stack import stack_files
from ..make.build import Options, build
from .content import read_collection

STAMP = "source.json"  # in each built face: a digest of what it was built from (no path is published)
THUMB_PX = 384  # the largest level at most this size becomes the thumbnail
THUMB_LIGHT = (0.45, 0.45, 0.77)


def build_site(content_path, out, progress=None):
    """Validate, build and write the site; returns a one-line summary.

    ``progress(done, total, name)`` is told before each face (``name``, COIN-SIDE) and
    once at the end (``name`` None), for a caller that shows it elsewhere than the terminal."""
    collection = read_collection(content_path)
    for line in collection.warning_lines():
        print(line, file=sys.stderr)
    out = os.path.abspath(out)
    built = reused = 0
    with folder_beside(out) as tmp:
        shutil.copytree(WEB, tmp, dirs_exist_ok=True, ignore=shutil.ignore_patterns("editor"))  # the editor needs its server
        _copy_content(collection, os.path.join(tmp, "content"))
        os.makedirs(os.path.join(tmp, "thumbs"))
        total = len(collection.faces)
        for done, source in enumerate(bar(collection.faces, desc="faces")):
            if progress:
                progress(done, total, source.name)
            target = os.path.join(tmp, "faces", source.name)
            thumb = os.path.join("thumbs", f"{source.name}.png")
            stamp = fingerprint(source)
            if _reuse(stamp, os.path.join(out, "faces", source.name), target):
                reused += 1
                if os.path.isfile(os.path.join(out, thumb)):
                    _link_or_copy(os.path.join(out, thumb), os.path.join(tmp, thumb))
                    continue
            else:
                _make_face(source, stamp, target)
                built += 1
            _thumbnail(target, os.path.join(tmp, thumb))
        if progress:
            progress(total, total, None)
    return f"{len(collection.faces)} faces ({built} built, {reused} reused), {len(collection.media)} media files"


def _copy_content(collection, folder):
    """The collection as UTF-8 (what the app reads, whatever the curator saved it in) and its media."""
    os.makedirs(folder)
    source = os.path.dirname(collection.path)
    with open(os.path.join(folder, "collection.xml"), "wb") as f:
        f.write(collection.utf8)
    for relative in collection.media:
        os.makedirs(os.path.dirname(os.path.join(folder, relative)), exist_ok=True)
        shutil.copy2(os.path.join(source, relative), os.path.join(folder, relative))


def fingerprint(source):
    """A digest of what a face is built from: the builder, the basis, the layers, bands and pixel size,
    and every input file's path, size and time. Only the digest is written into
    the published face, so the site shows nothing of the curator's folders."""
    if source.face:
        files = [os.path.join(source.face, "info.json")]
    elif source.fitted:
        files = _fitted_files(source.fitted)
    else:
        files = [f for stack in (source.stack, *(path for _, path in source.bands)) for f in _stack_files(stack)]
    stats = [(os.path.abspath(f), os.stat(f)) for f in files]
    inputs = {"builder": __version__, "basis": source.basis, "stack": source.stack, "fitted": source.fitted,
              "face": source.face, "layers": list(source.layers), "bands": [list(b) for b in source.bands],
              "pixel_size": source.pixel_size, "files": [[path, st.st_size, st.st_mtime_ns] for path, st in stats]}
    digest = hashlib.sha256(json.dumps(inputs, sort_keys=True).encode("utf-8")).hexdigest()
    return {"builder": __version__, "inputs": digest}


def _stack_files(stack):
    lp, paths = stack_files(stack)  # names only: read_collection has checked the images
    return [lp.path, *paths]


def _fitted_files(path):
    """The file, or every file of a fitted folder (its manifest and planes)."""
    if os.path.isfile(path):
        return [path]
    return [os.path.join(root, f) for root, _, names in sorted(os.walk(path)) for f in sorted(names)]


def _reuse(stamp, old, target):
    """Link the old site's face into the new one if it was built from the inputs ``stamp`` names."""
    try:
        with open(os.path.join(old, STAMP), encoding="utf-8") as f:
            old_stamp = json.load(f)
    except (OSError, ValueError):
        return False
    if old_stamp != stamp:
        return False
    shutil.copytree(old, target, copy_function=_link_or_copy)
    return True


def _make_face(source, stamp, target):
    if source.face:
        shutil.copytree(source.face, target, copy_function=_link_or_copy)
    else:
        build(source.stack or source.fitted, target, Options(basis=source.basis, layers=source.layers,
                                                             bands=source.bands, pixel_size=source.pixel_size))
    with open(os.path.join(target, STAMP), "w", encoding="utf-8") as f:
        json.dump(stamp, f, indent=1)


def _link_or_copy(src, dst):
    """Hard links keep a reused face free (same disk); a copy where links cannot be made."""
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _thumbnail(face_dir, path):
    face = read_face(face_dir)
    level = next((l for l in reversed(face.levels) if max(l.width, l.height) <= THUMB_PX), face.levels[0])
    light = np.array(THUMB_LIGHT) / np.linalg.norm(THUMB_LIGHT)
    write_image(path, render(face, light, level.number))
