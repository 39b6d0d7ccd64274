"""Relight's untiled layout: one image per three coefficient planes
(``plane_0.jpg`` ...) beside an ``info.json``, read as Coefficients."""

import os

import numpy as np

from ..core.errors import InputError
from ..core.imageio import read_image
from ..face.coefficients import Coefficients
from ..face.manifest import MANIFEST, OPENLIME_THETA_MAX, face_lights, manifest_fields, openlime_layer, read_manifest
from .facefolder import is_tiled_folder

NAME = "a folder of Relight plane images"
FITTED, TILED = True, False  # coefficients, at one resolution


def claims(path):
    folder = os.path.dirname(path) if os.path.basename(path) == MANIFEST else path
    if not os.path.isfile(os.path.join(folder, MANIFEST)) or is_tiled_folder(folder):
        return False
    return "relume" not in read_manifest(folder)[2]


def read(path):
    """The Coefficients of a folder of plane images (or its info.json)."""
    folder, manifest, info = read_manifest(path)
    with manifest_fields(manifest):
        basis, layer = openlime_layer(info)
        width, height = int(info["width"]), int(info["height"])
        fmt = info.get("format", "jpg")
    planes = []
    for name in layer.images:
        image = os.path.join(folder, f"{name}.{fmt}")
        if not os.path.isfile(image):
            raise InputError(manifest, f"names {len(layer.images)} plane images, but {name}.{fmt} is missing")
        pixels = read_image(image)
        if pixels.shape[:2] != (height, width) or pixels.shape[2] < 3:
            raise InputError(image, f"plane image is {pixels.shape[1]}x{pixels.shape[0]}x{pixels.shape[2]}, "
                                    f"expected {width}x{height} RGB")
        planes.append(np.rint(pixels[..., :3] * 255).astype(np.uint8))
    data = np.concatenate(planes, axis=-1)
    return Coefficients(folder, "Relight face (plane images)", basis, width, height, lambda y0, y1: data[y0:y1],
                        layer.scale, layer.bias, OPENLIME_THETA_MAX, lights=face_lights(info),
                        pixel_size=info.get("pixelSizeInMM"))
