"""numpy's summation order in the compiled kernels (common.sums)."""

from __future__ import annotations

import numpy as np

from common.sums import pairwise_sum


def test_pairwise_sum_is_numpys_sum_to_the_bit(rng: np.random.Generator) -> None:
    # Across the block (128) and lane (8) boundaries, and with a start inside the array.
    for n in [*range(0, 300), 1000, 1023, 4097, 70001]:
        values = rng.normal(size=n + 5) * 10.0 ** rng.integers(-3, 4, n + 5)
        assert pairwise_sum(values, 5, n) == values[5:].sum(), n


def test_pairwise_sum_differs_from_summing_in_order(rng: np.random.Generator) -> None:
    # The order matters: a plain running sum gives other bits for most long runs.
    values = rng.normal(size=(50, 1000))
    running = [float(np.cumsum(row)[-1]) for row in values]
    assert sum(pairwise_sum(row, 0, 1000) != r for row, r in zip(values, running, strict=True)) > 10
