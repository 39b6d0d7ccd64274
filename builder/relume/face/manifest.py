"""The face manifest, ``info.json``: writing ours and reading ours or Relight's.

The top level follows the Relight/OpenLIME convention (``type``,
``colorspace``, ``nplanes``, ``lights``, ``materials[{scale, bias}]``,
``width``, ``height``, ``format``), where a coefficient is
``(byte / 255 - bias) * scale``. Everything Relume needs beside that lives
under ``relume``, where a value is ``byte / 255 * scale + bias``. ``read_face``
turns either kind of face into one ``Face`` in Relume's convention.
"""

from contextlib import contextmanager
from dataclasses import dataclass, replace, field
import json
import math
import os

import numpy as np

from .. import __version__
from ..core.bases import GreyBasis, TableBasis, get_basis
from ..core.errors import InputError
from .deepzoom import DeepZoomTiles, read_dzi, tile_path
from .relighttable import openlime_table, relight_planes, table_basis
from .tarzoom import TarzoomTiles, is_tarzoom

DEQUANTISE = "value = byte / 255 * scale + bias"
# OpenLIME's viewer clamps HSH zenith at pi/2 - 0.15; a face it wrote is shown
# with that clamp here too, so that both viewers agree on it.
OPENLIME_THETA_MAX = math.pi / 2 - 0.15
MANIFEST = "info.json"


@dataclass
class Layer:
    """A named set of RGB tile pyramids, the dequantisation of their planes,
    and the rule that turns them into values.

    images: pyramid names (``plane_0`` ...), three planes each.
    scale, bias: (3 * len(images),) float64, value = byte / 255 * scale + bias.
    constant: images not stored: their planes are constants (scale 0).
    basis: the weight rule of a relightable layer (its planes are weighted
        by the light, ``render.shade``), or None for a layer whose values
        are its planes (normals, albedo).
    """

    name: str
    images: list
    scale: np.ndarray
    bias: np.ndarray
    constant: list = field(default_factory=list)
    basis: object = None


@dataclass
class Level:
    """One stored level: its Deep Zoom number, size, and which tiles exist."""

    number: int
    width: int
    height: int
    present: np.ndarray  # (rows, cols) bool


@dataclass
class Face:
    path: str
    width: int
    height: int
    basis: object
    theta_max: float
    tile_size: int
    overlap: int
    format: str
    levels: list  # coarse first
    layers: dict
    info: dict
    tiles: object = None  # how its tiles are read: deepzoom.DeepZoomTiles or tarzoom.TarzoomTiles

    def __post_init__(self):
        if self.tiles is None:
            self.tiles = DeepZoomTiles(self.path, self.format)

    def level(self, number=None):
        """The Level numbered ``number`` (default: full resolution)."""
        if number is None:
            return self.levels[-1]
        for level in self.levels:
            if level.number == number:
                return level
        numbers = ", ".join(str(l.number) for l in self.levels)
        raise InputError(self.path, f"face has no level {number} (levels: {numbers})")


BAND_PREFIX = "band:"


def band_layer(band, part=None):
    """The name of spectral band ``band``'s relightable layer (``band:NAME``), or of its ``part`` (its
    normals, albedo or a map: ``band:NAME:PART``): the one spelling of them (web/viewer/modes.js
    restates it; tests/vectors/constants.json holds the two equal)."""
    return f"{BAND_PREFIX}{band}:{part}" if part else f"{BAND_PREFIX}{band}"


def band_part(name):
    """(band, part) that a layer's name ``band_layer`` spelled holds (part None for the band's
    relightable layer), or None for a layer of visible light."""
    if not name.startswith(BAND_PREFIX):
        return None
    band, _, part = name[len(BAND_PREFIX):].partition(":")
    return band, part or None


def face_bands(face):
    """Names of the face's spectral bands (``relume build --band``)."""
    return [split[0] for split in map(band_part, face.layers) if split and split[1] is None]


def band_view(face, band):
    """The face as a viewer of its spectral band ``band`` sees it: that band's layers in the places of the
    relight layer, the normals, the albedo and the maps; InputError naming the face's bands if it has no
    such band."""
    layer = face.layers.get(band_layer(band))
    if layer is None:
        have = face_bands(face)
        raise InputError(face.path, f"has no band {band!r} ({'bands: ' + ', '.join(have) if have else 'no bands'})")
    own = {name.split(":")[-1]: v for name, v in face.layers.items() if name.startswith(band_layer(band) + ":")}
    return replace(face, basis=layer.basis, layers={**face.layers, **own, "relight": layer})


