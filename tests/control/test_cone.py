"""The sound guidance variant: the least clearing turn, keep right, a visible turn, a wait."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from biped.pedestrian import minimal_predicted_distance
from control import ConeGuidance, ConeParameters, make_controller
from control.controller import Situation
from estimation.tracker import PedestrianEstimate
from robot.base import BaseState

EstimateFactory = Callable[..., PedestrianEstimate]
GOAL = np.array([10.0, 0.0])


def _robot(yaw: float = 0.0, x: float = 0.0, y: float = 0.0) -> BaseState:
    return BaseState(x, y, yaw, 0.5, 0.0)


def _walker(make: EstimateFactory, t: float, x: float, y: float, vx: float, vy: float = 0.0):  # type: ignore[no-untyped-def]
    return make(
        t,
        right=((x, y - 0.1), (2 * vx, 2 * vy)),
        left=((x, y + 0.1), (0.0, 0.0)),
        body_velocity=(vx, vy),
    )


def _heading_asked(controller: ConeGuidance, situation: Situation) -> float:
    """The heading the command steers to (ω = gain × error, the error unclipped)."""
    controller.command(situation)
    assert controller.requested is not None
    error = controller.requested.omega_radps / controller.parameters.heading_gain
    return situation.robot.yaw_rad + error


def test_it_is_registered_and_cruises_when_nobody_is_in_the_way() -> None:
    controller = make_controller("cone-guidance")
    assert isinstance(controller, ConeGuidance)
    situation = Situation(0.0, _robot(yaw=0.2), GOAL)
    command = controller.command(situation)
    assert controller.requested is not None
    assert controller.requested.v_mps == controller.cruise.speed_mps
    assert controller.requested.omega_radps == pytest.approx(-0.2 * 2.0, abs=1e-3)
    assert command.omega_radps < 0.0 and controller.mode == "cruise"


def test_a_walker_straight_ahead_is_passed_on_the_right_by_the_least_visible_turn(
    make_estimate: EstimateFactory,
) -> None:
    controller = ConeGuidance()
    p = controller.parameters
    person = _walker(make_estimate, 0.0, 8.0, 0.0, -1.2)
    heading = _heading_asked(controller, Situation(0.0, _robot(), GOAL, pedestrian=person))
    assert controller.side == -1 and heading < 0.0  # a tie: keep right
    assert controller.events[-1].kind == "turn_start" and controller.events[-1].direction == -1
    velocity = p.cruise.speed_mps * np.array([math.cos(heading), math.sin(heading)])
    relative = person.body_position
    wanted = p.clearance_m + p.margin_m
    mpd, _ = minimal_predicted_distance(relative, person.body_velocity - velocity)
    assert float(mpd) >= wanted - 1e-9
    less = heading + math.radians(1.0)  # a degree less: not clear
    velocity = p.cruise.speed_mps * np.array([math.cos(less), math.sin(less)])
    mpd, _ = minimal_predicted_distance(relative, person.body_velocity - velocity)
    assert float(mpd) < wanted
    assert p.cruise.speed_mps * abs(math.sin(heading)) >= p.visible_lateral_mps - 1e-9


def test_a_walker_ahead_to_the_left_is_passed_on_the_right_a_walker_to_the_right_on_the_left(
    make_estimate: EstimateFactory,
) -> None:
    for y, side in ((0.4, -1), (-0.4, 1)):
        controller = ConeGuidance()
        person = _walker(make_estimate, 0.0, 4.0, y, -1.2)
        _heading_asked(controller, Situation(0.0, _robot(), GOAL, pedestrian=person))
        assert controller.side == side


def test_a_perceptible_turn_even_when_a_smaller_one_would_clear(
    make_estimate: EstimateFactory,
) -> None:
    # A walker whose straight path passes 1.3 m to the side: 1.5 m clears with a tiny turn,
    # but the turn must show 0.1 m/s of lateral motion: about 11.5° at 0.5 m/s.
    controller = ConeGuidance()
    person = _walker(make_estimate, 0.0, 4.0, 1.3, -1.2)
    heading = _heading_asked(controller, Situation(0.0, _robot(), GOAL, pedestrian=person))
    assert abs(heading) >= math.asin(0.1 / 0.5) - 1e-9
    assert ConeGuidance(ConeParameters(visible_lateral_mps=0.0)).parameters.visible_lateral_mps == 0


def test_the_recovery_waits_until_the_walker_has_committed(
    make_estimate: EstimateFactory,
) -> None:
    # A walker coming head-on 1.2 m to the robot's left, keeping its line: the robot turns
    # right; once it has moved aside its goal's heading clears, but the walker has not moved:
    # no recovery. When the walker steps further left (its clearance to the robot's original
    # path rises), the robot recovers after the commitment window.
    controller = ConeGuidance()
    dt = 0.1
    robot_xy, yaw = np.zeros(2), 0.0

    def step(t: float, y: float, vy: float) -> None:
        nonlocal robot_xy, yaw
        person = _walker(make_estimate, t, 8.0 - 1.2 * t, y, -1.2, vy)
        command = controller.command(
            Situation(
                t, BaseState(robot_xy[0], robot_xy[1], yaw, 0.5, 0.0), GOAL, pedestrian=person
            )
        )
        yaw += command.omega_radps * dt
        robot_xy = robot_xy + 0.5 * dt * np.array([math.cos(yaw), math.sin(yaw)])

    for k in range(25):
        step(k * dt, 1.2, 0.0)
    assert controller.side == -1 and controller.mode == "avoid"
    assert not any(e.kind == "recover" for e in controller.events)
    moved = 25 * dt
    for k in range(25, 40):
        t = k * dt
        step(t, 1.2 + 0.5 * (t - moved), 0.5)
    recoveries = [e for e in controller.events if e.kind == "recover"]
    assert recoveries and recoveries[0].time_s >= moved + controller.parameters.commitment_s - 1e-9


def test_parameters_out_of_range_are_refused_by_name() -> None:
    with pytest.raises(ValueError, match="clearance_m"):
        ConeParameters(clearance_m=0.1)
    with pytest.raises(ValueError, match="heading_gain"):
        ConeParameters(heading_gain=0.0)


def test_it_gives_up_its_side_once_when_the_walker_has_taken_it(
    make_estimate: EstimateFactory,
) -> None:
    controller = ConeGuidance()
    first = _walker(make_estimate, 0.0, 8.0, 0.0, -1.2)
    controller.command(Situation(0.0, _robot(), GOAL, pedestrian=first))
    assert controller.side == -1
    # The walker comes down the robot's right (−y) and keeps coming: only the left clears.
    times = [0.1 * k for k in range(1, 10)]
    for t in times:
        person = _walker(make_estimate, t, 4.0, -0.6, -1.2, -0.1)
        controller.command(Situation(t, _robot(yaw=-0.3), GOAL, pedestrian=person))
    switches = [e for e in controller.events if e.detail == "the walker took its side"]
    assert len(switches) == 1 and controller.side == 1
    assert switches[0].time_s >= times[0] + controller.parameters.switch_after_s - 1e-9
