"""The data-driven bases (``--basis rbf``, ``bln``): built from a glossy
SynthRTI material, scored at its held-out lights, and relit by OpenLIME's own
evaluation of the Relight fields the manifest carries for it."""

import json
import math

import numpy as np
import pytest

from conftest import assert_refused, relume, shared
from relume.bench.common import held_out
from relume.bench.metrics import held_out_psnr, psnr
from relume.bench.reference import best_local, local_relit, stack_images
from relume.face.deepzoom import disk_bytes
from relume.face.manifest import read_face
from relume.face.render import read_level, render_float
from relume.fit.pca import FIT_SLACK_DB
from relume.fit.stack import open_stack
from relume.make.build import Options, build

MATERIAL = ("synthrti-single-object1", "material5")  # the glossiest but one


@pytest.fixture(scope="module")
def faces(tmp_path_factory):
    stack = shared(*MATERIAL, "Dome")
    folder = tmp_path_factory.mktemp("databasis")
    out = {}
    for basis in ("rbf", "bln", "hsh3"):
        out[basis] = str(folder / basis)
        # hsh3 at a fixed 98: chosen per face it drops to 75 here, where its error is the model's
        build(stack, out[basis], Options(basis=basis, jpeg_quality=98 if basis == "hsh3" else None))
    return out


def openlime_table(info, nodes):
    """(planes + 1, nodes, 3) the table as OpenLIME's loadBasis decodes ``basis``."""
    data = np.array(info["basis"], np.float64).reshape(info["nplanes"] + 1, nodes, 3)
    ranges = np.array(info["materials"][0]["range"], np.float64)
    return np.concatenate([data[:1] / 255, (data[1:] - 127) / ranges[:, None, None]])


def openlime_rbf(info, light):
    """(nodes,) OpenLIME's RBF weights: Gaussian, normalised, those at or under 0.001 dropped, renormalised."""
    lights = np.array(info["lights"], np.float64).reshape(-1, 3)
    w = np.exp(-((lights - light) ** 2).sum(axis=1) / info["sigma"] ** 2)
    w /= w.sum()
    w = np.where(w > 0.001, w, 0)
    return w / w.sum()


def openlime_bln(info, light):
    """(resolution^2,) OpenLIME's bilinear weights on its 45-degree octahedral grid."""
    res = info["resolution"]
    s = np.abs(light).sum()
    x = ((light[0] + light[1]) / s + 1) / 2 * (res - 1)
    y = ((light[1] - light[0]) / s + 1) / 2 * (res - 1)
    sx, sy = min(res - 2, max(0, math.floor(x))), min(res - 2, max(0, math.floor(y)))
    dx, dy = x - sx, y - sy
    w = np.zeros(res * res)
    for ox, oy, v in ((0, 0, (1 - dx) * (1 - dy)), (1, 0, dx * (1 - dy)), (0, 1, (1 - dx) * dy), (1, 1, dx * dy)):
        w[sx + ox + (sy + oy) * res] += v
    return w


def openlime_relit(face, light, weights):
    """OpenLIME's MRGB shader on the face's full-resolution texels, from the manifest's Relight fields only."""
    info = face.info
    nodes = len(info["lights"]) // 3 if info["type"] == "rbf" else info["resolution"] ** 2
    table = openlime_table(info, nodes)
    base = np.einsum("n,pnc->pc", weights(info, light), table)
    texels = read_level(face, "relight")[0].astype(np.float64) / 255
    material = info["materials"][0]
    r = (texels - np.array(material["bias"])) * np.array(material["scale"])
    return np.clip(base[0] + r @ base[1:], 0, 1)


LIGHTS = [(0.0, 0.0, 1.0), (0.5, 0.3, math.sqrt(1 - 0.34)), (-0.6, -0.5, math.sqrt(1 - 0.61))]


@pytest.mark.parametrize("basis,weights", [("rbf", openlime_rbf), ("bln", openlime_bln)])
def test_openlime_relights_a_relume_face_as_relume_does(faces, basis, weights):
    face = read_face(faces[basis])
    assert (face.info["type"], face.info["colorspace"]) == ({"rbf": "rbf", "bln": "bilinear"}[basis], "mrgb")
    for light in LIGHTS:
        light = np.array(light)
        ours = np.clip(render_float(face, light)[0], 0, 1)
        assert psnr(openlime_relit(face, light, weights), ours) > 40


def test_openlime_evaluation_can_tell_a_wrong_rule(faces):
    face = read_face(faces["rbf"])
    light = np.array(LIGHTS[1])
    ours = np.clip(render_float(face, light)[0], 0, 1)
    swapped = light[[1, 0, 2]]  # u and v swapped
    assert psnr(openlime_relit(face, swapped, openlime_rbf), ours) < 35


