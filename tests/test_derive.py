import numpy as np
import pytest

from relume.derive import normals_albedo, trim_counts
from relume.fit import luminance
from relume.synth import light_directions, make_coin, render_coin


def angular_error(a, b, mask):
    cos = np.clip((a * b).sum(axis=2), -1, 1)
    return np.degrees(np.arccos(cos))[mask]


def stack_of(coin, lights, shadows):
    return np.stack([render_coin(coin, l, shadows) for l in lights]).astype(np.float32)


@pytest.fixture(scope="module")
def coin():
    return make_coin(128)


def test_trim_counts_keep_at_least_three():
    assert trim_counts(49) == (9, 14)
    for n in range(3, 10):
        dark, bright = trim_counts(n)
        assert n - dark - bright >= 3


def test_normals_of_a_lambertian_coin(coin):
    lambertian = type(coin)(coin.height, coin.normals, coin.albedo, coin.specular * 0, coin.shininess, coin.mask)
    lights = light_directions(36, "dome")
    band = stack_of(lambertian, lights, shadows=False)
    normal, albedo = normals_albedo(luminance(band), band.mean(axis=0), lights)
    err = angular_error(normal, coin.normals, coin.mask)
    assert err.mean() < 1.0
    albedo_err = np.abs(albedo - coin.albedo)[coin.mask]
    assert np.median(albedo_err) < 0.005 and np.percentile(albedo_err, 95) < 0.03


def test_trimming_keeps_shadows_and_highlights_from_bending_normals(coin, monkeypatch):
    lights = light_directions(49, "dome")
    band = stack_of(coin, lights, shadows=True)
    trimmed, _ = normals_albedo(luminance(band), band.mean(axis=0), lights)
    import relume.derive as derive
    monkeypatch.setattr(derive, "DARK_FRACTION", 0.0)
    monkeypatch.setattr(derive, "BRIGHT_FRACTION", 0.0)
    plain, _ = normals_albedo(luminance(band), band.mean(axis=0), lights)
    e_trim = angular_error(trimmed, coin.normals, coin.mask).mean()
    e_plain = angular_error(plain, coin.normals, coin.mask).mean()
    assert e_trim < 0.7 * e_plain
    assert e_trim < 1.5


def test_black_pixels_get_an_upright_normal_and_zero_albedo():
    lights = light_directions(12, "dome")
    y = np.zeros((12, 2, 2), np.float32)
    normal, albedo = normals_albedo(y, np.zeros((2, 2, 3), np.float32), lights)
    np.testing.assert_array_equal(normal, np.broadcast_to([0, 0, 1], (2, 2, 3)))
    assert np.all(albedo == 0)
