"""``outliers``: how well the analysis maps find the lights under which a pixel is not Lambertian:
Spearman's rank correlation, over the coin's true mask, of ``od`` (by threshold), ``od-bright``,
``od-dark``, ``lo`` and ``lo-fit`` with the true counts ``relume synth`` writes, and the time of the
maps against decoding the stack."""

import os
import time

import numpy as np

from ..core.imageio import read_image
from ..fit.analyse import OD_THRESHOLD, analyse, parse_maps
from ..fit.stack import open_stack
from .common import Section, decode_only, synth_case, table, truth_mask
from .metrics import rank_correlation

THRESHOLDS = (0.02, 0.05, 0.1, 0.2, 0.3, 0.5)
TRUTH = {"od": "outliers", "od-bright": "outliers-bright", "od-dark": "outliers-dark", "lo": "outliers",
         "lo-fit": "outliers"}


def outliers(ctx):
    size = 256 if ctx.quick else 512
    cases = (synth_case(ctx.work, "relume synth 8-bit", size=size, lights=49)
             + synth_case(ctx.work, "relume synth 16-bit 81 lights", size=size, lights=81, bits=16)
             + synth_case(ctx.work, "relume synth JPEG", size=size, lights=49, format="jpg"))
    rows = []
    for name, folder, _ in cases:
        stack, truth = open_stack(folder), {}
        mask = truth_mask(folder, stack)
        for file in set(TRUTH.values()):
            truth[file] = read_image(os.path.join(folder, "truth", f"{file}.png"), dtype=np.uint16)[..., 0][mask]
        start = time.perf_counter()
        found = analyse(stack, parse_maps(",".join(TRUTH)))
        seconds = time.perf_counter() - start
        score = {k: rank_correlation(v[mask], truth[TRUTH[k]]) for k, v in found.items()}
        counts = {t: found["od"] if t == OD_THRESHOLD else analyse(stack, parse_maps("od"), threshold=t)["od"]
                  for t in THRESHOLDS}
        by_threshold = [rank_correlation(counts[t][mask], truth["outliers"]) for t in THRESHOLDS]
        rows.append((name, *(f"{v:.3f}" for v in by_threshold), *(f"{score[k]:.3f}" for k in TRUTH if k != "od"),
                     f"{seconds / decode_only(folder):.1f}"))
    header = ("stack", *(f"od at {t:g}" for t in THRESHOLDS), f"od-bright ({OD_THRESHOLD:g})",
              f"od-dark ({OD_THRESHOLD:g})", "lo", "lo-fit", "time vs decode")
    return table(header, rows)


OUTLIERS = Section("outliers", outliers, "the outlier maps against the true non-Lambertian lights of synthetic coins")
