"""The layout of a face's planes: which pyramid images hold which planes, layer
by layer (the relight planes, the normals, the albedo, the analysis maps, each
spectral band's own), and what each layer's manifest entry says of them."""

from ..face.manifest import band_layer
from ..fit.analyse import OD_THRESHOLD
from .quality import layer_tiles


def face_layers(basis, constant=(), maps=(), bands=()):
    """Which pyramid images hold which planes, by layer name; ``constant``:
    relight images left out (their planes are constants); ``maps``: analysis
    maps, each a grey image of its own (its value in all three planes), after
    the normals and the albedo; ``bands``: (name, GreyBasis) of the spectral
    bands, layers ``band:NAME`` after the maps."""
    first = 3 * basis.images
    layers = {"relight": {"images": [f"plane_{j}" for j in range(basis.images)], "planes": slice(0, first),
                          "constant": list(constant)}}
    for k, name in enumerate(("normals", "albedo", *maps)):
        layers[name] = {"images": [f"map_{name}" if k > 1 else name], "planes": slice(first + 3 * k, first + 3 * k + 3),
                        "constant": []}
    start = first + 6 + 3 * len(maps)
    for name, grey in bands:
        parts = [(None, [f"{name}_{j}" for j in range(grey.images)]), ("normals", [f"{name}_normals"]),
                 ("albedo", [f"{name}_albedo"]), *((m, [f"{name}_map_{m}"]) for m in maps)]
        for part, images in parts:
            layers[band_layer(name, part)] = {"images": images, "planes": slice(start, start + 3 * len(images)),
                                              "constant": [], **({"rule": grey} if not part else {})}
            start += 3 * len(images)
    return layers


def plane_count(layers):
    return max(layer["planes"].stop for layer in layers.values())


def stored_images(layers):
    """(layer name, image name, its first plane) of every image the face stores."""
    return [(key, name, 3 * j + layer["planes"].start) for key, layer in layers.items()
            for j, name in enumerate(layer["images"]) if name not in layer["constant"]]


_DEPART = f"depart from the Lambertian value by more than {OD_THRESHOLD} times the albedo"
MAP_ENCODINGS = {
    "lo": "grey: sum over the lights of the squared residual, linear luminance on a 0-1 scale",
    "lo-fit": "grey: sum over the lights of the squared residual against the basis' fit, linear luminance on a 0-1 scale",
    "od": f"grey: how many lights {_DEPART}",
    "od-bright": f"grey: how many lights {_DEPART}, brighter",
    "od-dark": f"grey: how many lights {_DEPART}, darker",
}


def layer_records(layers, scale, bias, source, options):
    """{name: manifest entry} of each layer of ``layers`` (``face_layers``): its images, dequantisation,
    constant images, what its values mean, and its JPEG tiles' quality and chroma."""
    planes = {name: {"images": layer["images"], "scale": scale[layer["planes"]], "bias": bias[layer["planes"]],
                     "constant": layer["constant"]} for name, layer in layers.items()}
    planes["normals"]["encoding"] = "unit normal xyz (x right, y up, z toward the camera)"
    planes["albedo"]["encoding"] = f"rgb reflectance, {source.encoding} like the stack"
    for name in options.layers:
        planes[name]["encoding"] = MAP_ENCODINGS[name]
    for name, band, grey, _ in source.band_stacks:
        planes[band_layer(name)].update(rule=grey, encoding=f"grey band {name}: {grey.name} terms, one plane each, "
                                                         f"fitted to its own {band.count} lights")
        planes[band_layer(name, "normals")]["encoding"] = planes["normals"]["encoding"] + f", from band {name}"
        planes[band_layer(name, "albedo")]["encoding"] = f"grey reflectance of band {name}, {band.encoding} like its stack"
        for m in options.layers:
            planes[band_layer(name, m)]["encoding"] = MAP_ENCODINGS[m] + f", of band {name}"
    if options.format == "jpg":
        for name, layer in planes.items():
            quality, full = layer_tiles(name, options.jpeg_quality, options.jpeg_chroma)
            layer["tiles"] = {"quality": quality, "chroma": "4:4:4" if full else "4:2:0"}
    return planes
