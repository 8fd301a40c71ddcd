"""The controller interface: clipping to the base's limits, the goal, timing and validation."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from control.controller import (
    FIRST_STEP_S,
    Command,
    ControlEvent,
    Controller,
    CruiseParameters,
    Situation,
    goal_heading_error,
)
from control.errors import ControlError, SituationOutOfOrder
from robot.base import BaseState, DriveLimits


class _Asks(Controller):
    """Asks for whatever it is told to."""

    name = "asks"

    def __init__(self, v_mps: float, omega_radps: float, cruise: CruiseParameters) -> None:
        super().__init__(cruise)
        self.ask = Command(v_mps, omega_radps)

    def _command(self, situation: Situation) -> Command:
        return self.ask


def test_goal_heading_error_is_the_goal_direction_from_the_heading() -> None:
    assert goal_heading_error(BaseState(), (1.0, 1.0)) == pytest.approx(math.pi / 4)
    assert goal_heading_error(BaseState(1.0, 1.0, math.pi / 2), (0.0, 1.0)) == pytest.approx(
        math.pi / 2
    )
    # Heading 3 rad, goal at atan2(-0.1, -1) = -3.0419: -6.0419 wraps to +0.2413.
    error = goal_heading_error(BaseState(yaw_rad=3.0), (-1.0, -0.1))
    assert error == pytest.approx(math.atan2(-0.1, -1.0) - 3.0 + 2 * math.pi)
    assert -math.pi < error <= math.pi


def test_commands_are_clipped_to_speed_turn_rate_and_wheel_limits(
    make_situation: Callable[..., Situation],
) -> None:
    limits = DriveLimits(
        max_speed_mps=1.0,
        max_turn_rate_radps=2.0,
        max_wheel_speed_mps=1.2,
        max_acceleration_mps2=1e4,
        max_turn_acceleration_radps2=1e4,
    )
    controller = _Asks(5.0, -9.0, CruiseParameters(limits=limits))
    command = controller.command(make_situation(0.0, None))
    # |v| → 1, |ω| → 2; wheels 1 ± 2·0.28 = 1.56 > 1.2: both scaled by 1.2 / 1.56.
    scale = 1.2 / 1.56
    assert command.v_mps == pytest.approx(1.0 * scale)
    assert command.omega_radps == pytest.approx(-2.0 * scale)
    assert controller.requested == Command(5.0, -9.0)


def test_acceleration_is_clipped_from_the_robots_state_over_the_time_since_the_last_call(
    make_situation: Callable[..., Situation],
) -> None:
    limits = DriveLimits(max_acceleration_mps2=1.0, max_turn_acceleration_radps2=3.0)
    controller = _Asks(1.5, 1.0, CruiseParameters(limits=limits))
    robot = BaseState(0.0, 0.0, 0.0, 0.5, 0.0)
    first = controller.command(make_situation(2.0, None, robot))
    assert controller.dt_s == FIRST_STEP_S
    assert first.v_mps == pytest.approx(0.5 + 1.0 / 75)
    assert first.omega_radps == pytest.approx(3.0 / 75)
    second = controller.command(make_situation(2.1, None, robot))
    assert controller.dt_s == pytest.approx(0.1)
    assert second.v_mps == pytest.approx(0.6)
    assert second.omega_radps == pytest.approx(0.3)


def test_at_the_goal_it_stops_and_says_so_once(make_situation: Callable[..., Situation]) -> None:
    limits = DriveLimits(max_acceleration_mps2=1e4, max_turn_acceleration_radps2=1e4)
    controller = _Asks(0.5, 0.3, CruiseParameters(limits=limits))
    near = BaseState(9.85, 0.0, 0.0, 0.5, 0.0)
    for k in range(3):
        assert controller.command(make_situation(k * 0.1, None, near)) == Command(0.0, 0.0)
    assert [event.kind for event in controller.events] == ["goal_reached"]
    # Overshooting the tolerance does not restart it; a new goal does.
    past = BaseState(10.25, 0.0, 0.0, 0.0, 0.0)
    assert controller.command(make_situation(0.3, None, past)) == Command(0.0, 0.0)
    assert controller.command(make_situation(0.4, None, past, goal=(20.0, 0.0))) == Command(
        0.5, 0.3
    )


def test_a_situation_older_than_the_last_is_refused_until_reset(
    make_situation: Callable[..., Situation],
) -> None:
    controller = _Asks(0.5, 0.0, CruiseParameters())
    controller.command(make_situation(1.0, None))
    with pytest.raises(SituationOutOfOrder, match="before the previous") as caught:
        controller.command(make_situation(0.5, None))
    assert isinstance(caught.value, ControlError)
    assert isinstance(caught.value, ValueError)
    controller.reset()
    controller.command(make_situation(0.5, None))
    assert controller.dt_s == FIRST_STEP_S


def test_situation_keeps_a_read_only_goal_and_refuses_a_bad_one() -> None:
    goal = np.array([3.0, 4.0])
    situation = Situation(0.0, BaseState(), goal)
    goal[0] = 99.0
    assert situation.goal_xy[0] == 3.0
    assert not situation.goal_xy.flags.writeable
    assert situation.goal_distance_m == pytest.approx(5.0)
    with pytest.raises(ValueError, match="goal_xy"):
        Situation(0.0, BaseState(), np.array([1.0, 2.0, 3.0]))
    with pytest.raises(ValueError, match="time_s"):
        Situation(math.nan, BaseState(), goal)


def test_commands_and_events_refuse_nonsense() -> None:
    with pytest.raises(ValueError, match="finite"):
        Command(math.inf, 0.0)
    with pytest.raises(ValueError, match="turn_start"):
        ControlEvent(0.0, "spin", 1)
    with pytest.raises(ValueError, match="direction"):
        ControlEvent(0.0, "turn_start", 2)


@pytest.mark.parametrize(
    ("field", "value"),
    [("speed_mps", 0.0), ("speed_mps", 2.5), ("c1", 0.0), ("goal_tolerance_m", -0.1)],
)
def test_cruise_parameters_out_of_range_name_the_value(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=rf"{field} must be in .*got {value:g}"):
        CruiseParameters(**{field: value})


def test_the_cruise_speed_must_be_within_the_drive_limits() -> None:
    with pytest.raises(ValueError, match=r"speed_mps must be in \(0, 0.4\] m/s, got 0.5"):
        CruiseParameters(speed_mps=0.5, limits=DriveLimits(max_speed_mps=0.4))
