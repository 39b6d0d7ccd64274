import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from relume.core.bases import get_basis
from relume.fit.solve import CONDITION_LIMIT, LUMA, fit_band, solver
from relume.face.render import relight
from relume.core.lights import light_directions


def images_from(planes, basis, lights):
    """(N, h, w, 3) images rendered from (h, w, P) planes."""
    return np.stack([relight(planes, basis, l) for l in lights]).astype(np.float32)


@pytest.mark.parametrize("name", ["hsh1", "hsh2", "hsh3", "hsh4", "ptm"])
def test_fit_recovers_the_planes_it_was_rendered_from(name):
    basis = get_basis(name)
    rng = np.random.default_rng(3)
    planes = rng.normal(0, 0.3, (5, 7, 3 * basis.images)).astype(np.float32)
    lights = light_directions(60, "dome")
    band = images_from(planes, basis, lights)
    solve = solver(basis.weights(lights), name)
    got, _ = fit_band(band, 1.0, basis, solve)
    assert solve.warnings == []
    np.testing.assert_allclose(got, planes, atol=2e-4)


@pytest.mark.parametrize("dtype", [np.uint8, np.float32])
def test_a_fit_into_the_build_s_wider_rows_writes_its_planes_and_leaves_the_rest(dtype):
    # The build fits into rows that also hold the normals and albedo; colour and grey bands take different paths.
    basis, lights = get_basis("hsh3"), light_directions(49, "dome")
    rng = np.random.default_rng(5)
    solve = solver(basis.weights(lights))
    for channels in (3, 1):
        band = rng.integers(0, 256, (49, 6, 5000, channels)).astype(dtype)
        alone, mean = fit_band(band, 255, basis, solve)
        wide = np.full((6, 5000, 3 * basis.images + 6), 7.0, np.float32)
        got, got_mean = fit_band(band, 255, basis, solve, out=wide)
        assert np.shares_memory(got, wide)
        np.testing.assert_array_equal(got, alone)
        np.testing.assert_array_equal(got_mean, mean)
        assert (wide[..., 3 * basis.images :] == 7.0).all()
        reference = np.einsum("kn,nhwc->hwkc", solve.matrix[list(basis.storage)].astype(np.float64), band / 255.0)
        np.testing.assert_allclose(alone, np.broadcast_to(reference, (6, 5000, basis.terms, 3)).reshape(6, 5000, -1),
                                   atol=1e-4)


def test_lrgb_recovers_colour_and_luminance():
    basis = get_basis("lptm")
    lights = light_directions(40, "dome")
    rng = np.random.default_rng(4)
    colour = rng.uniform(0.5, 1.5, (4, 4, 3)).astype(np.float32)
    colour /= (colour @ LUMA)[..., None]  # unit luminance
    lum = rng.normal(0, 0.3, (4, 4, 6)).astype(np.float32)
    lum[..., 0] += 1.0  # the constant term (stored first) keeps the pixel lit
    planes = np.concatenate([colour, lum], axis=2)
    band = images_from(planes, basis, lights)
    got, _ = fit_band(band, 1.0, basis, solver(basis.weights(lights)))
    np.testing.assert_allclose(got[..., 3:], lum, atol=1e-4)
    np.testing.assert_allclose(got[..., :3], colour, rtol=1e-3)


@pytest.mark.parametrize("lights, why", [
    (light_directions(24, "ring", elevation=30), "condition number"),  # one elevation: HSH zenith terms collapse
    (light_directions(5, "dome"), "5 lights for 9 terms"),
    (np.repeat(light_directions(4, "dome"), 6, axis=0), "condition number"),  # duplicated lights
])
def test_ill_conditioned_light_sets_warn_and_stay_bounded(lights, why):
    basis = get_basis("hsh3")
    solve = solver(basis.weights(lights), "hsh3")
    assert solve.regularisation > 0
    assert len(solve.warnings) == 1 and why in solve.warnings[0] and "Tikhonov" in solve.warnings[0]
    rng = np.random.default_rng(5)
    band = rng.uniform(0, 1, (len(lights), 3, 3, 3)).astype(np.float32)
    planes, _ = fit_band(band, 1.0, basis, solve)
    assert np.isfinite(planes).all()
    # Regularised to the limit: coefficients cannot exceed what the limit allows.
    bound = np.abs(solve.matrix).sum(axis=1).max()
    assert np.abs(planes).max() <= bound + 1e-5
    assert bound < CONDITION_LIMIT * 10


def test_a_well_posed_dome_is_not_regularised():
    solve = solver(get_basis("hsh4").weights(light_directions(49, "dome")), "hsh4")
    assert solve.regularisation == 0 and solve.warnings == [] and solve.condition < 100


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from(["hsh2", "hsh3", "ptm"]), st.integers(12, 80))
def test_random_light_sets_recover_random_coefficients(seed, name, count):
    basis = get_basis(name)
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(count, 3))
    v[:, 2] = np.abs(v[:, 2]) + 0.3  # above ~17 degrees, as a dome
    lights = v / np.linalg.norm(v, axis=1, keepdims=True)
    planes = rng.normal(0, 0.2, (2, 3, 3 * basis.images)).astype(np.float32)
    solve = solver(basis.weights(lights), name)
    band = images_from(planes, basis, lights)
    got, _ = fit_band(band, 1.0, basis, solve)
    assert np.isfinite(got).all()
    if solve.regularisation == 0:
        np.testing.assert_allclose(got, planes, atol=1e-3 * max(1.0, solve.condition))
    else:
        # Regularised: the relit images at the captured lights still match closely.
        fitted = images_from(got, basis, lights)
        assert np.abs(fitted - band).max() < 0.05 + np.abs(band).max() * 0.05
