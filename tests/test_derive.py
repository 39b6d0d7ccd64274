import numpy as np
import pytest

from relume.fit.derive import band_surface, colour_albedo, light_table, luminance_bytes, surface, trim_counts
from relume.core.encoding import from_linear
from relume.fit.solve import LUMA
from relume.core.lights import light_directions
from relume.synth.stack import make_coin, render_coin


def angular_error(a, b, mask):
    cos = np.clip((a * b).sum(axis=2), -1, 1)
    return np.degrees(np.arccos(cos))[mask]


def stack_of(coin, lights, shadows):
    return np.stack([render_coin(coin, l, shadows) for l in lights]).astype(np.float32)


def derive(band, lights, encoding="linear"):
    normal, albedo_y = band_surface(band, 1.0, encoding, lights)
    return normal, colour_albedo(albedo_y, band.mean(axis=0), encoding)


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
    normal, albedo = derive(band, lights)
    err = angular_error(normal, coin.normals, coin.mask)
    assert err.mean() < 1.0
    albedo_err = np.abs(albedo - coin.albedo)[coin.mask]
    assert np.median(albedo_err) < 0.005 and np.percentile(albedo_err, 95) < 0.03


def test_trimming_keeps_shadows_and_highlights_from_bending_normals(coin, monkeypatch):
    lights = light_directions(49, "dome")
    band = stack_of(coin, lights, shadows=True)
    trimmed, _ = derive(band, lights)
    import relume.fit.derive as module
    monkeypatch.setattr(module, "DARK_FRACTION", 0.0)
    monkeypatch.setattr(module, "BRIGHT_FRACTION", 0.0)
    plain, _ = derive(band, lights)
    e_trim = angular_error(trimmed, coin.normals, coin.mask).mean()
    e_plain = angular_error(plain, coin.normals, coin.mask).mean()
    assert e_trim < 0.7 * e_plain
    assert e_trim < 1.5


def test_black_pixels_get_an_upright_normal_and_zero_albedo():
    lights = light_directions(12, "dome")
    normal, albedo = derive(np.zeros((12, 2, 2, 3), np.float32), lights)
    np.testing.assert_array_equal(normal, np.broadcast_to([0, 0, 1], (2, 2, 3)))
    assert np.all(albedo == 0)


def test_bytes_from_an_8_bit_band_match_the_float_luminance():
    rng = np.random.default_rng(0)
    band = rng.integers(0, 256, (5, 4, 6, 3), dtype=np.uint8)
    y8, step = luminance_bytes(band, 255.0)
    np.testing.assert_allclose(y8 * step, band.astype(np.float32) / 255 @ LUMA, atol=0.5 / 255 + 1e-6)


def test_16_bit_bytes_keep_the_scale():
    band = np.full((3, 1, 2, 3), 30000, np.uint16)
    y8, step = luminance_bytes(band, 65535.0)
    np.testing.assert_allclose(y8 * step, 30000 / 65535, rtol=1e-6)


def test_hdr_luminance_keeps_its_scale():
    lights = light_directions(20, "dome")
    normal = np.float32([0.3, -0.2, 0.93])
    normal /= np.linalg.norm(normal)
    shade = np.clip(lights @ normal, 0, None).astype(np.float32)
    band = (40.0 * shade)[:, None, None, None] * np.ones((1, 2, 2, 3), np.float32)  # albedo 40, HDR
    n, albedo = derive(band, lights)
    assert np.degrees(np.arccos(np.clip(n[0, 0] @ normal, -1, 1))) < 1.0
    np.testing.assert_allclose(albedo[0, 0], 40.0, rtol=0.02)


def test_srgb_stacks_are_linearised_for_the_normals(coin):
    lambertian = type(coin)(coin.height, coin.normals, coin.albedo, coin.specular * 0, coin.shininess, coin.mask)
    lights = light_directions(36, "dome")
    linear = stack_of(lambertian, lights, shadows=False)
    encoded = np.rint(from_linear(linear, "srgb") * 255).astype(np.uint8)
    y8, step = luminance_bytes(encoded, 255.0)
    right, albedo_y = surface(y8, light_table(step, "srgb"), lights)
    wrong, _ = surface(y8, light_table(step, "linear"), lights)
    e_right = angular_error(right, coin.normals, coin.mask).mean()
    e_wrong = angular_error(wrong, coin.normals, coin.mask).mean()
    assert e_right < 1.5 and e_right < 0.5 * e_wrong
    albedo = colour_albedo(albedo_y, encoded.mean(axis=0) / 255.0, "srgb")  # stored like the stack: encoded
    target = from_linear(coin.albedo, "srgb")
    assert np.median(np.abs(albedo - target)[coin.mask]) < 0.03


@pytest.mark.parametrize("n", [12, 49, 260])
def test_surface_solves_each_pixels_trimmed_samples_as_written_out_by_hand(n):
    # ties at both trim ranks (bytes from a few levels) and a band that is a strided view of its stack, as
    # the build's lower third is: every kept sample counts, ties with the cut kept together
    rng = np.random.default_rng(n)
    lights = light_directions(n)
    stack = (rng.integers(0, 12, (n, 9, 7)) * 21).astype(np.uint8)
    y8 = stack[:, 2:]
    table = light_table(1.0 / 255, "srgb")
    normal, albedo = surface(y8, table, lights)
    dark, bright = trim_counts(n)
    for r, c in np.ndindex(y8.shape[1:]):
        samples = y8[:, r, c]
        ranked = np.sort(samples)
        kept = (samples >= ranked[dark]) & (samples <= ranked[n - 1 - bright])
        used = lights[kept].astype(np.float64)
        g = np.linalg.solve(used.T @ used, used.T @ table[samples[kept]].astype(np.float64))
        assert albedo[r, c] == pytest.approx(np.linalg.norm(g), rel=1e-4)
        assert np.abs(normal[r, c] - g / np.linalg.norm(g)).max() < 1e-4
