"""A face folder's full-resolution coefficient planes: Relume's faces,
Relight/OpenLIME's in the Deep Zoom layout, and Relight's one image per
three planes (``plane_0.jpg`` ...) beside its ``info.json``."""

import os

import numpy as np

from .coefficients import FILE_SUFFIXES, Coefficients
from .errors import InputError
from .manifest import OPENLIME_THETA_MAX, manifest_fields, openlime_layer, read_face, read_manifest
from .render import read_level
from .stack import read_image


def read_face_coefficients(path):
    """The Coefficients of a face folder (or its info.json)."""
    folder, manifest, info = read_manifest(path)
    with manifest_fields(manifest):
        lights = _lights(info)
        if _plane_images(folder, info):
            return _relight_images(folder, manifest, info, lights)
    face = read_face(folder)
    data, covered = read_level(face, "relight")
    layer = face.layers["relight"]
    kind = "Relume face" if "relume" in info else "Relight/OpenLIME face"
    return Coefficients(folder, kind, face.basis, face.width, face.height, lambda y0, y1: data[y0:y1],
                        layer.scale, layer.bias, face.theta_max, covered=None if covered.all() else covered,
                        lights=lights)


def is_untiled(path):
    """Whether ``path`` is fitted input with no levels or tiles to render
    from: a .rti or .ptm file, or a folder of whole plane images (Relight's layout)."""
    if path.lower().endswith(FILE_SUFFIXES):
        return True
    if not os.path.isfile(os.path.join(path, "info.json")):
        return False
    return _plane_images(*read_manifest(path)[::2])


def _plane_images(folder, info):
    return "relume" not in info and not os.path.exists(os.path.join(folder, "plane_0.dzi"))


def _relight_images(folder, manifest, info, lights):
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
                        layer.scale, layer.bias, OPENLIME_THETA_MAX, lights=lights)


def _lights(info):
    values = np.asarray(info.get("lights") or [], np.float64)
    if values.size == 0 or values.size % 3:
        return None
    lights = values.reshape(-1, 3)
    norms = np.linalg.norm(lights, axis=1)
    return lights / norms[:, None] if np.all(norms > 0) and np.all(lights[:, 2] > 0) else None