def map_layers(face):
    """Names of the face's analysis maps (``relume build --layers``): its plain layers but the normals
    and the albedo, a band's own (``band:NAME:od``) among them."""
    derived = ("normals", "albedo")
    return [name for name, layer in face.layers.items()
            if layer.basis is None and name.split(":")[-1] not in derived and not name.startswith(BAND_PREFIX)]


def map_view(face, name):
    """The face as the ``map`` mode sees it: the layer ``name`` as its ``map`` layer, its stored fraction of
    the map's range as the value (the mode's scale ends are fractions); InputError naming the face's maps
    for a layer that is none."""
    layer = face.layers.get(name)
    if layer is None or layer.basis is not None:
        have = map_layers(face)
        raise InputError(face.path, f"has no map {name!r} ({'maps: ' + ', '.join(have) if have else 'no maps: relume build --layers lo,od'})")
    raw = replace(layer, name="map", scale=np.ones_like(layer.scale), bias=np.zeros_like(layer.bias))
    return replace(face, layers={**face.layers, "map": raw})


def openlime_material(scale, bias):
    """Relume scale/bias to Relight's: (byte/255 - b) * s == byte/255 * S + B."""
    scale = np.asarray(scale, np.float64)
    safe = np.where(scale > 0, scale, 1.0)
    return {"scale": [float(s) for s in safe], "bias": [float(-b / s) for b, s in zip(bias, safe)]}


def encode_tiles(present):
    return ["".join("1" if t else "0" for t in row) for row in present]


def decode_tiles(rows):
    return np.array([[ch == "1" for ch in row] for row in rows], bool).reshape(len(rows), -1)


def face_manifest(basis, width, height, lights, theta_max, layers, levels, tiles, measured):
    """The info.json of a Relume face, as a dict.

    layers: {name: {images, scale, bias (per plane), constant (images not
        stored), encoding (words, optional), tiles ({quality, chroma} of
        JPEG tiles, optional)}}; the relight layer's rule is ``basis``.
    levels: [{level, width, height, present: (rows, cols) bool}], coarse first.
    tiles: {format, size, overlap, quality, chroma (JPEG only, else None)}.
    measured: what the build recorded (mask, basis_choice, fit, quantisation, stack).
    """
    relight = layers["relight"]
    nplanes = 3 * basis.images
    out_layers = {}
    for name, layer in layers.items():
        spec = {"images": list(layer["images"]), "scale": [float(v) for v in layer["scale"]],
                "bias": [float(v) for v in layer["bias"]]}
        for key in ("encoding", "tiles"):
            if layer.get(key):
                spec[key] = layer[key]
        if name == "relight":
            spec["rule"] = rule_spec(basis)
        elif layer.get("rule") is not None:  # a spectral band's own
            spec["rule"] = rule_spec(layer["rule"])
        if layer.get("constant"):
            spec["constant"] = list(layer["constant"])
        out_layers[name] = spec
    return {
        "width": width, "height": height, "format": tiles["format"],
        "type": basis.family, "colorspace": basis.colorspace, "nplanes": nplanes,
        "lights": [round(float(v), 6) for v in np.asarray(lights).ravel()],
        **openlime_table(basis, openlime_material(relight["scale"], relight["bias"])),
        "relume": {
            "version": 1, "builder": f"relume {__version__}",
            "basis": basis.name, "terms": basis.terms, "storage": list(basis.storage),
            "theta_max": theta_max, "dequantise": DEQUANTISE,
            "tile_size": tiles["size"], "overlap": tiles["overlap"], "layout": "deepzoom, level 0 is 1x1 px",
            "tile_quality": tiles["quality"],
            **({"tile_chroma": tiles["chroma"]} if tiles.get("chroma") else {}),
            "levels": [{"level": l["level"], "width": l["width"], "height": l["height"],
                        "tiles": encode_tiles(l["present"])} for l in levels],
            "layers": out_layers,
            **measured,
        },
    }


