"""Differential drive: exact arcs, and limits that clip and say so."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from robot.base import BaseState, DifferentialDrive, DriveLimits


def test_arc_integration_lands_on_the_circle() -> None:
    drive = DifferentialDrive(
        DriveLimits(max_acceleration_mps2=100.0, max_turn_acceleration_radps2=100.0)
    )
    state = BaseState(0.0, 0.0, 0.0, 1.0, 0.5)
    for _ in range(100):
        state = drive.step(state, 1.0, 0.5, 0.05).state
    # A circle of radius v/ω = 2 m centred at (0, 2): after 5 s the heading is 2.5 rad.
    assert math.hypot(state.x_m, state.y_m - 2.0) == pytest.approx(2.0, abs=1e-12)
    assert state.yaw_rad == pytest.approx(2.5, abs=1e-12)
    assert state.x_m == pytest.approx(2.0 * math.sin(2.5), abs=1e-12)


def test_one_long_step_equals_many_short_ones() -> None:
    drive = DifferentialDrive(
        DriveLimits(max_acceleration_mps2=100.0, max_turn_acceleration_radps2=100.0)
    )
    start = BaseState(1.0, -2.0, 0.3, 0.8, -0.7)
    one = drive.step(start, 0.8, -0.7, 1.0).state
    many = start
    for _ in range(1000):
        many = drive.step(many, 0.8, -0.7, 0.001).state
    np.testing.assert_allclose(
        [one.x_m, one.y_m, one.yaw_rad], [many.x_m, many.y_m, many.yaw_rad], atol=1e-12
    )


def test_commands_are_clipped_to_the_powerbot_limits_and_reported() -> None:
    drive = DifferentialDrive()
    fast = BaseState(v_mps=2.0, omega_radps=0.0)
    step = drive.step(fast, 5.0, 0.0, 0.01)
    assert step.applied[0] == pytest.approx(2.0)
    assert "max_speed_mps" in step.clipped
    start = drive.step(BaseState(), 1.0, 0.0, 0.1)
    assert start.applied[0] == pytest.approx(0.1)  # 1 m/s² for 0.1 s
    assert start.clipped == ("max_acceleration_mps2",)
    spin = drive.step(BaseState(v_mps=2.0, omega_radps=6.0), 2.0, 6.0, 0.01)
    left, right = drive.wheel_speeds(*spin.applied)
    assert max(abs(left), abs(right)) == pytest.approx(2.0)
    assert "max_wheel_speed_mps" in spin.clipped
    assert drive.step(BaseState(), 0.0, 0.0, 0.01).clipped == ()


@pytest.mark.parametrize("field", ["max_speed_mps", "max_acceleration_mps2"])
def test_invalid_limits_name_the_field(field: str) -> None:
    with pytest.raises(ValueError, match=field):
        DriveLimits(**{field: -1.0})


def test_bad_step_inputs_are_refused() -> None:
    drive = DifferentialDrive()
    with pytest.raises(ValueError, match="dt_s"):
        drive.step(BaseState(), 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        drive.step(BaseState(), math.nan, 0.0, 0.1)


@pytest.mark.parametrize(
    ("state", "named"),
    [
        (BaseState(x_m=math.nan), "x_m must be a finite number"),
        (BaseState(yaw_rad=math.inf), "yaw_rad must be a finite number"),
        (BaseState(x_m=1e9), "x_m must be in [-1000, 1000] m, got 1e+09"),
        (BaseState(v_mps=-2.5), "v_mps must be in [-2, 2] m/s, got -2.5"),
        (BaseState(omega_radps=math.radians(400)), "omega_radps must be in [-360, 360] deg/s"),
    ],
)
def test_states_the_base_cannot_be_in_are_refused(state: BaseState, named: str) -> None:
    with pytest.raises(ValueError, match=re.escape(named)):
        DriveLimits().check(state)
    DriveLimits().check(BaseState(1.0, -2.0, 3.0, 2.0, -math.radians(360)))  # the limits hold
