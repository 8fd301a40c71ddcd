"""ORCA (van den Berg et al. 2011): its programs against RVO2, its guarantee, the walker.

The half-planes and linear programs against the authors' library; the reciprocal guarantee;
the decision model built on it.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from biped.pedestrian import (
    OrcaModel,
    OrcaParameters,
    PedestrianParameters,
    Percept,
    RobotSighting,
    WalkerView,
    decision_model,
    orca_line,
    orca_velocity,
)

SPEED = 1.3


def _closest_distance(r: np.ndarray, w: np.ndarray, horizon_s: float) -> float:
    """The smallest |r + w t| over t in [0, horizon] (the reference, by the closed form)."""
    ww = float(w @ w)
    t = 0.0 if ww < 1e-15 else min(max(-float(r @ w) / ww, 0.0), horizon_s)
    return float(np.hypot(*(r + w * t)))


def test_orca_velocities_are_those_of_rvo2() -> None:
    """The authors' library (RVO2 2.0, as ``pyrvo`` binds it) on random crowds of 2-5."""
    pyrvo = pytest.importorskip("pyrvo", reason="pyrvo (RVO2's binding) is a dev dependency")
    rng = np.random.default_rng(1)
    worst_feasible = worst_infeasible = 0.0
    infeasible = 0
    for _ in range(400):
        n = int(rng.integers(2, 6))
        # RVO2 computes in single precision: both start from the same float32 values.
        position = rng.uniform(-2.0, 2.0, (n, 2)).astype(np.float32).astype(float)
        velocity = rng.uniform(-1.5, 1.5, (n, 2)).astype(np.float32).astype(float)
        preferred = rng.uniform(-1.5, 1.5, (n, 2)).astype(np.float32).astype(float)
        radius = rng.uniform(0.2, 0.6, n).astype(np.float32)
        horizon, step = float(rng.uniform(0.5, 5.0)), float(rng.uniform(0.05, 0.5))
        max_speed = float(rng.uniform(0.5, 2.0))
        sim = pyrvo.RVOSimulator(step, 100.0, 10, horizon, horizon, 0.3, max_speed)
        for i in range(n):
            sim.add_agent(tuple(position[i]))
            sim.set_agent_velocity(i, tuple(velocity[i]))
            sim.set_agent_pref_velocity(i, tuple(preferred[i]))
            sim.set_agent_radius(i, float(radius[i]))
        sim.do_step()
        theirs = np.array(sim.get_agent_velocity(0).to_tuple())
        # RVO2 takes its neighbours nearest first.
        others = sorted(range(1, n), key=lambda j: float(np.sum((position[j] - position[0]) ** 2)))
        lines = [
            orca_line(
                position[0],
                velocity[0],
                position[j],
                velocity[j],
                float(radius[0] + radius[j]),
                horizon,
                step,
            )
            for j in others
        ]
        ours, feasible = orca_velocity(lines, preferred[0], max_speed)
        error = float(np.abs(ours - theirs).max())
        if feasible:
            worst_feasible = max(worst_feasible, error)
        else:
            infeasible += 1
            worst_infeasible = max(worst_infeasible, error)
    assert infeasible > 20  # the 3-D program ran, often
    assert worst_feasible < 2e-5  # single precision's rounding
    assert worst_infeasible < 1e-3


def test_reciprocal_orca_keeps_two_agents_apart_for_the_horizon() -> None:
    """The paper's guarantee: each taking half, their new velocities do not collide within τ."""
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(500):
        pa, pb = rng.uniform(-3.0, 3.0, 2), rng.uniform(-3.0, 3.0, 2)
        radius, horizon = float(rng.uniform(0.3, 1.2)), float(rng.uniform(0.5, 5.0))
        if np.hypot(*(pb - pa)) <= radius:
            continue
        va, vb = rng.uniform(-1.5, 1.5, 2), rng.uniform(-1.5, 1.5, 2)
        ga, gb = rng.uniform(-1.5, 1.5, 2), rng.uniform(-1.5, 1.5, 2)
        line_a = orca_line(pa, va, pb, vb, radius, horizon, 0.1)
        line_b = orca_line(pb, vb, pa, va, radius, horizon, 0.1)
        new_a, ok_a = orca_velocity([line_a], ga, 2.0)
        new_b, ok_b = orca_velocity([line_b], gb, 2.0)
        if not (ok_a and ok_b):
            continue
        checked += 1
        assert _closest_distance(pb - pa, new_b - new_a, horizon) >= radius - 1e-9
    assert checked > 400


def test_a_walker_taking_it_all_avoids_one_that_does_not_avoid() -> None:
    """With ρ = 1 a walker alone keeps clear of an agent that holds its velocity."""
    rng = np.random.default_rng(3)
    for _ in range(300):
        pa, pb = np.zeros(2), rng.uniform(1.5, 5.0) * np.array([1.0, rng.uniform(-0.5, 0.5)])
        va = np.array([SPEED, 0.0])
        vb = np.array([-rng.uniform(0.0, 1.0), rng.uniform(-0.3, 0.3)])
        line = orca_line(pa, va, pb, vb, 1.1, 3.0, 0.1, responsibility=1.0)
        new, feasible = orca_velocity([line], va, 2.0)
        if feasible:
            assert _closest_distance(pb - pa, vb - new, 3.0) >= 1.1 - 1e-9
    half = orca_line(pa, va, np.array([3.0, 0.1]), np.array([-0.5, 0.0]), 1.1, 3.0, 0.1)
    new_half, _ = orca_velocity([half], va, 2.0)
    # Trusting the other to do its half, it alone does not clear.
    assert _closest_distance(np.array([3.0, 0.1]), np.array([-0.5, 0.0]) - new_half, 3.0) < 1.1


