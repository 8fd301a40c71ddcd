"""The reactive pedestrian: decisions only at landings, the side rules, the dance."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from biped.ballistic import SwingCache
from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.walker import Walker
from validation.pedestrian import (
    LEFT,
    RIGHT,
    PedestrianParameters,
    ReactivePedestrian,
    RobotSighting,
    closest_approach,
)

DT = 1 / 75
Robot = Callable[[float], tuple[np.ndarray, np.ndarray]]
"""The robot's (position, velocity) in the world at a time."""


def _standing(t: float) -> tuple[np.ndarray, np.ndarray]:
    return np.zeros(2), np.zeros(2)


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
        xy, velocity = robot(t)
        pedestrian.see(RobotSighting(t, xy, velocity))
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


def test_the_plan_changes_only_at_landings(human: HumanModel, swing_cache: SwingCache) -> None:
    t0 = 1.2

    def swerving(t: float) -> tuple[np.ndarray, np.ndarray]:
        if t < t0:
            return np.zeros(2), np.zeros(2)
        return np.array([0.0, 0.6 * (t - t0)]), np.array([0.0, 0.6])

    parameters = PedestrianParameters(p_comply=1.0)
    calm, q_calm = _walk(human, swing_cache, _standing, parameters)
    moved, q_moved = _walk(human, swing_cache, swerving, parameters)
    strikes = [e.time_s for e in calm.walk.events if e.kind == "heel_strike"]
    first_landing_after = min(s for s in strikes if s >= t0)
    same = int(first_landing_after / DT)
    # Up to the first landing after the robot moved, the walks are the same to the bit.
    assert q_calm[:same].tobytes() == q_moved[:same].tobytes()
    assert not np.allclose(q_calm[same + 20 :], q_moved[same + 20 :])
    # Every decision is taken at a landing: at the first scan at or after a heel strike.
    for decision in moved.decisions:
        gaps = [decision.time_s - s for s in strikes if decision.time_s >= s - 1e-9]
        assert gaps and min(gaps) < DT + 1e-9


def test_a_compliant_pedestrian_takes_the_side_opposite_the_robots_motion(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    def to_its_left(t: float) -> tuple[np.ndarray, np.ndarray]:
        # The walker faces -x, so its left is -y.
        return np.array([0.0, -0.12 * t]), np.array([0.0, -0.12])

    pedestrian, _ = _walk(human, swing_cache, to_its_left, PedestrianParameters(p_comply=1.0))
    chosen = next(d for d in pedestrian.decisions if d.side != 0)
    assert chosen.reason == "comply" and chosen.side == RIGHT
    assert chosen.cue_mps > 0.0  # the robot moving to the walker's left
    assert chosen.shift_m == pytest.approx(-0.25)  # a full step's shift to its right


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
    def aside(t: float) -> tuple[np.ndarray, np.ndarray]:
        return np.array([0.0, 0.4]), np.zeros(2)  # on the walker's right (+y)

    parameters = PedestrianParameters(p_comply=1.0, p_right=1.0)
    pedestrian, _ = _walk(human, swing_cache, aside, parameters)
    chosen = next(d for d in pedestrian.decisions if d.side != 0)
    assert (chosen.reason, chosen.side) == ("natural", LEFT)  # though it prefers its right


def test_a_robot_dodging_the_same_way_blocks_and_makes_the_walker_dance(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    def follows(t: float) -> tuple[np.ndarray, np.ndarray]:
        # Still until the walker has picked its right (+y), then sliding that way too.
        if t < 1.5:
            return np.zeros(2), np.zeros(2)
        return np.array([0.0, 0.35 * (t - 1.5)]), np.array([0.0, 0.35])

    parameters = PedestrianParameters(p_comply=1.0, p_right=1.0)
    pedestrian, _ = _walk(human, swing_cache, follows, parameters, duration_s=3.0)
    assert pedestrian.decisions[1].side == RIGHT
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
