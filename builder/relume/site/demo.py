"""``relume demo``: the example collection in kiosk-content/demo, with its
coins rendered by ``relume synth``, built into a site (and served by the CLI).

The stacks are made once and kept in the demo folder; a second run reuses them
and, through ``relume site``, the faces built from them.
"""

import os
import shutil

from ..core.paths import DEMO
from ..synth.stack import SynthOptions, synth
from .site import build_site

# Each face of the demo: its legend and the seed of its relief.
STACKS = {
    "aurelia-obverse": ("RELVME - AVRELIA - AVG", 11), "aurelia-reverse": ("CONCORDIA - RELVME", 12),
    "moneta-obverse": ("RELVME - MONETA - SC", 21), "moneta-reverse": ("S - C - MONETA - RELVME", 22),
    "stater-obverse": ("LVX - RELVMINIS", 31), "stater-reverse": ("STATER - LVX - AVG", 32),
}
SIZE = 512  # the hotspots in the demo's XML are in pixels of this size


def make_demo(folder, progress=None):
    """Write the demo's content and stacks under ``folder`` and build its site;
    returns (site folder, summary line)."""
    content = os.path.join(folder, "content")
    shutil.copytree(DEMO, content, dirs_exist_ok=True)
    for name, (legend, seed) in STACKS.items():
        stack = os.path.join(content, "stacks", name)
        if not os.path.isfile(os.path.join(stack, "stack.lp")):
            synth(stack, SynthOptions(size=SIZE, lights=49, test_lights=0, legend=legend, seed=seed),
                  progress=progress)
    site = os.path.join(folder, "site")
    return site, build_site(os.path.join(content, "collection.xml"), site)
