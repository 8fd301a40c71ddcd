"""Stage rules: eq. 19 as written and in general, idling, landings, learned T_i and d."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.gait import AccelerationForm, seed_acceleration_magnitude
from estimation.kalman import LegPhase
from estimation.stage import (
    StageEstimator,
    StageParameters,
    side_by_eq19,
    side_by_walking_direction,
)


def test_eq19_reads_right_and_left_from_the_robot_for_a_pedestrian_facing_it() -> None:
    # Robot at the origin heading +x; pedestrian ahead walking towards it (-x); its right is +y.
    support = np.array([3.0, 0.0])
    assert side_by_eq19(np.array([3.3, 0.1]), support, robot_yaw_rad=0.0) == "right"
    assert side_by_eq19(np.array([2.7, -0.1]), support, robot_yaw_rad=0.0) == "left"
    walking = np.array([-1.0, 0.0])
    assert side_by_walking_direction(np.array([3.3, 0.1]), support, walking) == "right"
    assert side_by_walking_direction(np.array([2.7, -0.1]), support, walking) == "left"
    # The general form also holds for a pedestrian walking away, where eq. 19 flips.
    away = np.array([1.0, 0.0])
    assert side_by_walking_direction(np.array([3.3, 0.1]), support, away) == "left"
    assert side_by_eq19(np.array([3.3, 0.1]), support, robot_yaw_rad=0.0) == "right"


def _walk_states(
    estimator: StageEstimator,
    period: float = 1.2,
    stride: float = 1.2,
    dt: float = 1 / 75,
    seen: list[dict[str, np.ndarray]] | None = None,
) -> list:
    """A synthetic walk: each foot swings for 0.45 s with a sine speed profile, in turn."""
    swing = 0.45
    positions = {"left": np.array([0.0, 0.05]), "right": np.array([-stride / 2, -0.05])}
    states = []
    for k in range(int(4 * period / dt)):
        t = k * dt
        phase = (t % period) / period
        moving, start = ("right", 0.0) if phase < 0.5 else ("left", 0.5)
        local = (phase - start) * period
        velocities = {side: np.zeros(2) for side in positions}
        if local < swing:
            speed = stride / swing * (math.pi / 2) * math.sin(math.pi * local / swing)
            velocities[moving] = np.array([speed, 0.0])
            positions[moving] = positions[moving] + velocities[moving] * dt
        if seen is not None:
            seen.append({side: p.copy() for side, p in positions.items()})
        states.append(estimator.update(t, dict(positions), velocities, np.array([1.0, 0.0])))
    return states


def test_landings_are_found_and_the_gait_is_learned() -> None:
    estimator = StageEstimator(StageParameters(v_min_mps=0.6))
    states = _walk_states(estimator)
    landings = [s.landing for s in states if s.landing is not None]
    assert [landing.side for landing in landings[:4]] == ["right", "left", "right", "left"]
    idle, stride, cycle = estimator.learned()
    assert idle == pytest.approx(0.45, abs=0.08)  # speed above 0.6 m/s: most of the swing
    assert stride == pytest.approx(1.2, rel=0.05)
    assert cycle == pytest.approx(1.2, rel=0.02)
    final = states[-1]
    assert final.a_ave_mps2 == pytest.approx(
        seed_acceleration_magnitude(stride, idle, AccelerationForm.SEED)
    )


def test_stages_follow_the_seeds_numbering() -> None:
    """Stage 1/3: the idling foot behind the supporting one; 2/4: past it (right, then left)."""
    seen: list[dict[str, np.ndarray]] = []
    states = _walk_states(StageEstimator(), seen=seen)
    assert {1, 2, 3, 4, 0} <= {s.stage for s in states}
    for state, positions in zip(states, seen, strict=True):
        if state.idling is None:
            continue
        other = "left" if state.idling == "right" else "right"
        behind = positions[state.idling][0] < positions[other][0]
        first = 1 if state.idling == "right" else 3
        assert state.stage == (first if behind else first + 1)
    assert all(s.seed_stage in (1, 2, 3, 4) for s in states)


def test_phase_switches_from_accelerating_to_decelerating_halfway_through_the_swing() -> None:
    estimator = StageEstimator()
    states = _walk_states(estimator)
    state = next(s for s in states if s.idling == "right" and s.liftoff_s is not None)
    t0 = state.liftoff_s
    assert state.phase("right", t0 + 0.1 * state.idle_time_s) is LegPhase.ACCELERATING
    assert state.phase("right", t0 + 0.7 * state.idle_time_s) is LegPhase.DECELERATING
    assert state.phase("right", t0 + 1.5 * state.idle_time_s) is LegPhase.SUPPORTING
    assert state.phase("left", t0) is LegPhase.SUPPORTING


def _paused_swing(parameters: StageParameters) -> list:
    """A right swing at 1.5 m/s with a one-scan dip to 0.3 m/s, 0.23 s after lift-off."""
    estimator = StageEstimator(parameters)
    dt = 1 / 75
    positions = {"left": np.array([0.3, 0.05]), "right": np.array([-0.3, -0.05])}
    landings = []
    for k in range(60):
        t = k * dt
        speed = 0.0 if k < 5 or k >= 40 else (0.3 if k == 22 else 1.5)
        velocities = {"left": np.zeros(2), "right": np.array([speed, 0.0])}
        positions["right"] = positions["right"] + velocities["right"] * dt
        state = estimator.update(t, dict(positions), velocities, np.array([1.0, 0.0]))
        if state.landing is not None:
            landings.append(round(state.landing.time_s / dt))
    return landings


def test_the_seeds_rule_lands_at_the_first_slow_scan_and_a_longer_rule_waits() -> None:
    # The seed's rule (one scan below v_min) takes the mid-swing dip at scan 22 for the
    # landing; three scans ride it out and land once, at the real stop: scan 39, where the
    # foot's position last changed (the stillness rule dates it there).
    assert _paused_swing(StageParameters())[0] == 22
    assert _paused_swing(StageParameters(slow_scans=3)) == [39]
