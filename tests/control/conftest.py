"""Builders for the tracker's output, so that controllers can be tested on chosen estimates.

Under ``--import-mode=importlib`` a conftest cannot be imported by name, so the builders are
handed out as fixtures.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from control.controller import Situation
from estimation.stage import Landing, StageState
from estimation.tracker import LegEstimate, PedestrianEstimate
from robot.base import BaseState, DriveLimits

Pair = tuple[float, float]


def _make_estimate(
    time_s: float = 0.0,
    *,
    idling: str | None = "right",
    right: tuple[Pair, Pair] = ((5.0, 0.0), (-1.3, 0.0)),
    left: tuple[Pair, Pair] = ((5.3, 0.2), (0.0, 0.0)),
    landing: str | None = None,
    cycle_s: float = 1.1,
    body_position: Pair | None = None,
    body_velocity: Pair | None = None,
) -> PedestrianEstimate:
    """A pedestrian estimate: each leg as ((x, y) [m], (v_x, v_y) [m/s]).

    Args:
        time_s: The scan's time [s].
        idling: The idling leg, ``None`` in double support.
        right: The right leg's position and velocity.
        left: The left leg's position and velocity.
        landing: The leg that landed at this scan (a :class:`Landing` at its position).
        cycle_s: The learned cycle T [s].
        body_position: Defaults to the legs' mean.
        body_velocity: Defaults to the legs' mean.
    """
    legs = {
        side: LegEstimate(
            position=np.array(position, dtype=float),
            velocity=np.array(velocity, dtype=float),
            covariance=np.eye(4) * 1e-4,
            hidden=False,
        )
        for side, (position, velocity) in (("left", left), ("right", right))
    }
    landed = (
        Landing(time_s, landing, legs[landing].position.copy()) if landing is not None else None
    )
    stage = StageState(
        idling=idling,
        stage=0 if idling is None else (1 if idling == "right" else 3),
        seed_stage=1,
        landing=landed,
        last_landing=landed,
        next_landing_s=time_s + cycle_s / 2,
        idle_time_s=0.4 * cycle_s,
        stride_m=1.4,
        cycle_s=cycle_s,
        a_ave_mps2=2.0,
        liftoff_s=None if idling is None else time_s,
    )
    mean_position = 0.5 * (legs["left"].position + legs["right"].position)
    mean_velocity = 0.5 * (legs["left"].velocity + legs["right"].velocity)
    return PedestrianEstimate(
        time_s=time_s,
        legs=legs,
        stage=stage,
        body_position=np.array(body_position if body_position is not None else mean_position),
        body_velocity=np.array(body_velocity if body_velocity is not None else mean_velocity),
        nis={"left": 1.0, "right": 1.0},
    )


def _make_situation(
    time_s: float,
    pedestrian: PedestrianEstimate | None,
    robot: BaseState | None = None,
    goal: Pair = (10.0, 0.0),
) -> Situation:
    """The robot (default: at the origin, heading +x at 0.5 m/s) with a goal 10 m ahead."""
    return Situation(
        time_s=time_s,
        robot=robot if robot is not None else BaseState(0.0, 0.0, 0.0, 0.5, 0.0),
        goal_xy=np.array(goal),
        pedestrian=pedestrian,
    )


@pytest.fixture
def make_estimate() -> Callable[..., PedestrianEstimate]:
    """The estimate builder (see :func:`_make_estimate`)."""
    return _make_estimate


@pytest.fixture
def make_situation() -> Callable[..., Situation]:
    """The situation builder (see :func:`_make_situation`)."""
    return _make_situation


@pytest.fixture
def quick_limits() -> DriveLimits:
    """Limits whose accelerations never bite at 75 Hz, so requested and returned agree."""
    return DriveLimits(max_acceleration_mps2=1e4, max_turn_acceleration_radps2=1e4)
