"""``relume demo``: the example collection in kiosk-content/demo, with its
coins rendered by ``relume synth``, built into a site (and served by the CLI).

The stacks are made once and kept in the demo folder; a second run reuses them
and, through ``relume site``, the faces built from them.
"""

from dataclasses import asdict, replace
import json
import os
import shutil

from ..core.errors import InputError
from ..core.paths import DEMO
from ..synth.stack import SynthOptions, synth
from .site import build_site
from .workers import in_processes

# Each face of the demo: its legend and the seed of its patina.
STACKS = {
    "aurelia-obverse": ("RELVME - AVRELIA - AVG", 11), "aurelia-reverse": ("CONCORDIA - RELVME", 12),
    "moneta-obverse": ("RELVME - MONETA - SC", 21), "moneta-reverse": ("S - C - MONETA - RELVME", 22),
    "stater-obverse": ("LVX - RELVMINIS", 31), "stater-reverse": ("STATER - LVX - AVG", 32),
}
# Each coin's metal, as its <material> in the demo's XML says.
METAL = {"aurelia": "silver", "moneta": "bronze", "stater": "electrum"}
SIZE = 512  # the hotspots in the demo's XML are in pixels of this size
# Where each face's legend is worn away (degrees clockwise from 12 o'clock): over MONETA on the moneta's
# obverse (its hotspot "A worn legend"), elsewhere on stretches of the rim that the legends and hotspots leave.
WORN = {"aurelia-obverse": 150, "aurelia-reverse": 150, "moneta-obverse": 15, "moneta-reverse": 160,
        "stater-obverse": 200, "stater-reverse": 150}


MADE_WITH = "synth.json"  # beside a demo stack: the options it was rendered with


def stack_options(name, **changes):
    """The SynthOptions of demo face ``name``: its legend, seed, worn arc and metal, a laureate head on
    the obverses and a wreath around S C on the reverses; ``changes`` override any (the benchmark's size)."""
    legend, seed = STACKS[name]
    design = "wreath" if name.endswith("-reverse") else "portrait"
    options = SynthOptions(size=SIZE, lights=49, test_lights=0, legend=legend, seed=seed, design=design, wear=WORN[name],
                           metal=METAL[name.split("-")[0]])
    return replace(options, **changes)


def make_demo(folder, progress=None):
    """Write the demo's content and stacks under ``folder`` and build its site;
    returns (site folder, summary line). A stack rendered with other options (by an
    older Relume) is rendered again."""
    content = os.path.join(folder, "content")
    shutil.copytree(DEMO, content, dirs_exist_ok=True)
    stacks = [(os.path.join(content, "stacks", name), stack_options(name)) for name in STACKS]
    stale = [(stack, options) for stack, options in stacks if _made_with(stack) != _as_held(options)]
    if len(stale) > 1 and (os.cpu_count() or 1) > 1:  # a stack a core: six in about half the time on two
        for _ in progress(in_processes(_render, stale, os.cpu_count(), _lost), len(stale)):
            pass
    else:
        for stack, options in stale:
            _render(stack, options, progress)
    site = os.path.join(folder, "site")
    return site, build_site(os.path.join(content, "collection.xml"), site)


def _render(stack, options, progress=lambda items, total: items):
    """Render one demo stack afresh, then say with which options (the mark that it is whole)."""
    shutil.rmtree(stack, ignore_errors=True)
    synth(stack, options, progress=progress)
    with open(os.path.join(stack, MADE_WITH), "w", encoding="utf-8") as f:
        json.dump(_as_held(options), f)


def _lost(task):
    return InputError(task[0], "the process rendering this demo stack died (killed, or out of memory)")


def _as_held(options):
    return json.loads(json.dumps(asdict(options)))  # as the file holds it (tuples become lists)


def _made_with(stack):
    try:
        with open(os.path.join(stack, MADE_WITH), encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None
