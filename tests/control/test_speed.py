"""Speed control: the closed-form closest approach and the speed chosen in hand-worked crossings."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from control.controller import CruiseParameters, Situation
from control.speed import SpeedControl, SpeedParameters, choose_speed, minimum_distance
from estimation.tracker import PedestrianEstimate
from robot.base import BaseState, DriveLimits


def test_minimum_distance_in_closed_form() -> None:
    # r = (2, -2), v = (-1, 1): a hit at t = 2 s.
    assert minimum_distance(np.array([2.0, -2.0]), np.array([-1.0, 1.0]), 6.0) == pytest.approx(
        0.0, abs=1e-12
    )
    # The horizon cuts it at t = 1 s: |(1, -1)| = √2.
    assert minimum_distance(np.array([2.0, -2.0]), np.array([-1.0, 1.0]), 1.0) == pytest.approx(
        math.sqrt(2.0)
    )
    # Receding, or not moving: the distance now.
    assert minimum_distance(np.array([2.0, 0.0]), np.array([1.0, 0.0]), 6.0) == pytest.approx(2.0)
    assert minimum_distance(np.array([0.0, 3.0]), np.zeros(2), 6.0) == pytest.approx(3.0)
    # Passing by: r = (4, 1), v = (-1, 0): closest at t = 4 s, 1 m.
    assert minimum_distance(np.array([4.0, 1.0]), np.array([-1.0, 0.0]), 6.0) == pytest.approx(1.0)


def test_a_crossing_walker_makes_the_robot_slow_down() -> None:
    # Robot at the origin heading +x, walker at (2, -2) crossing at (0, 1) m/s; cruise 1 m/s
    # meets it at (2, 0) at t = 2 s. For speed s: d_min(s) = 2 |s - 1| / √(s² + 1), which is
    # ≥ 0.8 m for s ≤ 0.5445: on the 0.05 m/s grid, 0.5 (d_min = 1 / √1.25 = 0.894 m).
    speed, distance = choose_speed((0.0, 0.0), 0.0, (2.0, -2.0), (0.0, 1.0), 1.0)
    assert speed == pytest.approx(0.5)
    assert distance == pytest.approx(1.0 / math.sqrt(1.25))
    assert 2 * 0.45 / math.sqrt(0.55**2 + 1) < 0.8  # 0.55 m/s would not be clear


def test_a_crossing_walker_makes_the_robot_speed_up_when_that_is_the_smaller_change() -> None:
    # Walker at (2, -4) crossing at (0, 1) m/s: d_min(s) = 2 |2s - 1| / √(s² + 1). With a
    # clearance of 0.75 m the clear speeds are s ≤ 0.30 (0.766 m) and s ≥ 0.75 (0.8 m); from a
    # cruise of 0.55 m/s, 0.75 is 0.20 away and 0.30 is 0.25 away: accelerate.
    parameters = SpeedParameters(clearance_m=0.75)
    speed, distance = choose_speed((0.0, 0.0), 0.0, (2.0, -4.0), (0.0, 1.0), 0.55, parameters)
    assert speed == pytest.approx(0.75)
    assert distance == pytest.approx(2 * 0.5 / math.sqrt(0.75**2 + 1))
    # From a cruise of 0.45 m/s the slower clear speed is nearer: decelerate to 0.30.
    slower, _ = choose_speed((0.0, 0.0), 0.0, (2.0, -4.0), (0.0, 1.0), 0.45, parameters)
    assert slower == pytest.approx(0.30)


def test_a_walker_that_is_no_threat_leaves_the_cruise_speed() -> None:
    # (3, -3) crossing at (0, 1) m/s: at 0.5 m/s the closest approach is √1.8 = 1.342 m.
    speed, distance = choose_speed((0.0, 0.0), 0.0, (3.0, -3.0), (0.0, 1.0), 0.5)
    assert speed == pytest.approx(0.5)
    assert distance == pytest.approx(math.sqrt(1.8))


def test_the_heading_not_the_world_x_axis_is_the_direction_of_travel() -> None:
    # The first crossing turned by 90°: robot heading +y, walker at (2, 2) crossing at (-1, 0).
    speed, _ = choose_speed((0.0, 0.0), math.pi / 2, (2.0, 2.0), (-1.0, 0.0), 1.0)
    assert speed == pytest.approx(0.5)


def test_when_no_speed_is_clear_the_largest_closest_approach_wins() -> None:
    # A walker standing 0.5 m ahead: stopping keeps 0.5 m, anything else comes closer.
    speed, distance = choose_speed((0.0, 0.0), 0.0, (0.5, 0.0), (0.0, 0.0), 0.5)
    assert speed == 0.0
    assert distance == pytest.approx(0.5)


def test_speed_control_keeps_the_path_and_logs_the_change(
    make_estimate: Callable[..., PedestrianEstimate], make_situation: Callable[..., Situation]
) -> None:
    limits = DriveLimits(max_acceleration_mps2=1e4, max_turn_acceleration_radps2=1e4)
    controller = SpeedControl(cruise=CruiseParameters(speed_mps=1.0, limits=limits))
    walker = make_estimate(
        idling=None, right=((2.0, -2.1), (0.0, 1.0)), left=((2.0, -1.9), (0.0, 1.0))
    )
    robot = BaseState(0.0, 0.0, 0.1, 1.0, 0.0)
    command = controller.command(make_situation(0.0, walker, robot))
    expected_speed, _ = choose_speed((0.0, 0.0), 0.1, (2.0, -2.0), (0.0, 1.0), 1.0)
    assert command.v_mps == pytest.approx(expected_speed)
    assert expected_speed < 1.0
    theta_g = math.atan2(0.0, 10.0) - 0.1
    assert command.omega_radps == pytest.approx(1.5 * theta_g)
    assert [event.kind for event in controller.events] == ["speed_change"]
    assert controller.events[0].direction == -1
    # Without a pedestrian it goes back to cruising, and says so.
    back = controller.command(make_situation(0.1, None, robot))
    assert back.v_mps == pytest.approx(1.0)
    assert [event.direction for event in controller.events] == [-1, 1]
    assert math.isnan(controller.min_distance_m)


def test_a_walker_behind_changes_nothing_and_logs_nothing(
    make_estimate: Callable[..., PedestrianEstimate], make_situation: Callable[..., Situation]
) -> None:
    controller = SpeedControl()
    behind = make_estimate(
        idling=None, right=((-3.0, -0.1), (-1.0, 0.0)), left=((-3.0, 0.1), (-1.0, 0.0))
    )
    command = controller.command(make_situation(0.0, behind))
    assert controller.requested is not None
    assert controller.requested.v_mps == pytest.approx(0.5)
    assert command.omega_radps == pytest.approx(0.0, abs=1e-12)
    assert controller.events == []
    assert controller.min_distance_m == pytest.approx(3.0)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("clearance_m", 0.0),
        ("horizon_s", -1.0),
        ("min_speed_mps", -0.1),
        ("max_speed_mps", 2.5),
        ("candidates", 1),
    ],
)
def test_speed_parameters_out_of_range_name_the_field(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        SpeedParameters(**{field: value})


def test_the_speed_range_must_not_be_empty() -> None:
    with pytest.raises(ValueError, match="max_speed_mps must be > min_speed_mps"):
        SpeedParameters(min_speed_mps=0.5, max_speed_mps=0.5)
