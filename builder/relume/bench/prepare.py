"""``prepare``: the lights and alignment of ``relume prepare`` against the
truth of ``relume synth --spheres`` sessions, and its time: chrome spheres
(steady or shaken, one or two), the dome setup's black spheres (a dome and a
hand-held session, the spheres found and given), and the light error against
the sphere's size. Measurements, not tests.
"""

import json
import math
import os
import time

import numpy as np

from ..capture.prepare import PrepareOptions, prepare
from ..core.errors import InputError
from ..synth.capture import CaptureOptions, capture_errors, synth_capture
from .common import Section, table


def preparing(ctx):
    """Lights and alignment of ``relume prepare`` against synthetic truth, and its time: the three tables."""
    quick, work = ctx.quick, ctx.work
    return "\n\n".join([chrome_sessions(quick, work), black_sessions(quick, work), sphere_sizes(quick, work)])


def measured(folder, given=False):
    """(light errors deg, alignment errors px, ms per photograph, photographs left out) of ``relume prepare``
    on a session, its spheres found or (``given``) taken from the truth; None where it refuses."""
    spheres = ()
    if given:
        with open(os.path.join(folder, "truth", "capture.json")) as f:
            spheres = tuple(tuple(c) for c in json.load(f)["spheres"])
    started = time.perf_counter()
    try:
        records, _ = prepare(folder, folder + (".given" if given else ".found"), PrepareOptions(spheres=spheres))
    except InputError:
        return None
    seconds = time.perf_counter() - started
    kept = np.array([r.kept for r in records])
    angles, moved = capture_errors(folder, [r.light if r.kept else np.array([0.0, 0.0, 1.0]) for r in records],
                                   [r.warp for r in records])
    return angles[kept], moved[kept], 1000 * seconds / len(records), int((~kept).sum())


def _spread(values):
    return f"{values.mean():.2f} / {values.max():.2f}"


def chrome_sessions(quick, work):
    """Chrome spheres beside the coin: dome and hand-held lights, steady and shaken, one and two spheres."""
    size, lights = (256, 24) if quick else (512, 49)
    rows = []
    for light_set in ("dome", "free"):
        for shake in (0.0, 1.5):
            for spheres in (1, 2):
                folder = os.path.join(work, f"chrome-{light_set}-{shake}-{spheres}")
                synth_capture(folder, CaptureOptions(size=size, lights=lights, light_set=light_set, spheres=spheres,
                                                     shake=shake))
                angles, moved, ms, _ = measured(folder)
                rows.append((light_set, f"{shake:g}", spheres, _spread(angles), _spread(moved), f"{ms:.0f}"))
    w = int(round(size * 1.45))
    return (f"Chrome spheres: {lights} photographs of {w}x{size} px (sphere radius {0.12 * size:.0f} px), JPEG; "
            "shake: standard deviation of the shift in px (the turn: 0.1 deg per px)\n\n"
            + table(("lights", "shake px", "spheres", "light error deg (mean / worst)",
                      "alignment error px (mean / worst)", "ms per photograph"), rows))


SIZE = 441  # the coin's square of a 639 px wide frame
RADIUS = 41.5  # px: the black sphere, 83 px across


def black_session(work, name, radius=RADIUS, lights=49, hand_held=False):
    """A session of the dome setup (black glass spheres on black velvet, no
    white target) in ``work``: a dome, or a hand-held lamp (free lights,
    1.5 px of shake, lamp brightness varying by 10 %); the frame grows where
    the sphere would not fit beside the coin."""
    size = max(SIZE, math.ceil(radius / 0.12))
    options = CaptureOptions(size=size, lights=lights, sphere_style="black", sphere_radius=radius,
                             white_target=False, light_set="free" if hand_held else "dome",
                             shake=1.5 if hand_held else 0.0, intensity_jitter=0.1 if hand_held else 0.0,
                             seed=2 if hand_held else 1)
    return synth_capture(os.path.join(work, name), options)


def black_sessions(quick, work):
    """The dome setup: a dome of 49 lights and a hand-held session of 40, spheres found and given."""
    rows = []
    for kind, lights, hand_held in (("dome", 24 if quick else 49, False), ("hand-held", 20 if quick else 40, True)):
        folder = black_session(work, f"black-{kind}", lights=lights, hand_held=hand_held)
        found, given = measured(folder), measured(folder, given=True)
        rows.append((f"{kind}, {lights} lights", "refused (no sphere found)" if found is None else _spread(found[0]),
                     _spread(given[0]), "-" if found is None else _spread(found[1]),
                     "-" if found is None else f"{found[2]:.0f}"))
    return (f"Black glass spheres on black velvet (the dome setup): {int(round(SIZE * 1.45))}x{SIZE} px, "
            f"sphere {2 * RADIUS:.0f} px across, JPEG, no white target; hand-held: free lights, shake 1.5 px, "
            "lamp brightness varying by 10 %\n\n"
            + table(("session", "light error deg, found (mean / worst)", "light error deg, given (mean / worst)",
                      "alignment error px, found (mean / worst)", "ms per photograph"), rows))


def sphere_sizes(quick, work):
    """Light error against the sphere's size, black spheres found, dome and hand-held."""
    radii, lights = ((15, 41.5, 90), 12) if quick else ((10, 15, 20, 30, 41.5, 62.5, 90, 125), 24)
    rows = []
    for radius in radii:
        dome = measured(black_session(work, f"size-{radius}-dome", radius, lights))
        hand = measured(black_session(work, f"size-{radius}-hand", radius, lights, hand_held=True))
        size = max(SIZE, math.ceil(radius / 0.12))
        cells = [f"{2 * radius:g}", f"{int(round(size * 1.45))}x{size}"]
        for m in (dome, hand):
            cells += ["not found", "-"] if m is None else [_spread(m[0]), m[3]]
        rows.append(cells + ["-" if dome is None else f"{dome[2]:.0f}"])
    return (f"Light error against sphere size: black spheres found, {lights} photographs per session (JPEG; "
            "hand-held as above)\n\n"
            + table(("sphere px across", "frame px", "dome: light error deg (mean / worst)", "dome: left out",
                     "hand-held: light error deg (mean / worst)", "hand-held: left out", "ms per photograph (dome)"),
                    rows))


PREPARE = Section("prepare", preparing, "lights and alignment of relume prepare against synthetic truth, and its time")
