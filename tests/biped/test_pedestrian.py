"""The reactive pedestrian: decisions only at landings, the side rules, the dance."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.pedestrian.reactive import (
    LEFT,
    RIGHT,
    PedestrianParameters,
    ReactivePedestrian,
    RobotSighting,
    closest_approach,
)
from biped.swing import SwingCache
from biped.walk import Walker

DT = 1 / 75
FOLLOW_S = 1.6
"""When the following robot of the dance test starts sliding [s]."""
Robot = Callable[[float], tuple[np.ndarray, np.ndarray, float]]
"""The robot's (position, velocity, turn rate) in the world at a time."""


def _standing(t: float) -> tuple[np.ndarray, np.ndarray, float]:
    return np.zeros(2), np.zeros(2), 0.0


def _walk(
    human: HumanModel,
    cache: SwingCache,
    robot: Robot,
    parameters: PedestrianParameters,
    *,
    duration_s: float = 3.0,
    seed: int = 1,
) -> tuple[ReactivePedestrian, np.ndarray]:
    """A pedestrian 5 m ahead of the origin walking at it (-x), and its q at each scan."""
    walker = Walker(human, GaitParameters.normal(1.75), cache=cache)
    pedestrian = ReactivePedestrian(
        walker, parameters, np.random.default_rng(seed), origin_xy=(5.0, 0.0), heading_rad=math.pi
    )
    rows = []
    for k in range(round(duration_s / DT)):
        t = k * DT
        xy, velocity, turn_rate = robot(t)
        pedestrian.see(RobotSighting(t, xy, velocity, turn_rate))
        rows.append(pedestrian.configuration(t))
    return pedestrian, np.array(rows)


def test_closest_approach_matches_the_hand_computation() -> None:
    # Relative position (4, 1), relative velocity (-2, 0): closest at t = 2 s, 1 m to the side.
    t, at = closest_approach(np.array([4.0, 1.0]), np.array([-2.0, 0.0]), 10.0)
    assert t == pytest.approx(2.0)
    np.testing.assert_allclose(at, [0.0, 1.0])
    t, _ = closest_approach(np.array([4.0, 1.0]), np.array([-2.0, 0.0]), 1.5)
    assert t == 1.5  # clamped to the horizon
    t, _ = closest_approach(np.array([4.0, 1.0]), np.array([2.0, 0.0]), 10.0)
    assert t == 0.0  # moving apart


