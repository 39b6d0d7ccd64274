import numpy as np
import pytest

from relume.fit.ranks import rank_values


@pytest.mark.parametrize("n", [1, 2, 3, 7, 12, 33, 49, 64, 65, 260])
def test_rank_values_are_those_of_each_pixels_sorted_samples(n):
    rng = np.random.default_rng(n)
    samples = rng.integers(0, 256, (n, 300), dtype=np.uint8)
    samples[:, :100] //= 64  # many ties
    before = samples.copy()
    ranks = sorted({0, n // 5, n // 2, n - 1 - int(0.3 * n), n - 1})
    expected = np.sort(samples, axis=0)[ranks]
    got = rank_values(samples, ranks)
    np.testing.assert_array_equal(np.stack(got), expected)
    np.testing.assert_array_equal(samples, before)


def test_ranks_come_back_in_the_order_asked_and_from_a_given_buffer():
    samples = np.random.default_rng(1).integers(0, 256, (49, 40), dtype=np.uint8)
    buffer = np.empty((50, 40), np.uint8)
    high, low = rank_values(samples, (34, 9), buffer)
    ordered = np.sort(samples, axis=0)
    np.testing.assert_array_equal(high, ordered[34])
    np.testing.assert_array_equal(low, ordered[9])
    assert np.shares_memory(high, buffer)
