"""Order statistics of each pixel's samples, by a pruned sorting network.

The trimmed photometric stereo needs two ranks of each pixel's N samples,
not a sort. A sorting network is a fixed list of compare-exchanges, so it
runs on whole rows of pixels at once (one ``np.minimum``/``np.maximum`` each,
in the stack's own (N, P) layout); pruned to the comparators that reach the
two ranks wanted, it costs about a sixth of sorting each pixel's 49 bytes with
OpenCV, and about two thirds at 260.
"""

import functools

import numpy as np


def rank_values(samples, ranks, scratch=None):
    """Values at ``ranks`` of each pixel's samples in ascending order.

    samples: (N, P) array, N samples of P pixels (left unchanged).
    ranks: indices in 0..N-1. Returns a list of (P,) arrays, one per rank, in
    the order given (views of a working copy, valid until the next call with
    the same ``scratch`` buffer).
    """
    n, p = samples.shape
    work = np.empty((n + 1, p), samples.dtype) if scratch is None else scratch
    np.copyto(work[:n], samples)
    rows, spare = list(work[:n]), work[n]
    for a, b, low, high in _plan(n, tuple(ranks)):
        if low and high:
            smaller = np.minimum(rows[a], rows[b], out=spare)
            np.maximum(rows[a], rows[b], out=rows[b])
            spare, rows[a] = rows[a], smaller  # swap the rows' buffers rather than copy
        elif low:
            np.minimum(rows[a], rows[b], out=rows[a])
        else:
            np.maximum(rows[a], rows[b], out=rows[b])
    return [rows[r] for r in ranks]


@functools.lru_cache(maxsize=None)
def _plan(n, ranks):
    """[(a, b, keep the min at a, keep the max at b)]: Batcher's odd-even merge sort of n
    wires, pruned backwards to the comparators whose outputs reach ``ranks``."""
    needed, plan = set(ranks), []
    for a, b in reversed(_odd_even_merge(n)):
        low, high = a in needed, b in needed
        if low or high:
            plan.append((a, b, low, high))
            needed |= {a, b}
    return plan[::-1]


def _odd_even_merge(n):
    """Comparators (a, b), a < b, of Batcher's network for the next power of two
    above n, less those that touch a wire past n (padding that sorts last)."""
    size = 1 << max(0, (n - 1).bit_length())
    out, p = [], 1
    while p < size:
        k = p
        while k >= 1:
            for j in range(k % p, size - k, 2 * k):
                for i in range(min(k, size - j - k)):
                    if (i + j) // (2 * p) == (i + j + k) // (2 * p):
                        out.append((i + j, i + j + k))
            k //= 2
        p *= 2
    return [(a, b) for a, b in out if b < n]
