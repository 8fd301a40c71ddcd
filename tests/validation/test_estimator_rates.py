"""The estimator report's rate sweep: the same walk, the laser's rate alone changed."""

from __future__ import annotations

import numpy as np
import pytest

from validation.compare.estimator import (
    VARIANTS,
    run_estimator_rates,
    run_estimator_trial,
    sample_trials,
)


def test_the_lasers_own_rate_gives_the_main_runs_and_half_the_rate_half_the_scans() -> None:
    trial = sample_trials(1, np.random.default_rng(0))[0]  # the seed's Fig. 4a walk, 75 Hz
    walk, runs = run_estimator_trial(trial)
    again = run_estimator_rates(trial, walk, [75.0, 37.5])
    assert list(again) == [75.0, 37.5] and set(again[37.5]) == set(VARIANTS)
    for name in VARIANTS:  # the same scans: the same pose, noise seed and scan times
        assert again[75.0][name].landings == runs[name].landings
        np.testing.assert_array_equal(again[75.0][name].time_s, runs[name].time_s)
    full, half = runs["change landing rule"], again[37.5]["change landing rule"]
    assert abs(half.scans - full.scans / 2) <= 1
    steps = np.diff(half.time_s) * 37.5  # tracked scans are whole scan periods apart
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)
    with pytest.raises(ValueError, match=r"rate must be in \[5, 100\] Hz, got 150"):
        run_estimator_rates(trial, walk, [37.5, 150.0])
