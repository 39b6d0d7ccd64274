"""The committed test vectors: what the Python reference computes and the
JS tests and shader parity tests check the viewer against.

``python -m relume.face.vectors tests/vectors`` writes bases.json (light ->
weights per basis), uniforms.json (light -> relight uniforms), tables.json
(light -> node weights, constant colour and uniforms of made-up data-driven
rules, rbf and bln, as their manifests hold them), relight.json (made-up
Relight-style manifests of data-driven faces, rbf and bilinear, mrgb and mycc,
with the RGB table relighttable.py reads from them and the uniforms it gives)
and constants.json (the
facts both sides state: clamps, storage orders, modes, the OpenLIME level
rule); tests/test_bases.py fails when a committed file is stale.
"""

import json
import os
import sys

import numpy as np

from ..core.bases import BASES, THETA_MAX, YCC_BASES, TableBasis, reference_vectors, vector_lights
from .atnormal import grid_size, uniform_table
from .composite import PICKS
from .false_colour import STOPS
from .manifest import (Face, Layer, OPENLIME_THETA_MAX, band_layer, band_view, openlime_layer, openlime_levels, rule_basis,
                       rule_spec)
from .modes import MODES
from .neighbourhood import detail_lights
from .render import made_up_layer, reference_uniforms
from .uniforms import shader_uniforms

# Sizes whose OpenLIME pyramids the JS level rule must reproduce: square,
# wide, tall, smaller than a tile, an exact power of two, the shared sample's.
LEVEL_CASES = [(1024, 1024, 256), (1500, 700, 256), (300, 2100, 254), (200, 120, 256), (2048, 1024, 512),
               (1, 1, 256), (3000, 2000, 256)]


def constants():
    """The constants the viewer restates, for tests/js/constants.test.mjs."""
    return {
        "theta_max": THETA_MAX,
        "openlime_theta_max": OPENLIME_THETA_MAX,
        "false_colour": STOPS.tolist(),
        "composite_picks": PICKS,
        "storage": {name: list(b.storage) for name, b in {**BASES, **YCC_BASES}.items()},
        "modes": {name: {"layers": list(m.layers), "shader": m.shader, "params": m.params,
                         **({"ranges": {k: list(v) for k, v in m.ranges.items()}} if m.ranges else {}),
                         **({"atNormal": True} if m.at_normal else {}),
                         **({"field": m.field[0]} if m.field else {})}
                  for name, m in MODES.items()},
        "mode_uniforms": [{"mode": name, "family": family, "params": params, "uniforms": list(m.uniforms(params, family))}
                          for name, m in MODES.items() for family in ("hsh", "ptm", "rbf", "bilinear")
                          for params in (m.params, {k: 2 * v + 1 for k, v in m.params.items()})],
        "detail_lights": [{"light": list(light), "follow": follow, "lights": detail_lights(light, follow).round(12).tolist()}
                          for light in vector_lights()[:4].round(12) for follow in (0.0, 0.4, 1.0)],
        "openlime_levels": [{"width": w, "height": h, "tile_size": t, "levels": openlime_levels(w, h, t)}
                            for w, h, t in LEVEL_CASES],
        "band_layers": band_layers(),
    }


def band_layers(band="ir", maps=("od", "lo")):
    """The layers of a face with a spectral band and maps, named as the builder names them
    (``manifest.band_layer``), and, mode by mode, the stored layer each of the mode's layers is in that
    band's view (``manifest.band_view``; the map mode's map the first of ``maps``)."""
    own = [band_layer(band), *(band_layer(band, part) for part in ("normals", "albedo", *maps))]
    written = ["relight", "normals", "albedo", *maps, *own]
    layers = {name: Layer(name, [], np.zeros(0), np.zeros(0)) for name in written}
    view = band_view(Face("", 1, 1, BASES["hsh3"], THETA_MAX, 256, 1, "jpg", [], layers, {}), band).layers
    stored = {id(layer): name for name, layer in layers.items()}
    return {"band": band, "map": maps[0], "written": written,
            "modes": {name: [stored[id(view[maps[0] if layer == "map" else layer])] for layer in m.layers]
                      for name, m in MODES.items()}}


def small_dome():
    """(7, 3) unit lights: the zenith and a ring of six, for the made-up rules."""
    ring = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    dome = np.concatenate([[[0, 0, 1]], np.stack([0.55 * np.cos(ring), 0.55 * np.sin(ring), np.full(6, 0.835)], 1)])
    return dome / np.linalg.norm(dome, axis=1, keepdims=True)


def made_up_tables():
    """{case: TableBasis} of small deterministic data-driven rules, read back
    from their manifest form (so that both sides start from the same rounded
    numbers): rbf over a 7-light dome with 4 planes (padded to 2 images),
    smooth and narrow (the narrow one underflows at low lights unless the
    distances are shifted), and bln on a 4 x 4 grid with 5 planes."""
    rng = np.random.default_rng(7)
    dome = small_dome()

    def table(nodes, planes):
        return np.concatenate([rng.uniform(0, 1, (nodes, 1, 3)), rng.uniform(-1, 1, (nodes, planes, 3))], axis=1)

    rbf = table(7, 4)
    made = {"rbf": TableBasis("rbf", rbf, lights=dome, sigma=0.4),
            "rbf-narrow": TableBasis("rbf", rbf, lights=dome, sigma=0.03),
            "bln": TableBasis("bln", table(16, 5), resolution=4)}
    return {name: rule_basis(json.loads(json.dumps(rule_spec(b)))) for name, b in made.items()}