def test_rbf_keeps_the_highlights_hsh3_loses(faces):
    root = shared(*MATERIAL)
    lights, truth = held_out(f"{root}/Test")
    score = {b: held_out_psnr(lambda l: render_float(read_face(faces[b]), l)[0], lights, truth, None)
             for b in ("rbf", "hsh3")}
    stack = open_stack(f"{root}/Dome")
    images = stack_images(stack)
    local, _ = best_local(lambda r: held_out_psnr(lambda l: local_relit(images, stack.lights, l, r),
                                                  lights, truth, None))
    # measured: rbf 35.1 dB, hsh3 27.1, the local interpolation of the raw stack 35.6
    assert score["rbf"] > score["hsh3"] + 5
    assert score["rbf"] > local - 1
    assert disk_bytes(faces["rbf"]) <= disk_bytes(faces["hsh3"])


def test_the_manifest_records_the_choice_and_reads_back(faces):
    face = read_face(faces["rbf"])
    choice = face.info["relume"]["basis_choice"]
    assert choice["requested"] == "rbf" and choice["planes"] == face.basis.terms == face.info["nplanes"]
    fits = choice["fit_psnr_by_planes"]
    assert choice["fit_psnr"] == fits[str(choice["planes"])] >= max(fits.values()) - FIT_SLACK_DB
    assert face.basis.sigma == pytest.approx(face.info["sigma"])
    assert len(face.basis.table) == len(face.info["lights"]) // 3
    # every visitor fetches it: the weight table is not spread one number a line
    with open(f"{faces['rbf']}/info.json", encoding="utf-8") as f:
        text = f.read()
    assert len(text) < 1.02 * len(json.dumps(face.info, separators=(",", ":")))


def test_components_stop_where_more_would_not_pay(faces, tmp_path):
    root = shared(*MATERIAL)
    every = str(tmp_path / "eighteen")
    build(f"{root}/Dome", every, Options(basis="rbf", planes=18))
    assert read_face(faces["rbf"]).basis.terms < 18
    lights, truth = held_out(f"{root}/Test")
    score = {f: held_out_psnr(lambda l: render_float(read_face(f), l)[0], lights, truth, None)
             for f in (faces["rbf"], every)}
    assert score[faces["rbf"]] > score[every] - 0.5  # measured 9 planes: -0.34 dB
    assert disk_bytes(faces["rbf"]) < 0.7 * disk_bytes(every)  # measured 0.56x


def test_planes_forced_and_refused(tmp_path):
    stack = shared(*MATERIAL, "Dome")
    result = relume("build", stack, "--basis", "rbf", "--planes", "6", "--out", tmp_path / "six")
    assert result.returncode == 0, result.stderr
    with open(tmp_path / "six" / "info.json") as f:
        assert json.load(f)["nplanes"] == 6
    before = sorted(p.name for p in tmp_path.iterdir())
    assert_refused(relume("build", stack, "--basis", "rbf", "--planes", "7", "--out", tmp_path / "seven"),
                   "planes", tmp_path=tmp_path, before=before)
    assert_refused(relume("build", stack, "--planes", "6", "--out", tmp_path / "hsh"),
                   "--planes", tmp_path=tmp_path, before=before)


def test_a_grey_stack_builds_an_rbf_face(tmp_path):
    from relume.core.imageio import read_image, write_image
    from relume.synth.stack import SynthOptions, synth

    synth(str(tmp_path / "coin"), SynthOptions(size=64, lights=16, test_lights=0, shadows=False))
    stack = open_stack(str(tmp_path / "coin"))
    for path in stack.paths:
        write_image(path, np.rint(read_image(path)[..., :1] * 255).astype(np.uint8))
    build(str(tmp_path / "coin"), str(tmp_path / "face"), Options(basis="rbf", planes=3))
    face = read_face(str(tmp_path / "face"))
    rgb = render_float(face, np.array([0.0, 0.0, 1.0]))[0]
    assert np.abs(rgb[..., 0] - rgb[..., 1]).max() < 0.02  # grey stays grey
    assert rgb.max() > 0.1


def test_rbf_chooses_its_jpeg_quality_from_its_own_error(faces, tmp_path):
    """Coarser tiles where the fit's error leaves room for them, for the same held-out accuracy."""
    root = shared(*MATERIAL)
    fixed = str(tmp_path / "q95")
    build(f"{root}/Dome", fixed, Options(basis="rbf", jpeg_quality=95))
    chosen = read_face(faces["rbf"])
    r = chosen.info["relume"]
    assert r["basis_choice"]["quality"] == "chosen" and r["tile_quality"] < 95
    assert read_face(fixed).info["relume"]["tile_quality"] == 95
    assert r["basis_choice"]["predicted_psnr"] >= r["basis_choice"]["fit_psnr"] - 0.1
    lights, truth = held_out(f"{root}/Test")
    score = {f: held_out_psnr(lambda l: render_float(read_face(f), l)[0], lights, truth, None)
             for f in (faces["rbf"], fixed)}
    assert score[faces["rbf"]] > score[fixed] - 0.15  # measured 0.01 dB
    assert disk_bytes(faces["rbf"]) < 0.8 * disk_bytes(fixed)  # measured 0.58x
