"""Controllers among several persons and static obstacles (a furnished, crowded room)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pytest

from control.baselines import PotentialField, PotentialFieldParameters
from control.controller import CruiseParameters, Situation
from control.guidance import GuidanceParameters, VoluntaryGuidance
from control.obstacles import obstacle_points
from control.speed import SpeedControl, choose_speed, minimum_distance
from estimation.tracker import PedestrianEstimate
from robot.base import BaseState, DriveLimits
from robot.laser import LaserScanner, LaserSpec

EstimateFactory = Callable[..., PedestrianEstimate]
ROBOT = BaseState(0.0, 0.0, 0.0, 0.5, 0.0)
GOAL = np.array([10.0, 0.0])


def _person(make_estimate: EstimateFactory, person_id: int, **kwargs: object) -> PedestrianEstimate:
    return dataclasses.replace(make_estimate(0.0, **kwargs), person_id=person_id)


def _walker_at(make_estimate: EstimateFactory, person_id: int, x: float, y: float, vx: float,
               vy: float = 0.0) -> PedestrianEstimate:  # fmt: skip
    """A person in mid-swing at (x, y) walking at (vx, vy): its right leg idles at twice it."""
    return _person(
        make_estimate,
        person_id,
        idling="right",
        right=((x, y - 0.1), (2 * vx, 2 * vy)),
        left=((x, y + 0.1), (0.0, 0.0)),
        body_velocity=(vx, vy),
    )


def test_a_situation_given_persons_names_the_nearest_as_the_pedestrian(
    make_estimate: EstimateFactory,
) -> None:
    far = _walker_at(make_estimate, 1, 6.0, 0.0, -1.3)
    near = _walker_at(make_estimate, 2, 3.0, 1.5, 0.0)
    situation = Situation(0.0, ROBOT, GOAL, persons=(far, near))
    assert situation.pedestrian is near
    only = Situation(0.0, ROBOT, GOAL, pedestrian=far)
    assert only.persons == (far,) and len(only.obstacles) == 0
    with pytest.raises(ValueError, match="one of persons"):
        Situation(0.0, ROBOT, GOAL, pedestrian=near, persons=(far,))
    with pytest.raises(ValueError, match="finite"):
        Situation(0.0, ROBOT, GOAL, obstacles=np.array([[1.0, np.nan]]))


def test_guidance_acts_on_the_threat_that_comes_closest_soonest(
    quick_limits: DriveLimits, make_estimate: EstimateFactory
) -> None:
    controller = VoluntaryGuidance(GuidanceParameters(cruise=CruiseParameters(limits=quick_limits)))
    # Both head for the robot in its corridor; the farther one, faster, arrives first:
    # 5 m at 1.8 m/s closing (2.8 s) against 3 m at 0.8 m/s (3.75 s).
    fast = _walker_at(make_estimate, 7, 5.0, 0.0, -1.3)
    slow = _walker_at(make_estimate, 8, 3.0, 0.05, -0.3)
    command = controller.command(Situation(0.0, ROBOT, GOAL, persons=(slow, fast)))
    assert controller.target_id == 7
    assert controller.mode == "waiting" and command.omega_radps == 0.0
    # The nearer one alone is the threat then.
    controller.reset()
    controller.command(Situation(0.0, ROBOT, GOAL, persons=(slow,)))
    assert controller.target_id == 8 and controller.mode == "waiting"


def test_guidance_slows_for_a_crosser_outside_its_corridor_while_nobody_inside_threatens(
    quick_limits: DriveLimits, make_estimate: EstimateFactory
) -> None:
    controller = VoluntaryGuidance(GuidanceParameters(cruise=CruiseParameters(limits=quick_limits)))
    ahead = _walker_at(make_estimate, 1, 4.0, 0.3, 1.3)  # in the corridor, walking away
    crosser = _walker_at(make_estimate, 2, 2.5, -2.4, 0.0, 0.48)  # outside, to meet it
    command = controller.command(Situation(0.0, ROBOT, GOAL, persons=(ahead, crosser)))
    assert controller.mode == "speed"
    both = (ahead, crosser)
    speed, _ = choose_speed(
        (0.0, 0.0), 0.0, [p.body_position for p in both], [p.body_velocity for p in both], 0.5
    )
    assert command.v_mps == pytest.approx(speed) and speed != 0.5
    # Without the crosser, nobody is outside: it cruises.
    controller.reset()
    controller.command(Situation(0.0, ROBOT, GOAL, persons=(ahead,)))
    assert controller.mode == "cruise"


def test_speed_control_keeps_clear_of_every_person(make_estimate: EstimateFactory) -> None:
    a = _walker_at(make_estimate, 1, 3.0, -2.0, 0.0, 0.8)
    b = _walker_at(make_estimate, 2, 4.0, 2.0, 0.0, -0.6)
    speed, distance = choose_speed(
        (0.0, 0.0), 0.0, np.array([a.body_position, b.body_position]),
        np.array([a.body_velocity, b.body_velocity]), 0.5,
    )  # fmt: skip
    heading = np.array([1.0, 0.0])
    each = [
        minimum_distance(p.body_position, p.body_velocity - speed * heading, 6.0) for p in (a, b)
    ]
    assert distance == pytest.approx(min(each))
    controller = SpeedControl(cruise=CruiseParameters())
    controller.command(Situation(0.0, ROBOT, GOAL, persons=(a, b)))
    assert controller.min_distance_m == pytest.approx(distance)
    with pytest.raises(ValueError, match="as many"):
        choose_speed((0.0, 0.0), 0.0, np.zeros((2, 2)), np.zeros((1, 2)), 0.5)


def test_the_potential_field_repels_from_the_nearest_obstacle_within_its_reach() -> None:
    field = PotentialField(PotentialFieldParameters(obstacle_rho0_m=1.0))
    obstacles = np.array([[0.0, 0.6], [0.0, 0.9], [3.0, 0.0]])
    force = field.total_force(Situation(0.0, ROBOT, GOAL, obstacles=obstacles))
    rho = 0.6  # only the nearest point, as Khatib's nearest-point form
    np.testing.assert_allclose(force, [1.0, -(1 / rho - 1.0) / rho**2])
    far = field.total_force(Situation(0.0, ROBOT, GOAL, obstacles=obstacles + np.array([0.0, 0.5])))
    np.testing.assert_allclose(far, [1.0, 0.0])  # 1.1 m: beyond its reach
    off = PotentialField(PotentialFieldParameters(obstacle_rho0_m=0.0))
    np.testing.assert_allclose(off.total_force(Situation(0.0, ROBOT, GOAL, obstacles=obstacles)),
                               [1.0, 0.0])  # fmt: skip


def test_obstacle_points_are_the_returns_no_person_explains(make_estimate: EstimateFactory) -> None:
    spec = LaserSpec.preset("sick-lms200-1deg", noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    # A wall 2 m ahead, from y = -3 to 3, and a person's legs before it at (1.5, ±0.1).
    wall = np.array([[[2.0, -3.0], [2.0, 3.0]]])
    scan = scanner.scan((0.0, 0.0, 0.0), wall, np.random.default_rng(0))
    person = _walker_at(make_estimate, 1, 1.95, 0.0, 0.0)
    points = obstacle_points(scan, [person], reach_m=2.5)
    assert len(points) and np.allclose(points[:, 0], 2.0, atol=1e-3)  # mm ranges
    assert np.all(np.hypot(*points.T) <= 2.5)
    legs = np.array([leg.position for leg in person.legs.values()])
    gaps = np.hypot(*(points[:, None, :] - legs[None]).transpose(2, 0, 1)).min(axis=1)
    assert gaps.min() > 0.25
    every = obstacle_points(scan, [], reach_m=2.5)
    assert len(every) > len(points)
    assert float(np.abs(every[:, 1]).max()) == pytest.approx(math.sqrt(2.5**2 - 4.0), abs=0.05)