def test_the_plan_changes_only_after_landings_at_toe_off(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    t0 = 1.2

    def swerving(t: float) -> tuple[np.ndarray, np.ndarray, float]:
        if t < t0:
            return np.zeros(2), np.zeros(2), 0.0
        # Rolling towards the walker and turning left (+y), from t0 on.
        return np.array([0.3 * (t - t0), 0.0]), np.array([0.3, 0.0]), 0.6

    # Calm: its right; moved: left. Without yielding, which shortens a step at a landing
    # (tested in test_steering.py), every decision that depends on the robot is a toe-off's.
    parameters = PedestrianParameters(p_comply=1.0, p_right=1.0, yield_time_s=0.0)
    _, q_calm = _walk(human, swing_cache, _standing, parameters)
    moved, q_moved = _walk(human, swing_cache, swerving, parameters)
    toe_offs = [e.time_s for e in moved.walk.events if e.kind == "toe_off"]
    strikes = [e.time_s for e in moved.walk.events if e.kind == "heel_strike"]
    first_toe_off_after = min(s for s in toe_offs if s >= t0)
    same = int(first_toe_off_after / DT)
    # Until the first toe-off after the robot moved, the walks are the same to the bit: the
    # swing under way when it moved, and the double support after it, are not changed.
    assert q_calm[:same].tobytes() == q_moved[:same].tobytes()
    assert not np.allclose(q_calm[same + 20 :], q_moved[same + 20 :])
    # Every decision is taken at the first scan at or after a toe-off (a stop or a shorter
    # step: at a landing).
    for decision in moved.decisions:
        moments = strikes if decision.reason in ("stop", "yield") else toe_offs
        gaps = [decision.time_s - m for m in moments if decision.time_s >= m - 1e-9]
        assert gaps and min(gaps) < DT + 1e-9, decision
    # Each toe-off after a landing has its decision, and no more.
    decided = [d for d in moved.decisions if d.reason not in ("stop", "yield")]
    assert len(decided) == len([m for m in toe_offs if m < 3.0 - DT])


def test_a_compliant_pedestrian_takes_the_side_opposite_the_robots_motion(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    def to_its_left(t: float) -> tuple[np.ndarray, np.ndarray, float]:
        # Rolling at the walker and turning right (-y): the walker faces -x, its left is -y.
        return np.zeros(2), np.array([0.3, 0.0]), -0.5

    pedestrian, _ = _walk(human, swing_cache, to_its_left, PedestrianParameters(p_comply=1.0))
    chosen = next(d for d in pedestrian.decisions if d.side != 0)
    assert chosen.reason == "comply" and chosen.side == RIGHT
    # The cue: anticipation x (omega x v) across the walker's heading, to its left.
    assert chosen.cue_mps == pytest.approx(1.0 * 0.5 * 0.3, rel=1e-9)
    assert chosen.shift_m == pytest.approx(-0.25)  # a full step's shift to its right


def test_a_robot_on_a_straight_path_gives_no_cue(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    def crossing(t: float) -> tuple[np.ndarray, np.ndarray, float]:
        return np.array([0.0, -0.12 * t]), np.array([0.0, -0.12]), 0.0  # drifting, not turning

    parameters = PedestrianParameters(p_comply=1.0, p_right=1.0)
    pedestrian, _ = _walk(human, swing_cache, crossing, parameters)
    assert all(d.cue_mps == 0.0 for d in pedestrian.decisions)
    assert all(d.reason != "comply" for d in pedestrian.decisions)


@pytest.mark.parametrize(("p_right", "side"), [(1.0, RIGHT), (0.0, LEFT)])
def test_without_a_cue_a_walker_takes_its_preferred_side(
    human: HumanModel, swing_cache: SwingCache, p_right: float, side: int
) -> None:
    parameters = PedestrianParameters(p_comply=1.0, p_right=p_right)
    pedestrian, _ = _walk(human, swing_cache, _standing, parameters)
    chosen = next(d for d in pedestrian.decisions if d.side != 0)
    assert (chosen.reason, chosen.side) == ("prefer", side)


def test_a_robot_clearly_to_one_side_sends_the_walker_to_the_other(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    def aside(t: float) -> tuple[np.ndarray, np.ndarray, float]:
        return np.array([0.0, 0.4]), np.zeros(2), 0.0  # on the walker's right (+y)

    parameters = PedestrianParameters(p_comply=1.0, p_right=1.0)
    pedestrian, _ = _walk(human, swing_cache, aside, parameters)
    chosen = next(d for d in pedestrian.decisions if d.side != 0)
    assert (chosen.reason, chosen.side) == ("natural", LEFT)  # though it prefers its right


def test_a_robot_dodging_the_same_way_blocks_and_makes_the_walker_dance(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    def follows(t: float) -> tuple[np.ndarray, np.ndarray, float]:
        # Still until the walker has picked its right (+y), then turning that way too.
        if t < FOLLOW_S:
            return np.zeros(2), np.zeros(2), 0.0
        return np.zeros(2), np.array([0.3, 0.0]), 0.5

    parameters = PedestrianParameters(p_comply=1.0, p_right=1.0)
    pedestrian, _ = _walk(human, swing_cache, follows, parameters, duration_s=3.0)
    first = next(d for d in pedestrian.decisions if d.side != 0)
    assert first.side == RIGHT and first.time_s < FOLLOW_S
    blocked = [d for d in pedestrian.decisions if d.blocked]
    assert blocked, "the robot moving into the walker's side did not block it"
    assert blocked[0].changed and blocked[0].side == LEFT
    assert pedestrian.dances == 1


def test_the_walking_line_shifts_at_most_the_set_amount_per_step(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    parameters = PedestrianParameters(p_comply=1.0, p_right=1.0, max_shift_per_step_m=0.1)
    pedestrian, _ = _walk(human, swing_cache, _standing, parameters, duration_s=4.0)
    shifts = [step.lateral_shift_m for step in pedestrian.walk.steps]
    assert max(abs(s) for s in shifts) == pytest.approx(0.1)
    assert all(abs(s) <= 0.1 + 1e-12 for s in shifts)


@pytest.mark.parametrize(
    ("field", "value"),
    [("p_comply", 1.5), ("p_right", -0.1), ("clearance_m", 0.0), ("max_shift_per_step_m", 0.9)],
)
def test_parameters_out_of_range_are_refused(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        PedestrianParameters(**{field: value})  # type: ignore[arg-type]