def rule_spec(basis):
    """A layer's weight rule as the manifest holds it: a polynomial basis by
    name, a data-driven one (``TableBasis``) in full."""
    if isinstance(basis, GreyBasis):
        return {"name": basis.name, "colorspace": "grey", "storage": list(basis.storage)}
    if not isinstance(basis, TableBasis):
        return basis.name
    spec = {"name": basis.name, "colorspace": basis.colorspace, "table": np.round(basis.table, 7).tolist()}
    if basis.name == "rbf":
        spec.update(sigma=basis.sigma, lights=np.round(basis.lights, 6).tolist())
    else:
        spec["resolution"] = basis.resolution
    return spec


def rule_basis(spec):
    """The basis of a manifest's rule (``rule_spec``'s inverse)."""
    if isinstance(spec, str):
        return get_basis(spec)
    if spec.get("colorspace") == "grey":
        return GreyBasis(get_basis(spec["name"]))
    table = np.array(spec["table"], np.float64)
    if table.ndim != 3 or table.shape[2] != 3:
        raise ValueError(f"rule table has shape {table.shape}, expected (nodes, planes + 1, 3)")
    if spec["name"] == "rbf":
        lights = np.array(spec["lights"], np.float64).reshape(-1, 3)
        if len(lights) != len(table):
            raise ValueError(f"rule has {len(lights)} lights for {len(table)} table rows")
        return TableBasis("rbf", table, lights=lights, sigma=float(spec["sigma"]))
    if spec["name"] == "bln":
        resolution = int(spec["resolution"])
        if resolution < 2 or len(table) != resolution**2:
            raise ValueError(f"rule has {len(table)} table rows for a {resolution}x{resolution} grid")
        return TableBasis("bln", table, resolution=resolution)
    raise ValueError(f"unknown rule {spec['name']!r}")


def write_manifest(folder, info):
    """``info.json``, compact: every viewer fetches it, and a data-driven basis' weight table printed one
    number a line was half of it whitespace (160 KB against 77 KB for an 18-component rbf face);
    ``relume info`` shows it readably."""
    with open(os.path.join(folder, MANIFEST), "w", encoding="utf-8") as f:
        json.dump(info, f, separators=(",", ":"))
        f.write("\n")


def read_face(path):
    """Open a face folder (or its info.json): Relume's or Relight/OpenLIME's."""
    folder, manifest, info = read_manifest(path)
    with manifest_fields(manifest):
        return _relume_face(folder, info) if "relume" in info else _openlime_face(folder, info)


def read_manifest(path):
    """(folder, manifest path, parsed info.json) of a face folder or its info.json."""
    folder = os.path.dirname(path) if os.path.basename(path) == MANIFEST else path
    manifest = os.path.join(folder, MANIFEST)
    if not os.path.isfile(manifest):
        raise InputError(path, "not a face: no info.json")
    try:
        with open(manifest, encoding="utf-8") as f:
            return folder, manifest, json.load(f)
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(manifest, f"cannot read manifest ({e})")
    except json.JSONDecodeError as e:
        raise InputError(manifest, f"malformed JSON: {e.msg}", e.lineno)


@contextmanager
def manifest_fields(manifest):
    """Turn a missing or mistyped field of ``manifest`` into one InputError."""
    try:
        yield
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(manifest, f"manifest is missing or has a wrong field ({e})")


def _relume_face(folder, info):
    r = info["relume"]
    layers = {
        name: Layer(name, list(spec["images"]), np.array(spec["scale"], np.float64), np.array(spec["bias"], np.float64),
                    list(spec.get("constant", [])), rule_basis(spec["rule"]) if "rule" in spec else None)
        for name, spec in r["layers"].items()
    }
    levels = [Level(l["level"], l["width"], l["height"], decode_tiles(l["tiles"])) for l in r["levels"]]
    basis = layers["relight"].basis if isinstance(layers["relight"].basis, TableBasis) else get_basis(r["basis"])
    return Face(folder, info["width"], info["height"], basis, r["theta_max"], r["tile_size"],
                r["overlap"], info["format"], levels, layers, info)


def _openlime_face(folder, info):
    basis, layer = openlime_layer(info)
    if is_tarzoom(folder):
        return _tarzoom_face(folder, info, basis, layer)
    dzi = read_dzi(os.path.join(folder, layer.images[0] + ".dzi"))
    fmt = info.get("format", dzi["format"])
    levels = _levels_on_disk(folder, layer.images[0], info["width"], info["height"], dzi["size"], fmt)
    return Face(folder, info["width"], info["height"], basis, OPENLIME_THETA_MAX, dzi["size"], dzi["overlap"],
                fmt, levels, {"relight": layer}, info)


