"""``mask`` and ``planes``: what leaving out tiles off the object, and stored
images that carry nothing, saves."""

import os
import shutil

from ..face.deepzoom import disk_bytes
from ..face.manifest import read_face
from ..face.quantise import image_steps
from ..make.build import Options, build
from ..synth.stack import SynthOptions, synth
from .common import Section, synth_case, synthrti_cases, table


def masking(ctx):
    """Bytes and tiles that the object's mask saves (tiles wholly outside it are not written)."""
    data, quick, work = ctx.data, ctx.quick, ctx.work
    cases = []
    for size in ((512,) if quick else (512, 2048)):
        folder = os.path.join(work, f"mask-synth-{size}")
        synth(folder, SynthOptions(size=size, lights=25, test_lights=1, format="jpg", shadows=False))
        cases.append((f"relume synth {size}x{size}", folder))
    cases += [(name, dome) for name, dome, _ in synthrti_cases(data, 1)]
    icon = os.path.join(data, "neuralrti-icon")
    if os.path.isdir(icon):
        cases.append(("neuralrti icon (real)", icon))
    rows = []
    for name, folder in cases:
        result = {}
        for mask in ("none", "auto"):
            face_dir = os.path.join(work, "mask.face")
            info = build(folder, face_dir, Options(mask=mask))
            tiles = sum(row.count("1") for level in info["relume"]["levels"] for row in level["tiles"])
            result[mask] = (tiles, disk_bytes(face_dir), info["relume"]["mask"]["coverage"])
            shutil.rmtree(face_dir)
        (t0, b0, _), (t1, b1, coverage) = result["none"], result["auto"]
        rows.append((name, f"{100 * coverage:.0f} %", f"{t0} -> {t1}", f"{b0:,} -> {b1:,}", f"{100 * (1 - b1 / b0):.0f} %"))
    return table(("stack", "auto mask covers", "tile positions stored", "bytes", "saved"), rows)


def image_contributions(face):
    """(images,) the most each relight image can move a relit value, in 8-bit output steps
    (an image under half a step carries nothing)."""
    return image_steps(face.basis, face.layers["relight"].scale, face.theta_max)


def planes(ctx):
    """Which stored images carry nothing, and so are left out (constants in the manifest)."""
    data, quick, work = ctx.data, ctx.quick, ctx.work
    cases = synthrti_cases(data, 2 if quick else None)
    cases += synth_case(work, "relume synth", size=256, lights=49, test_lights=1)
    still = synth_case(work, "relume synth, light-independent", size=256, lights=49, test_lights=1)
    for name in sorted(f for f in os.listdir(still[0][1]) if f.endswith(".png"))[1:]:
        shutil.copy(os.path.join(still[0][1], "image001.png"), os.path.join(still[0][1], name))
    rows = []
    for name, stack_dir, _ in cases + still:
        for basis in ("hsh3", "hsh4", "lptm"):
            face_dir = os.path.join(work, "planes.face")
            build(stack_dir, face_dir, Options(basis=basis))
            face = read_face(face_dir)
            kept = [j for j, image in enumerate(face.layers["relight"].images) if image not in face.layers["relight"].constant]
            steps = image_contributions(face)[kept]
            shutil.rmtree(face_dir)
            left = len(face.layers["relight"].constant)
            rows.append((name, basis, len(kept) + left, f"{steps.min():.1f}", left,
                         f"{100 * left / (len(kept) + left):.0f} %"))
    sample = os.path.join(data, "openlime-hsh-sample")
    if os.path.isdir(sample):
        steps = image_contributions(read_face(sample))
        rows.append(("OpenLIME sample (Relight)", "hsh3", len(steps), f"{steps.min():.1f}", int((steps < 0.5).sum()),
                     "(not ours)"))
    return table(("face", "basis", "images", "weakest stored image, most 8-bit steps it moves", "images left out",
                  "tile requests saved"), rows)


MASK = Section("mask", masking, "bytes and tile positions that the object's mask saves")
PLANES = Section("planes", planes, "which stored images carry nothing and are left out, per basis")
