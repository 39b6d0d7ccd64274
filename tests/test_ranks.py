import numpy as np
import pytest

from relume.core.scratch import Scratch
from relume.fit import ranks
from relume.fit.ranks import rank_values


@pytest.mark.parametrize("n", [1, 2, 3, 7, 12, 33, 49, 64, 65, 200, 201, 260])
def test_rank_values_are_those_of_each_pixels_sorted_samples(n):
    # both ways of ranking: the network up to NETWORK_SAMPLES, OpenCV's sort past it
    rng = np.random.default_rng(n)
    samples = rng.integers(0, 256, (n, 300), dtype=np.uint8)
    samples[:, :100] //= 64  # many ties
    before = samples.copy()
    wanted = sorted({0, n // 5, n // 2, n - 1 - int(0.3 * n), n - 1})
    expected = np.sort(samples, axis=0)[wanted]
    np.testing.assert_array_equal(np.stack(rank_values(samples, wanted)), expected)
    np.testing.assert_array_equal(samples, before)


def test_the_network_and_the_sort_give_the_same_ranks_whichever_serves(monkeypatch):
    samples = np.random.default_rng(2).integers(0, 256, (260, 50), dtype=np.uint8)
    expected = np.sort(samples, axis=0)[[52, 181]]
    for limit in (1000, 2):
        monkeypatch.setattr(ranks, "NETWORK_SAMPLES", limit)
        np.testing.assert_array_equal(np.stack(rank_values(samples, (52, 181))), expected)


def test_ranks_come_back_in_the_order_asked_from_the_scratch_buffers():
    samples = np.random.default_rng(1).integers(0, 256, (49, 40), dtype=np.uint8)
    scratch = Scratch()
    high, low = rank_values(samples, (34, 9), scratch)
    ordered = np.sort(samples, axis=0)
    np.testing.assert_array_equal(high, ordered[34])
    np.testing.assert_array_equal(low, ordered[9])
    assert np.shares_memory(high, scratch.get("network", (50, 40), np.uint8))