def table_lights():
    """The test lights and three on the rim: two on the octahedral map's edges, one at its corner."""
    rim = np.array([(1, 1, 0), (-1, 0, 0), (0, -1, 0)], np.float64)
    lights = np.concatenate([vector_lights(), rim / np.linalg.norm(rim, axis=1, keepdims=True)])
    return lights.round(12)


def reference_tables():
    """Lights -> node weights, constant colour and relight uniforms of every
    ``made_up_tables`` rule on a made-up layer, for the JS tests."""
    lights = table_lights()
    out = {"lights": lights.tolist(), "cases": {}}
    for name, basis in made_up_tables().items():
        scale, bias = made_up_layer(basis)
        uniforms = [shader_uniforms(basis, scale, bias, light, THETA_MAX) for light in lights]
        out["cases"][name] = {
            "rule": rule_spec(basis), "scale": scale.round(12).tolist(), "bias": bias.round(12).tolist(),
            "node_weights": basis.node_weights(lights).round(12).tolist(),
            "constant": basis.plane_offsets(lights).round(12).tolist(),
            "matrices": [m.ravel().astype(float).round(6).tolist() for m, _ in uniforms],
            "offsets": [b.astype(float).round(6).tolist() for _, b in uniforms],
        }
    return out


def made_up_relight():
    """{case: manifest} of small Relight-style data-driven faces (top-level
    fields only, basis bytes as Relight writes them): rbf over a 7-light dome
    in mrgb (4 planes, padded to 2 images) and in mycc, bilinear on a 3 x 3 grid
    in mycc with yccplanes [2, 2, 3], whose third image is past the split
    (luminance only) and whose last plane pads it."""
    rng = np.random.default_rng(11)
    dome = small_dome().round(6)

    def face(kind, colorspace, planes, nodes, **fields):
        material = {"range": rng.uniform(100, 800, planes).round(3).tolist(),
                    "scale": rng.uniform(1, 7, planes).round(5).tolist(),
                    "bias": rng.uniform(0.1, 0.6, planes).round(6).tolist()}
        return {"width": 300, "height": 200, "format": "jpg", "type": kind, "colorspace": colorspace,
                **fields, "materials": [material],
                "basis": rng.integers(0, 256, (planes + 1) * nodes * 3).tolist()}

    return {"rbf-mrgb": face("rbf", "mrgb", 4, 7, nplanes=4, sigma=0.4, lights=dome.ravel().tolist()),
            "rbf-mycc": face("rbf", "mycc", 6, 7, yccplanes=[4, 1, 1], sigma=0.3, lights=dome.ravel().tolist()),
            "bilinear-mycc": face("bilinear", "mycc", 7, 9, yccplanes=[2, 2, 3], resolution=3)}


def reference_relight():
    """Lights -> relight uniforms of every ``made_up_relight`` face, with the
    RGB table relighttable.py reads and the layer manifest.py makes of it."""
    lights = table_lights()
    out = {"lights": lights.tolist(), "cases": {}}
    for name, info in made_up_relight().items():
        basis, layer = openlime_layer(info)
        uniforms = [shader_uniforms(basis, layer.scale, layer.bias, light, THETA_MAX) for light in lights]
        out["cases"][name] = {
            "info": info, "table": basis.table.round(12).tolist(),
            "scale": layer.scale.round(12).tolist(), "bias": layer.bias.round(12).tolist(),
            "matrices": [m.ravel().astype(float).round(6).tolist() for m, _ in uniforms],
            "offsets": [b.astype(float).round(6).tolist() for _, b in uniforms],
        }
    return out


AT_NORMAL_NODES = 61  # table rows kept per case: every k-th node, the corners included


def reference_at_normal():
    """Rows of the at-normal table (``atnormal.uniform_table``) of every basis
    and made-up rule on a made-up layer, every few nodes, for the JS tests."""
    out = {"theta_max": THETA_MAX, "cases": {}}
    made = {**{name: (b, None) for name, b in {**BASES, **YCC_BASES}.items()},
            **{name: (b, rule_spec(b)) for name, b in made_up_tables().items()}}
    for name, (basis, rule) in made.items():
        scale, bias = made_up_layer(basis)
        table = uniform_table(basis, scale, bias, THETA_MAX)
        nodes = sorted({*range(0, len(table), AT_NORMAL_NODES), len(table) - 1})
        out["cases"][name] = {
            "storage": list(basis.storage), "colorspace": basis.colorspace, "rule": rule,
            "scale": scale.round(12).tolist(), "bias": bias.round(12).tolist(), "grid": grid_size(basis),
            "nodes": nodes, "rows": table[nodes].astype(float).round(6).tolist(),
        }
    return out


def vectors():
    """{file name: content} of every committed vector file."""
    return {"bases.json": reference_vectors(), "uniforms.json": reference_uniforms(), "tables.json": reference_tables(),
            "relight.json": reference_relight(), "atnormal.json": reference_at_normal(), "constants.json": constants()}


def write(folder):
    for name, content in vectors().items():
        with open(os.path.join(folder, name), "w") as f:
            json.dump(content, f, indent=None if name in ("uniforms.json", "tables.json", "relight.json", "atnormal.json") else 1)
            f.write("\n")


if __name__ == "__main__":
    write(sys.argv[1])