def test_the_velocity_is_the_preferred_one_when_nothing_is_in_the_way() -> None:
    line = orca_line(
        np.zeros(2), np.array([SPEED, 0.0]), np.array([3.0, 3.0]), np.zeros(2), 1.1, 3.0, 0.5
    )
    new, feasible = orca_velocity([line], np.array([SPEED, 0.0]), SPEED)
    assert feasible and np.array_equal(new, [SPEED, 0.0])
    # Faster than the largest speed: the same direction at the largest speed.
    new, _ = orca_velocity([], np.array([3.0, 4.0]), 1.0)
    np.testing.assert_allclose(new, [0.6, 0.8], atol=1e-15)


def _me() -> WalkerView:
    return WalkerView(0.0, np.zeros(2), 0.0, SPEED, SPEED, np.array([10.0, 0.0]))


def _other(xy: tuple[float, float], v: tuple[float, float], *, person: bool = False) -> Percept:
    return Percept(0.0, RobotSighting(0.0, np.array(xy), np.array(v), person=person))


def test_the_orca_walker_turns_away_from_a_robot_ahead_and_keeps_its_side() -> None:
    model = decision_model(PedestrianParameters(model="orca"), np.random.default_rng(0))
    assert isinstance(model, OrcaModel)
    intent = model.decide(_me(), _other((3.0, 0.2), (-0.5, 0.0)))
    # The robot a little to its left: it dodges right, no faster than it walks.
    assert intent.reason == "avoid" and intent.side == -1 and intent.changed
    assert intent.heading_rad < 0.0 and intent.speed_mps <= SPEED + 1e-12
    assert intent.mpd_m == pytest.approx(0.2)
    # Still in the interaction, the next decision keeps the side: no reversal.
    again = model.decide(_me(), _other((2.9, 0.2), (-0.5, 0.0)))
    assert again.side == -1 and not again.changed and not again.reversed
    # The robot passed behind: back to the goal.
    behind = model.decide(_me(), _other((-1.0, 1.5), (-0.5, 0.0)))
    assert behind.reason == "passed" and behind.heading_rad == 0.0 and behind.side == 0
    far = model.decide(_me(), _other((30.0, 0.0), (0.0, 0.0)))
    assert far.reason == "goal" and far.speed_mps == SPEED


def test_the_orca_walker_leaves_more_room_to_the_robot_than_to_a_walker() -> None:
    model = OrcaModel(OrcaParameters())
    robot = model.decide(_me(), _other((2.5, 0.3), (-1.0, 0.0)))
    walker = OrcaModel(OrcaParameters()).decide(_me(), _other((2.5, 0.3), (-1.0, 0.0), person=True))
    assert robot.heading_rad < walker.heading_rad < 0.0


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("radius_m", 0.1, r"radius_m must be in \[0.2, 1.5\] m, got 0.1"),
        ("responsibility", 0.3, r"responsibility must be in \[0.5, 1\]"),
        ("time_horizon_s", 20.0, r"time_horizon_s must be in \[0.5, 10\] s"),
        ("optimise", "zero", "optimise must be current or preferred, got 'zero'"),
    ],
)
def test_orca_parameters_out_of_range_are_refused(
    field: str, value: float | str, message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(OrcaParameters(), **{field: value})  # type: ignore[arg-type]


def test_the_walker_setting_off_reacts_to_a_parallel_robot_only_around_its_velocity_now() -> None:
    """v^opt: its velocity now (RVO2's) or its preferred one (the paper's, for sparse scenes).

    Setting off at 0.3 m/s beside a robot on a parallel path 1.8 m aside (no conflict: the
    preferred velocity's MPD is 1.8 m), the half-plane around the slow velocity now cuts off
    the preferred one; around the preferred velocity it does not. Head-on both avoid.
    """
    setting_off = WalkerView(0.0, np.zeros(2), 0.0, 0.3, SPEED, np.array([10.0, 0.0]), 0.5)
    parallel = _other((4.0, 1.8), (-0.3, 0.0))
    current = OrcaModel(OrcaParameters(optimise="current")).decide(setting_off, parallel)
    preferred = OrcaModel(OrcaParameters(optimise="preferred")).decide(setting_off, parallel)
    assert current.reason == "avoid" and current.heading_rad < -0.2
    assert preferred.reason == "goal" and preferred.heading_rad == 0.0
    head_on = OrcaModel(OrcaParameters(optimise="preferred")).decide(
        _me(), _other((3.0, 0.2), (-0.5, 0.0))
    )
    assert head_on.reason == "avoid" and head_on.side == -1


def test_the_orca_walker_reacts_to_what_was_in_reach_when_it_was_seen() -> None:
    """The reaction distance holds between where both were at the sighting, not now."""
    model = OrcaModel(OrcaParameters(), reaction_distance_m=6.0)
    now = WalkerView(0.15, np.zeros(2), 0.0, SPEED, SPEED, np.array([10.0, 0.0]))
    ahead = RobotSighting(0.0, np.array([5.9, 0.0]), np.array([-0.5, 0.0]))
    # Seen 0.15 s ago, when the walker was 0.195 m further back: 6.095 m then, out of reach.
    late = Percept(0.15, ahead)
    assert not model.in_reach(now, late)
    assert model.decide(now, late).reason == "goal"
    fresh = Percept(0.0, ahead)
    assert model.in_reach(dataclasses.replace(now, time_s=0.0), fresh)
    assert model.decide(dataclasses.replace(now, time_s=0.0), fresh).reason == "avoid"
