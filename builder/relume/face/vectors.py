"""The committed test vectors: what the Python reference computes and the
JS tests and shader parity tests check the viewer against.

``python -m relume.face.vectors tests/vectors`` writes bases.json (light ->
weights per basis), uniforms.json (light -> relight uniforms) and
constants.json (the facts both sides state: clamps, storage orders, modes,
the OpenLIME level rule); tests/test_bases.py fails when a committed file is stale.
"""

import json
import os
import sys

from ..core.bases import BASES, THETA_MAX, reference_vectors
from .manifest import OPENLIME_THETA_MAX, openlime_levels
from .modes import MODES
from .render import reference_uniforms

# Sizes whose OpenLIME pyramids the JS level rule must reproduce: square,
# wide, tall, smaller than a tile, an exact power of two, the shared sample's.
LEVEL_CASES = [(1024, 1024, 256), (1500, 700, 256), (300, 2100, 254), (200, 120, 256), (2048, 1024, 512),
               (1, 1, 256), (3000, 2000, 256)]


def constants():
    """The constants the viewer restates, for tests/js/constants.test.mjs."""
    return {
        "theta_max": THETA_MAX,
        "openlime_theta_max": OPENLIME_THETA_MAX,
        "storage": {name: list(b.storage) for name, b in BASES.items()},
        "modes": {name: {"layers": list(m.layers), "shader": m.shader, "params": m.params}
                  for name, m in MODES.items()},
        "openlime_levels": [{"width": w, "height": h, "tile_size": t, "levels": openlime_levels(w, h, t)}
                            for w, h, t in LEVEL_CASES],
    }


def vectors():
    """{file name: content} of every committed vector file."""
    return {"bases.json": reference_vectors(), "uniforms.json": reference_uniforms(), "constants.json": constants()}


def write(folder):
    for name, content in vectors().items():
        with open(os.path.join(folder, name), "w") as f:
            json.dump(content, f, indent=None if name == "uniforms.json" else 1)
            f.write("\n")


if __name__ == "__main__":
    write(sys.argv[1])
