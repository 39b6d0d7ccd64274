"""``auto`` and ``tiles``: what ``--basis auto`` saves per face, and whether
choosing the basis per tile would pay."""

import os
import statistics

from ..core.bases import get_basis
from ..fit.stack import open_stack
from ..make.build import Options
from .accuracy import built_row
from .common import Section, held_out_cases, synth_case, synthrti_cases, table


def auto(ctx):
    """--basis auto with its relative target and at 40 dB against hsh3: basis, dB, bytes, build time."""
    work = ctx.work
    rows = []
    for name, stack_dir, test_dir in held_out_cases(ctx, 3):
        hsh3 = built_row(stack_dir, test_dir, Options(basis="hsh3"), work)
        row = [name, f"{hsh3.db:.2f} / {hsh3.bpp:.1f}"]
        for target in (None, 40):
            r = built_row(stack_dir, test_dir, Options(basis="auto", target_psnr=target), work)
            row += [r.basis, f"{r.db:.2f} / {r.bpp:.1f}", f"{r.db - hsh3.db:+.2f}", _saving(r.bpp, hsh3.bpp),
                    f"{r.seconds / hsh3.seconds:.2f}"]
        rows.append(row)
    header = ["stack", "hsh3 dB / bits/px"]
    for target in ("relative", "40 dB"):
        header += [f"auto {target}: basis", "dB / bits/px", "dB vs hsh3", "bytes vs hsh3", "time vs hsh3"]
    return table(header, rows)


def _saving(bpp, reference):
    change = round(100 * (bpp / reference - 1))
    return f"{change:+d} %" if change else "same"


def tile_auto(ctx):
    """Whether choosing the basis per tile would pay: the images a per-tile
    choice needs (each tile the first candidate that meets the target at
    leave-one-out lights on its own pixels) against the per-face choice."""
    from ..fit.autobasis import BUILD_MARGIN_DB, CANDIDATES, sample_mask, loo_psnr, sample_stack

    data, quick, work = ctx.data, ctx.quick, ctx.work
    cases = synthrti_cases(data, 3 if quick else None)
    cases += synth_case(work, "relume synth 8-bit", size=512, lights=49, test_lights=1)
    icon = os.path.join(data, "neuralrti-icon")
    if os.path.isdir(icon):
        cases.append(("neuralrti icon (real)", icon, None))
    tile = 128
    rows = []
    for name, stack_dir, _ in cases:
        stack = open_stack(stack_dir)
        samples, stride = sample_stack(stack)
        inside = sample_mask(samples, None, stride)
        step = max(1, tile // stride)
        for target in (40, 35):
            def first(part):
                for basis in CANDIDATES:
                    if loo_psnr(part, get_basis(basis), stack.lights) >= target + BUILD_MARGIN_DB:
                        return basis
                return CANDIDATES[-1]

            whole = first(samples[:, inside])
            chosen = []
            for y in range(0, samples.shape[1], step):
                for x in range(0, samples.shape[2], step):
                    part = samples[:, y : y + step, x : x + step][:, inside[y : y + step, x : x + step]]
                    if part.shape[1] >= 16:
                        chosen.append(first(part))
            images = {b: get_basis(b).images for b in CANDIDATES}
            mean = statistics.mean(images[b] for b in chosen)
            mix = ", ".join(f"{b} {chosen.count(b)}" for b in CANDIDATES if chosen.count(b))
            rows.append((name, target, f"{whole} ({images[whole]})", mix, f"{mean:.1f}",
                         f"{100 * (1 - mean / images[whole]):.0f} %"))
    return (f"tiles of {tile} px on the object; images per tile: hsh1 1, lptm 3, hsh2 4, ptm 6, hsh3 9, hsh4 16\n\n"
            + table(("stack", "target dB", "per face (images)", "per tile: tiles per basis", "images per tile",
                     "fewer images per tile"), rows))


AUTO = Section("auto", auto, "--basis auto (relative, and at 40 dB) against hsh3: basis, dB, bytes, build time")
TILES = Section("tiles", tile_auto, "whether choosing the basis per tile would pay against the per-face choice")
