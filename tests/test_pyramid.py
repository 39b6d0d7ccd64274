import numpy as np

from relume.core.bases import get_basis
from relume.fit.solve import fit_band, solver
from relume.face.pyramid import Planes, build_levels, halve, halve_mask, level_count, level_size, mask_levels
from relume.core.lights import light_directions


def test_averaged_coefficients_equal_the_fit_of_averaged_images():
    basis = get_basis("hsh3")
    lights = light_directions(30, "dome")
    rng = np.random.default_rng(1)
    band = rng.uniform(0, 1, (30, 8, 6, 3)).astype(np.float32)
    solve = solver(basis.weights(lights))
    fit_then_halve = halve(fit_band(band, 1.0, basis, solve)[0])
    halved = np.stack([halve(img) for img in band])
    halve_then_fit = fit_band(halved, 1.0, basis, solve)[0]
    np.testing.assert_allclose(fit_then_halve, halve_then_fit, atol=1e-5)


def test_odd_sizes_repeat_the_edge():
    rows = np.arange(15, dtype=np.float32).reshape(3, 5, 1)
    out = halve(rows)
    assert out.shape == (2, 3, 1)
    assert out[1, 2, 0] == rows[2, 4, 0]


def test_deep_zoom_level_sizes():
    assert level_count(1000, 600) == 11
    assert level_size(1000, 600, 10, 11) == (1000, 600)
    assert level_size(1000, 600, 9, 11) == (500, 300)
    assert level_size(1000, 600, 0, 11) == (1, 1)
    assert level_count(1, 1) == 1


def test_levels_from_disk_match_levels_in_memory(tmp_path, monkeypatch):
    rng = np.random.default_rng(2)
    data = rng.normal(size=(37, 21, 4)).astype(np.float32)
    results = []
    for budget in (10**9, 0):  # in memory, then spilled to files
        monkeypatch.setattr(Planes, "MEMORY_BYTES", budget)
        full = Planes(str(tmp_path / f"l{budget}.f32"), 37, 21, 4)
        for y in range(0, 37, 8):
            full.append(data[y : y + 8])
        levels = build_levels(full, str(tmp_path), band_rows=6)
        results.append([l.read(0, l.height) for l in levels])
    assert [r.shape for r in results[0]] == [r.shape for r in results[1]]
    for a, b in zip(*results):
        np.testing.assert_array_equal(a, b)
    assert results[0][0].shape == (1, 1, 4)
    np.testing.assert_allclose(results[0][-2], halve(data), atol=1e-6)


def test_mask_levels_keep_any_object_pixel():
    mask = np.zeros((9, 9), bool)
    mask[8, 8] = True
    levels = mask_levels(mask)
    assert all(level.any() for level in levels)
    assert levels[0].shape == (1, 1)
    assert halve_mask(mask).shape == (5, 5)
