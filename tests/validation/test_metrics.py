"""Estimator metrics on hand-made cases."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from validation.compare.metrics import (
    EstimatorRun,
    landing_score,
    rmse,
    stage_confusion,
    swaps_per_100_scans,
)


def test_rmse_is_of_vector_norms() -> None:
    assert rmse(np.array([[3.0, 4.0], [0.0, 0.0]])) == pytest.approx(np.sqrt(12.5))
    assert np.isnan(rmse(np.zeros((0, 2))))


def test_landings_match_once_within_the_window_on_the_same_foot() -> None:
    truth = [(1.0, "left"), (1.5, "right"), (2.0, "left")]
    estimated = [(1.03, "left"), (1.04, "left"), (1.62, "right"), (1.98, "right"), (2.05, "left")]
    score = landing_score(estimated, truth, window_s=0.1)
    np.testing.assert_allclose(sorted(score.latencies_s), [0.03, 0.05])
    assert score.precision == pytest.approx(2 / 5)
    assert score.recall == pytest.approx(2 / 3)
    # Which estimate went with which heel strike: the first left one, then the last.
    assert sorted(score.matches) == [(0, 0), (4, 2)]


def test_stage_confusion_counts_true_rows_and_estimated_columns() -> None:
    matrix = stage_confusion(np.array([1, 1, 2, 0]), np.array([1, 2, 2, 0]))
    assert matrix[1, 1] == 1 and matrix[1, 2] == 1 and matrix[2, 2] == 1 and matrix[0, 0] == 1
    assert matrix.sum() == 4


def _run(
    left: np.ndarray, right: np.ndarray, true_left: np.ndarray, true_right: np.ndarray
) -> EstimatorRun:
    n = len(left)
    empty = np.zeros((n, 2))
    return EstimatorRun(
        time_s=np.arange(n, dtype=float),
        position={"left": left, "right": right},
        velocity={"left": empty, "right": empty},
        covariance={"left": np.tile(np.eye(4), (n, 1, 1)), "right": np.tile(np.eye(4), (n, 1, 1))},
        hidden={"left": np.zeros(n, bool), "right": np.zeros(n, bool)},
        nis={"left": np.zeros(n), "right": np.zeros(n)},
        stage=np.zeros(n, int),
        true_position={"left": true_left, "right": true_right},
        true_velocity={"left": empty, "right": empty},
        true_stage=np.zeros(n, int),
        scans=n,
    )


def test_swaps_count_flips_into_the_wrong_assignment() -> None:
    true_left = np.tile([0.0, 0.1], (10, 1))
    true_right = np.tile([0.0, -0.1], (10, 1))
    left, right = true_left.copy(), true_right.copy()
    left[3:6], right[3:6] = true_right[3:6], true_left[3:6]  # swapped for three scans, once
    assert swaps_per_100_scans(_run(left, right, true_left, true_right)) == pytest.approx(10.0)
    assert swaps_per_100_scans(_run(true_left, true_right, true_left, true_right)) == 0.0


def test_ankle_errors_split_by_measurement_and_by_the_cut() -> None:
    true_left = np.tile([0.0, 0.1], (4, 1))
    true_right = np.tile([0.0, -0.1], (4, 1))
    run = _run(true_left + np.array([0.05, 0.0]), true_right, true_left, true_right)
    assert len(run.ankle_errors("left")) == 0  # ankles not scored
    hidden = {"left": np.array([True, False, False, True]), "right": np.zeros(4, bool)}
    ankle = {"left": true_left + np.array([0.02, 0.0]), "right": true_right.copy()}
    run = dataclasses.replace(
        run, hidden=hidden, ankle=ankle, true_ankle={"left": true_left, "right": true_right}
    )
    np.testing.assert_allclose(run.ankle_errors("left", "hidden"), [[0.02, 0.0]] * 2)
    assert len(run.ankle_errors("left", "visible")) == 2 and len(run.ankle_errors("left")) == 4
    np.testing.assert_allclose(run.ankle_errors("left", through_cut=False), [[0.05, 0.0]] * 4)


def test_landings_are_scored_after_the_first_step_apart() -> None:
    from validation.compare.estimator import summarise

    run = _run(*(np.zeros((10, 2)) for _ in range(4)))
    run = dataclasses.replace(
        run,
        landings=[(3.0, "left"), (5.02, "right"), (7.5, "left")],
        reported_s=[3.1, 5.1, 7.6],
        heel_strikes=[(1.0, "right"), (3.0, "left"), (5.0, "right"), (7.0, "left")],
        first_heel_strike_s=1.0,
    )
    figures = summarise([run])
    assert figures["landing_recall"] == pytest.approx(2 / 4)
    assert figures["landing_precision"] == pytest.approx(2 / 3)
    # Without the first heel strike (the start from standing): 2 of 3 found.
    assert figures["steady_landing_recall"] == pytest.approx(2 / 3)
    assert figures["steady_landing_precision"] == pytest.approx(2 / 3)
    # The scans end at 9 s (ten rows, 1 s apart): the heel strike at 7 s, missed, is followed
    # for 2 s and scored; moved to 8.8 s, only 0.2 s before the end, it is left out, and so is
    # a landing dated there.
    assert figures["followed_landing_recall"] == pytest.approx(2 / 4)
    late = dataclasses.replace(
        run,
        landings=[(3.0, "left"), (5.02, "right"), (8.8, "left")],
        heel_strikes=[(1.0, "right"), (3.0, "left"), (5.0, "right"), (8.8, "left")],
    )
    figures = summarise([late])
    assert figures["landing_recall"] == pytest.approx(3 / 4)
    assert figures["followed_landing_recall"] == pytest.approx(2 / 3)
    assert figures["followed_landing_precision"] == pytest.approx(2 / 2)
