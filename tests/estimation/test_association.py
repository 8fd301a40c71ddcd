"""The global gated assignment against brute force, the independent reference."""

from __future__ import annotations

from itertools import product

import numpy as np
import pytest

from estimation.association import CHI2_2DOF_99, assign


def _brute_force(cost: np.ndarray, gate: float) -> float:
    rows, columns = cost.shape
    best = gate * rows
    for choice in product([None, *range(columns)], repeat=rows):
        taken = [c for c in choice if c is not None]
        if len(taken) != len(set(taken)):
            continue
        total = sum(gate if c is None else cost[r, c] for r, c in enumerate(choice))
        if all(c is None or cost[r, c] <= gate for r, c in enumerate(choice)):
            best = min(best, total)
    return best


@pytest.mark.parametrize("seed", range(40))
def test_assign_finds_the_least_total_cost_that_brute_force_finds(seed: int) -> None:
    rng = np.random.default_rng(seed)
    rows, columns = rng.integers(1, 5), rng.integers(0, 5)
    cost = rng.uniform(0, 2 * CHI2_2DOF_99, size=(rows, columns))
    cost[rng.random(cost.shape) < 0.2] = np.inf
    chosen = assign(cost, CHI2_2DOF_99)
    taken = [c for c in chosen if c is not None]
    assert len(taken) == len(set(taken))
    assert all(c is None or cost[r, c] <= CHI2_2DOF_99 for r, c in enumerate(chosen))
    total = sum(CHI2_2DOF_99 if c is None else cost[r, c] for r, c in enumerate(chosen))
    assert total == pytest.approx(_brute_force(cost, CHI2_2DOF_99), abs=1e-9)


def test_assign_with_no_candidates_leaves_every_leg_unassigned() -> None:
    assert assign(np.zeros((3, 0)), CHI2_2DOF_99) == [None, None, None]
    assert assign(np.zeros((0, 2)), CHI2_2DOF_99) == []