def _tarzoom_face(folder, info, basis, layer):
    """A Relight/OpenLIME face whose tiles are in the tarzoom layout (``tarzoom``)."""
    tiles = TarzoomTiles(folder, layer.images)
    if (tiles.width, tiles.height) != (info["width"], info["height"]):
        raise InputError(tiles.indexes[0]["path"], f"tarzoom index is {tiles.width}x{tiles.height}, "
                                                   f"but info.json says {info['width']}x{info['height']}")
    levels = [Level(n, w, h, tiles.present(n)) for n, (w, h) in enumerate(tiles.levels)]
    return Face(folder, info["width"], info["height"], basis, OPENLIME_THETA_MAX, tiles.tile_size, tiles.overlap,
                tiles.format, levels, {"relight": layer}, info, tiles)


def face_lights(info):
    """(N, 3) unit capture lights a manifest records (``lights``), or None
    when it records none or ones that are not unit vectors above the object."""
    try:
        values = np.asarray(info.get("lights") or [], np.float64)
    except (TypeError, ValueError):
        return None
    if values.size == 0 or values.size % 3:
        return None
    lights = values.reshape(-1, 3)
    norms = np.linalg.norm(lights, axis=1)
    return lights / norms[:, None] if np.all(norms > 0) and np.all(lights[:, 2] > 0) else None


def openlime_layer(info):
    """(Basis, relight Layer in Relume's dequantisation) of a Relight/OpenLIME manifest."""
    basis = _openlime_basis(info)
    nplanes = relight_planes(info)
    # a data-driven basis weighs its planes one by one; the last image's spare channels hold nothing
    stored = basis.terms if isinstance(basis, TableBasis) else 3 * basis.images
    if nplanes != stored:
        raise ValueError(f"nplanes {nplanes} does not fit {basis.name} ({stored} planes)")
    material = info["materials"][0]
    s = np.array(material["scale"], np.float64)[:nplanes]
    b = np.array(material["bias"], np.float64)[:nplanes]
    if len(s) != nplanes or len(b) != nplanes:
        raise ValueError(f"materials hold {len(s)} scales and {len(b)} biases for {nplanes} planes")
    spare = 3 * basis.images - nplanes
    s, b = np.concatenate([s, np.zeros(spare)]), np.concatenate([b, np.zeros(spare)])
    images = [f"plane_{j}" for j in range(basis.images)]
    return basis, Layer("relight", images, s, -b * s, basis=basis)


def _openlime_basis(info):
    kind, colorspace = info.get("type"), info.get("colorspace", "rgb")
    prefix = "y" if colorspace == "ycc" else ""
    if kind == "hsh" and colorspace in ("rgb", "ycc"):
        return get_basis(f"{prefix}hsh{math.isqrt(int(info['nplanes']) // 3)}")
    if kind == "ptm" and colorspace in ("rgb", "lrgb", "ycc"):
        return get_basis("lptm" if colorspace == "lrgb" else f"{prefix}ptm")
    if kind in ("rbf", "bilinear") and colorspace in ("mrgb", "mycc"):
        return table_basis(info)
    raise ValueError(f"type {kind!r} with colorspace {colorspace!r} is not supported yet")


def openlime_levels(width, height, tile_size):
    """[(width, height)] of a Relight/OpenLIME pyramid's levels, coarse first:
    they start at the level that fits one tile (not at 1x1 px) and halve,
    rounding up, from full size. web/viewer/face.js uses the same rule."""
    finest = max(0, math.ceil(math.log2(max(width, height) / tile_size)))
    return [[math.ceil(width / 2 ** (finest - n)), math.ceil(height / 2 ** (finest - n))] for n in range(finest + 1)]


def _levels_on_disk(folder, image, width, height, size, fmt):
    """Levels of a Relight/OpenLIME pyramid, which tiles of each its folders hold."""
    base = os.path.join(folder, image + "_files")
    if not os.path.isdir(base):
        raise InputError(base, "pyramid has no levels")
    levels = []
    for n, (w, h) in enumerate(openlime_levels(width, height, size)):
        cols, rows = math.ceil(w / size), math.ceil(h / size)
        present = np.array([[os.path.exists(tile_path(folder, image, n, c, r, fmt)) for c in range(cols)]
                            for r in range(rows)], bool)
        levels.append(Level(n, w, h, present))
    return levels
