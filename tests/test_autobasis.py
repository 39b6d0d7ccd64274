"""--basis auto: leave-one-out errors without refitting, and the choice they make."""

import json
import math

import numpy as np
import pytest

from relume.fit.autobasis import BUILD_MARGIN_DB, CANDIDATES, RBF_BELOW_DB, SLACK_DB, loo_psnr
from relume.core.bases import get_basis
from relume.fit.solve import solver
from relume.make.quality import TILE_QUALITY
from relume.core.lights import light_directions

from conftest import relume, shared


@pytest.mark.parametrize("name", ["hsh2", "hsh3", "ptm"])
def test_the_hat_matrix_shortcut_equals_refitting_without_each_light(name):
    basis = get_basis(name)
    lights = light_directions(30, "dome")
    rng = np.random.default_rng(7)
    samples = rng.uniform(0, 1, (30, 50, 3))
    errors = []
    for i in range(len(lights)):
        rest = np.delete(np.arange(len(lights)), i)
        matrix = solver(basis.weights(lights[rest])).matrix.astype(np.float64)
        # float32 matrices: compare at float32 precision
        coefficients = matrix @ samples[rest].reshape(len(rest), -1)
        predicted = basis.weights(lights[i : i + 1]) @ coefficients
        errors.append(samples[i].reshape(1, -1) - predicted)
    direct = -10 * math.log10(float(np.mean(np.concatenate(errors) ** 2)))
    assert loo_psnr(samples, basis, lights) == pytest.approx(direct, abs=1e-3)


def manifest(face):
    with open(face / "info.json") as f:
        return json.load(f)


def test_auto_picks_the_first_basis_that_meets_the_target(small_stack, tmp_path):
    loose = relume("build", small_stack, "--out", tmp_path / "loose.face", "--basis", "auto", "--target-psnr", 20)
    strict = relume("build", small_stack, "--out", tmp_path / "strict.face", "--basis", "auto", "--target-psnr", 28)
    assert loose.returncode == 0 and strict.returncode == 0, loose.stderr + strict.stderr
    for face, target in ((tmp_path / "loose.face", 20), (tmp_path / "strict.face", 28)):
        r = manifest(face)["relume"]
        choice = r["basis_choice"]
        assert choice["target_psnr"] == target and choice["met"]
        tried = list(choice["loo_psnr"])
        assert tried == list(CANDIDATES[: len(tried)]) and tried[-1] == r["basis"]
        assert choice["loo_psnr"][r["basis"]] >= target + BUILD_MARGIN_DB
        assert all(v < target + BUILD_MARGIN_DB for v in list(choice["loo_psnr"].values())[:-1])
    info = relume("info", tmp_path / "strict.face").stdout
    assert "auto      target 28.0 dB at leave-one-out lights (met)" in info
    order = list(CANDIDATES)
    assert order.index(manifest(tmp_path / "loose.face")["relume"]["basis"]) <= \
        order.index(manifest(tmp_path / "strict.face")["relume"]["basis"])


def test_an_unreachable_target_warns_once_and_uses_the_best_basis(small_stack, tmp_path):
    result = relume("build", small_stack, "--out", tmp_path / "f.face", "--basis", "auto", "--target-psnr", 90)
    assert result.returncode == 0
    warnings = [l for l in result.stderr.splitlines() if "no basis reaches 90.0 dB" in l]
    assert len(warnings) == 1
    choice = manifest(tmp_path / "f.face")["relume"]["basis_choice"]
    assert not choice["met"] and list(choice["loo_psnr"]) == list(CANDIDATES)
    assert manifest(tmp_path / "f.face")["relume"]["basis"] == max(choice["loo_psnr"], key=choice["loo_psnr"].get)


