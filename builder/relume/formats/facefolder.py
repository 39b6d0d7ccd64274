"""A face folder, Relume's or Relight/OpenLIME's (tiles in the Deep Zoom
layout, or in Relight's tarzoom), read back as its full-resolution
Coefficients (to export, or to build again)."""

import os

from ..face.coefficients import Coefficients
from ..face.manifest import MANIFEST, face_lights, read_face
from ..face.render import read_level
from ..face.tarzoom import is_tarzoom

NAME = "a face folder (Relume's, or Relight/OpenLIME's in the Deep Zoom or tarzoom layout)"
FITTED, TILED = True, True  # coefficients, with levels and tiles to render from


def claims(path):
    folder = os.path.dirname(path) if os.path.basename(path) == MANIFEST else path
    return os.path.isfile(os.path.join(folder, MANIFEST)) and is_tiled_folder(folder)


def is_tiled_folder(folder):
    """Whether a folder holds a tile pyramid, Deep Zoom or tarzoom."""
    return os.path.isfile(os.path.join(folder, "plane_0.dzi")) or is_tarzoom(folder)


def read(path):
    """The Coefficients of a face folder (or its info.json)."""
    face = read_face(path)
    data, covered = read_level(face, "relight")
    layer = face.layers["relight"]
    kind = "Relume face" if "relume" in face.info else "Relight/OpenLIME face"
    return Coefficients(face.path, kind, face.basis, face.width, face.height, lambda y0, y1: data[y0:y1],
                        layer.scale, layer.bias, face.theta_max, covered=None if covered.all() else covered,
                        lights=face_lights(face.info), pixel_size=face.info.get("pixelSizeInMM"))
