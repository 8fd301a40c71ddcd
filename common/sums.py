"""numpy's summation orders in numba, for compiled kernels that must give numpy's bits.

numpy sums a contiguous run of float64 pairwise: a block of at most 128 in 8 lanes, a longer
run as the sum of its halves (the first a multiple of 8 long). A compiled kernel that sums the
same values in the same order gets the same result to the last bit, so a kernel checked
against its numpy reference can be checked for equality, not closeness.

Imported by the compiled kernels only (it imports numba).
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["pairwise_sum"]


@numba.njit(cache=True, nogil=True)
def pairwise_sum(values: np.ndarray, start: int, n: int) -> float:
    """``values[start:start + n].sum()`` as numpy sums it, the same bits.

    The recursion is unrolled onto a stack (numba's on-disk cache cannot hold a recursive
    function).
    """
    if n <= 128:
        return _block_sum(values, start, n)
    depth = 64
    starts = np.empty(depth, dtype=np.int64)
    lengths = np.empty(depth, dtype=np.int64)
    phase = np.zeros(depth, dtype=np.int64)  # 0: go left, 1: go right, 2: add the halves
    left = np.empty(depth)
    right = np.empty(depth)
    starts[0], lengths[0], phase[0] = start, n, 0
    top = 0
    while True:
        n_top = lengths[top]
        if n_top <= 128 or phase[top] == 2:
            if n_top <= 128:
                value = _block_sum(values, starts[top], n_top)
            else:
                value = left[top] + right[top]
            if top == 0:
                return value
            top -= 1
            if phase[top] == 1:
                left[top] = value
            else:
                right[top] = value
            continue
        half = n_top // 2
        half -= half % 8
        if phase[top] == 0:
            phase[top] = 1
            child_start, child_n = starts[top], half
        else:
            phase[top] = 2
            child_start, child_n = starts[top] + half, n_top - half
        top += 1
        starts[top], lengths[top], phase[top] = child_start, child_n, 0


@numba.njit(cache=True, nogil=True)
def _block_sum(values: np.ndarray, start: int, n: int) -> float:
    """The numpy sum of at most 128 values: 8 lanes, then the rest one by one."""
    if n < 8:
        total = -0.0
        for i in range(n):
            total += values[start + i]
        return total
    lanes = values[start : start + 8].copy()
    i = 8
    while i < n - n % 8:
        for j in range(8):
            lanes[j] += values[start + i + j]
        i += 8
    total = ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) + (
        (lanes[4] + lanes[5]) + (lanes[6] + lanes[7])
    )
    while i < n:
        total += values[start + i]
        i += 1
    return total