def test_auto_lowers_the_jpeg_quality_while_the_target_holds(small_stack, tmp_path):
    auto = relume("build", small_stack, "--out", tmp_path / "auto.face", "--basis", "auto", "--target-psnr", 20)
    assert auto.returncode == 0, auto.stderr
    r = manifest(tmp_path / "auto.face")["relume"]
    fixed = relume("build", small_stack, "--out", tmp_path / "fixed.face", "--basis", r["basis"],
                   "--jpeg-quality", TILE_QUALITY)
    assert fixed.returncode == 0, fixed.stderr
    choice = r["basis_choice"]
    assert r["tile_quality"] == choice["jpeg_quality"] < TILE_QUALITY
    assert choice["predicted_psnr"] >= 20 + BUILD_MARGIN_DB
    assert manifest(tmp_path / "fixed.face")["relume"]["tile_quality"] == TILE_QUALITY

    def size(face):
        return sum(f.stat().st_size for f in face.rglob("*.jpg"))

    # the same basis at the quality auto chose: its tiles are smaller
    assert size(tmp_path / "auto.face") < size(tmp_path / "fixed.face")


def test_auto_lowers_the_quality_from_the_one_given(small_stack, tmp_path):
    result = relume("build", small_stack, "--out", tmp_path / "f.face", "--basis", "auto", "--target-psnr", 20,
                    "--jpeg-quality", 85)
    assert result.returncode == 0, result.stderr
    assert manifest(tmp_path / "f.face")["relume"]["tile_quality"] <= 85


def test_coarser_jpeg_costs_more_plane_error():
    from relume.make.quality import QuantisedTiles

    rng = np.random.default_rng(2)
    yy, xx = np.mgrid[0:64, 0:64] / 64
    tile = np.stack([np.sin(6 * xx + k) * np.cos(5 * yy) for k in range(6)], -1) + rng.normal(0, 0.05, (64, 64, 6))
    scale, bias = np.full(6, 2.4), np.full(6, -1.2)
    tiles = QuantisedTiles([tile.astype(np.float32)], None, scale, bias)
    errors = [np.sqrt(np.diag(tiles.jpeg_error(q))).mean() for q in (98, 90, 75)]
    assert errors[0] < errors[1] < errors[2]
    assert errors[0] >= 2.4 / 255 / np.sqrt(12) * 0.9  # never below the 8-bit step itself


def held_out_psnr_of(face, material):
    from relume.bench.common import held_out
    from relume.bench.metrics import held_out_psnr
    from relume.face.manifest import read_face
    from relume.face.render import render_float

    lights, truth = held_out(shared("synthrti-single-object1", material, "Test"))
    opened = read_face(str(face))
    return held_out_psnr(lambda l: render_float(opened, l)[0], lights, truth, None)


@pytest.mark.parametrize("material", ["material1", "material5"])
def test_auto_aims_at_what_the_stack_allows(material, tmp_path):
    """Matte: a polynomial, at the coarsest JPEG that keeps its accuracy; glossy: rbf. Never below hsh3."""
    stack = shared("synthrti-single-object1", material, "Dome")
    for name, extra in (("auto", ("--basis", "auto")), ("hsh3", ("--basis", "hsh3", "--jpeg-quality", TILE_QUALITY))):
        result = relume("build", stack, "--out", tmp_path / name, *extra)
        assert result.returncode == 0, result.stderr
    r = manifest(tmp_path / "auto")["relume"]
    choice = r["basis_choice"]
    best = max(choice["loo_psnr"].values())
    if best < RBF_BELOW_DB:
        assert r["basis"] == "rbf"
    else:
        assert choice["loo_psnr"][r["basis"]] >= best - SLACK_DB
        assert r["tile_quality"] < TILE_QUALITY  # the polynomial's error leaves room for coarser tiles
    assert material == "material5" or r["basis"] != "rbf"
    assert held_out_psnr_of(tmp_path / "auto", material) >= held_out_psnr_of(tmp_path / "hsh3", material) - 0.05

    def size(face):
        return sum(f.stat().st_size for f in face.rglob("*") if f.is_file())

    assert size(tmp_path / "auto") < 0.7 * size(tmp_path / "hsh3")  # measured 0.40x (material1), 0.56x
    assert "auto      " in relume("info", tmp_path / "auto").stdout
