"""Order statistics of each pixel's samples, by a pruned sorting network.

The trimmed photometric stereo needs two ranks of each pixel's N samples,
not a sort. A sorting network is a fixed list of compare-exchanges, so it
runs on whole rows of pixels at once (one ``np.minimum``/``np.maximum`` each,
in the stack's own (N, P) layout); pruned to the comparators that reach the
ranks wanted, it finds the photometric stereo's two in a tenth to a quarter of
the time OpenCV takes to sort each pixel's 36-81 bytes, and half at 160. Its
comparators grow as N log^2 N, each a numpy call, so past NETWORK_SAMPLES the
sort is as fast on the bands a build works on (260 samples of 5,000-10,000
pixels: 1,300-2,200 ns a pixel against 1,400).
"""

import functools

import cv2
import numpy as np

from ..core.scratch import Scratch

NETWORK_SAMPLES = 200


def rank_values(samples, ranks, scratch=None):
    """Values at ``ranks`` of each pixel's samples in ascending order.

    samples: (N, P) uint8, N samples of P pixels (left unchanged).
    ranks: indices in 0..N-1. Returns a list of (P,) arrays, one per rank, in
    the order given, views of ``scratch``'s buffers (valid until its next use).
    """
    n, p = samples.shape
    scratch = scratch or Scratch()
    if n > NETWORK_SAMPLES:
        pixels = cv2.transpose(samples, dst=scratch.get("pixels", (p, n), np.uint8))
        ranked = cv2.sort(pixels, cv2.SORT_EVERY_ROW | cv2.SORT_ASCENDING, dst=scratch.get("ranked", (p, n), np.uint8))
        return [ranked[:, r] for r in ranks]
    work = scratch.get("network", (n + 1, p), np.uint8)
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
    """Comparators (a, b), a < b, of Batcher's network for the least power of two
    not below n, less those that touch a wire past n (padding that sorts last)."""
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
