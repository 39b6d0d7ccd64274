import numpy as np

from relume.face.quantise import CANDIDATES, choose_ranges, dequantise, quantise


def test_round_trip_is_within_half_a_step_inside_the_range():
    values = np.linspace(-0.7, 2.3, 1001, dtype=np.float32)[:, None]
    scale, bias, rms = choose_ranges(values)
    back = dequantise(quantise(values, scale, bias), scale, bias)
    inside = (values >= bias[0]) & (values <= bias[0] + scale[0])
    assert np.abs(back - values)[inside].max() <= scale[0] / 255 / 2 + 1e-6
    assert rms[0] < scale[0] / 255


def measured_rms(values, scale, bias):
    return np.sqrt(np.mean((dequantise(quantise(values, scale, bias), scale, bias) - values) ** 2))


def test_the_chosen_range_measures_best_of_the_candidates():
    rng = np.random.default_rng(0)
    heavy = rng.standard_t(2, 50_000).astype(np.float32) * 0.05  # long tails
    skewed = rng.exponential(0.1, 50_000).astype(np.float32)
    values = np.stack([heavy, skewed], axis=1)
    scale, bias, rms = choose_ranges(values)
    for p in range(2):
        v = values[:, p]
        assert abs(measured_rms(v, scale[p], bias[p]) - rms[p]) < 1e-7
        for lo, hi in CANDIDATES:
            a, b = np.percentile(v, [lo, hi])
            assert rms[p] <= measured_rms(v, b - a, a) + 1e-7


def test_min_max_is_kept_when_clipping_costs_more():
    values = np.concatenate([np.zeros(5000), np.ones(5000)])[:, None].astype(np.float32)
    scale, bias, _ = choose_ranges(values)
    assert bias[0] == 0 and scale[0] == 1


def test_constant_planes_quantise_without_dividing_by_zero():
    values = np.full((100, 2), 0.25, np.float32)
    scale, bias, rms = choose_ranges(values)
    assert np.all(scale == 0) and np.all(rms == 0)
    np.testing.assert_array_equal(dequantise(quantise(values, scale, bias), scale, bias), values)
