"""Which face each ``<face>`` of a collection names, checked: its ``<source>``
(a stack to build, a file fitted elsewhere to tile, or a face built by
Relume), and for a stack the analysis maps, spectral bands and pixel size the
built face carries (``relume build``'s ``--layers``, ``--band`` and
``--pixel-size``); the size of its images, for the hotspots' check."""

from dataclasses import dataclass
import json
import os
import re

from ..core.bases import BASIS_NAMES
from ..core.errors import InputError
from ..face.manifest import face_bands, map_layers, read_face
from ..fit.analyse import OUTLIER_MAPS
from ..formats import is_fitted, open_input

SOURCES = ("stack", "fitted", "face")
BAND_NAME = re.compile(r"[a-z][a-z0-9]{0,15}")
MAX_PIXEL_MM = 100  # as relume build --pixel-size


@dataclass
class FaceSource:
    """One coin face to put in the site: built from a stack or from a file
    fitted elsewhere, or a built face."""

    coin: str
    side: str
    stack: str = None  # absolute path of a .lp file or a folder with one
    fitted: str = None  # absolute path of a .rti or .ptm file, or a Relight folder
    face: str = None  # absolute path of a built face
    basis: str = None  # None: the default (auto) for a stack
    layers: tuple = ()  # analysis maps the face stores (fit.analyse.OUTLIER_MAPS)
    bands: tuple = ()  # (name, absolute path of its stack) of each spectral band
    pixel_size: float = None  # mm a pixel on the object

    @property
    def name(self):
        return f"{self.coin}-{self.side}"


def face_source(coin, face, folder, problem):
    """The FaceSource of a ``<face>`` element, or None after ``problem(element, message, attribute)``."""
    source = face.find("source")
    given = [k for k in SOURCES if source.get(k)]
    if len(given) != 1:
        problem(source, "a source names exactly one of stack=, fitted= or face=")
        return None
    kind = given[0]
    path = os.path.normpath(os.path.join(folder, source.get(kind)))
    basis = source.get("basis")
    if basis is not None and kind != "stack":
        problem(source, f"basis= is for stacks: a {kind} source keeps the basis it was fitted with", "basis")
        return None
    if basis is not None and basis not in BASIS_NAMES:
        problem(source, f"unknown basis {basis!r} (known: {', '.join(BASIS_NAMES)})", "basis")
        return None
    if kind != "face" and not (os.path.isfile(path) or os.path.isdir(path)):
        problem(source, f"{kind}={source.get(kind)!r}: no such file or folder", kind)
        return None
    if kind == "fitted" and not is_fitted(path):
        problem(source, f"fitted={source.get(kind)!r}: not a .rti or .ptm file or a Relight folder", kind)
        return None
    if kind == "face" and not os.path.isfile(os.path.join(path, "info.json")):
        problem(source, f"face={source.get(kind)!r}: not a built face (no info.json)", kind)
        return None
    extras = _extras(source, kind, folder, problem)
    if extras is None:
        return None
    return FaceSource(coin.get("id"), face.get("side"), basis=basis, **{kind: path}, **extras)


def _extras(source, kind, folder, problem):
    """{layers, bands, pixel_size} of a source, or None after a problem."""
    bands = source.findall("band")
    if kind != "stack" and (source.get("layers") or bands):
        what = "a built face keeps its own" if kind == "face" else "a fitted file holds coefficients only"
        problem(bands[0] if bands and not source.get("layers") else source,
                f"layers= and <band> need the photographs (a stack): {what}", None if bands else "layers")
        return None
    layers = tuple(n.strip() for n in (source.get("layers") or "").split(",") if n.strip())
    unknown = [n for n in layers if n not in OUTLIER_MAPS]
    if unknown or len(set(layers)) < len(layers):
        problem(source, f"layers= takes distinct names of {', '.join(OUTLIER_MAPS)}, not {source.get('layers')!r}",
                "layers")
        return None
    pixel_size = _pixel_size(source, kind, problem)
    if pixel_size is False:
        return None
    named = []
    for band in bands:
        name, stack = band.get("name"), band.get("stack")
        path = os.path.normpath(os.path.join(folder, stack))
        if not BAND_NAME.fullmatch(name) or name in dict(named):
            problem(band, f"a band's name is distinct, lower-case letters and digits, not {name!r}", "name")
            return None
        if not (os.path.isfile(path) or os.path.isdir(path)):
            problem(band, f"stack={stack!r}: no such file or folder", "stack")
            return None
        named.append((name, path))
    return {"layers": layers, "bands": tuple(named), "pixel_size": pixel_size}


def _pixel_size(source, kind, problem):
    """mm a pixel from pixel-size= (None where not given), or False after a problem."""
    text = source.get("pixel-size")
    if text is None:
        return None
    if kind == "face":
        problem(source, "pixel-size= is for a face the site builds: a built face keeps its own", "pixel-size")
        return False
    value = float(text)  # the schema has checked that it is a positive decimal
    if value > MAX_PIXEL_MM:
        problem(source, f"pixel-size= is a pixel's size in mm, at most {MAX_PIXEL_MM}, not {text}", "pixel-size")
        return False
    return value


def face_offers(source):
    """(maps, bands): names of the analysis maps and spectral bands the face carries (a built face's
    from its manifest)."""
    if not source.face:
        return list(source.layers), [name for name, _ in source.bands]
    try:
        face = read_face(source.face)
    except InputError:
        return [], []  # face_size says what is wrong with it
    return map_layers(face), face_bands(face)


def face_size(source, face, problem):
    """(width, height) of a face's images, or None (with a problem) if unreadable; a spectral band of
    another size is a problem on its ``<band>``."""
    element = face.find("source")
    try:
        if source.face:
            with open(os.path.join(source.face, "info.json"), encoding="utf-8") as f:
                info = json.load(f)
            return int(info["width"]), int(info["height"])
        found = open_input(source.fitted or source.stack)
        size = found.width, found.height
    except InputError as e:
        problem(element, f"{e}")
        return None
    except (OSError, ValueError, KeyError) as e:
        problem(element, f"cannot read the face ({e})")
        return None
    for band, (name, path) in zip(element.findall("band"), source.bands):
        try:
            other = open_input(path)
        except InputError as e:
            problem(band, f"{e}", "stack")
            continue
        if (other.width, other.height) != size:
            problem(band, f"band {name}'s images are {other.width}x{other.height}, the face's {size[0]}x{size[1]}: "
                          "register them to the visible stack first", "stack")
    return size
