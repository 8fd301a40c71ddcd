"""Baselines, the registry, and every controller within the base's limits in random situations."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from control.baselines import (
    CONTROLLERS,
    ImmediateTurn,
    NoAvoidance,
    PotentialField,
    PotentialFieldParameters,
    SpeedOnly,
    make_controller,
)
from control.controller import Controller, CruiseParameters, Situation
from control.errors import ControlError, UnknownController
from control.guidance import GuidanceParameters, Trigger, VoluntaryGuidance
from estimation.tracker import PedestrianEstimate
from robot.base import BaseState, DriveLimits
from robot.model import PowerBot

NAMES = ["guidance", "cone-guidance", "immediate-turn", "speed-only", "potential-field", "none"]
LIMIT_TOL = 1e-9


def test_the_registry_holds_the_six_controllers_under_their_own_names() -> None:
    assert sorted(CONTROLLERS) == sorted(NAMES)
    for name, factory in CONTROLLERS.items():
        controller = factory()
        assert isinstance(controller, Controller)
        assert controller.name == name
    assert isinstance(make_controller("immediate-turn"), ImmediateTurn)
    assert isinstance(make_controller("speed-only"), SpeedOnly)


def test_make_controller_passes_its_arguments_on() -> None:
    controller = make_controller("guidance", parameters=GuidanceParameters(c2=3.0))
    assert isinstance(controller, VoluntaryGuidance)
    assert controller.parameters.c2 == 3.0


def test_an_unknown_controller_name_lists_the_valid_ones() -> None:
    with pytest.raises(UnknownController) as caught:
        make_controller("apf")
    error = caught.value
    assert isinstance(error, ControlError)
    assert error.name == "apf"
    assert error.valid == tuple(sorted(NAMES))
    message = str(error)
    assert "'apf'" in message
    assert all(name in message for name in NAMES)


def test_immediate_turn_always_triggers_at_detection() -> None:
    controller = ImmediateTurn(GuidanceParameters(trigger=Trigger.LANDING, c2=4.0))
    assert controller.parameters.trigger is Trigger.DETECTION
    assert controller.parameters.c2 == 4.0


def test_no_avoidance_heads_for_the_goal_with_eq_24(
    make_estimate: Callable[..., PedestrianEstimate], make_situation: Callable[..., Situation]
) -> None:
    controller = NoAvoidance()
    robot = BaseState(0.0, 0.0, 0.0, 0.5, 0.0)
    command = controller.command(make_situation(0.0, make_estimate(), robot, goal=(1.0, 1.0)))
    assert controller.requested is not None
    assert controller.requested.v_mps == 0.5
    assert controller.requested.omega_radps == pytest.approx(1.5 * math.pi / 4)  # 1.178 rad/s
    assert command.omega_radps == pytest.approx(math.radians(300) / 75)  # ramping at its limit


def test_potential_field_by_hand(
    make_estimate: Callable[..., PedestrianEstimate], make_situation: Callable[..., Situation]
) -> None:
    # Robot at the origin heading +x, goal (10, 0), pedestrian at (1, 1): ρ = √2 < ρ0 = 2.
    # Repulsion η (1/ρ - 1/ρ0) / ρ² = (0.70711 - 0.5) / 2 = 0.10355 along (-1, -1)/√2;
    # F = (1 - 0.07322, -0.07322), θ_F = atan(-0.07322 / 0.92678) = -0.078845 rad.
    controller = PotentialField()
    walker = make_estimate(
        idling=None, right=((1.0, 0.9), (0.0, 0.0)), left=((1.0, 1.1), (0.0, 0.0))
    )
    controller.command(make_situation(0.0, walker))
    push = (1 / math.sqrt(2) - 0.5) / 2 / math.sqrt(2)
    assert controller.force is not None
    np.testing.assert_allclose(controller.force, [1.0 - push, -push], atol=1e-12)
    theta = math.atan2(-push, 1.0 - push)
    assert theta == pytest.approx(-0.078845, abs=1e-6)
    assert controller.requested is not None
    assert controller.requested.omega_radps == pytest.approx(2.0 * theta)
    assert controller.requested.v_mps == pytest.approx(0.5 * math.cos(theta))


def test_potential_field_ignores_a_pedestrian_beyond_rho0_and_stops_facing_away(
    make_estimate: Callable[..., PedestrianEstimate], make_situation: Callable[..., Situation]
) -> None:
    controller = PotentialField(PotentialFieldParameters(rho0_m=2.0))
    far = make_estimate(idling=None, right=((3.0, -0.1), (0.0, 0.0)), left=((3.0, 0.1), (0, 0)))
    controller.command(make_situation(0.0, far))
    np.testing.assert_allclose(controller.force, [1.0, 0.0])
    assert controller.requested is not None
    assert controller.requested.omega_radps == pytest.approx(0.0, abs=1e-12)
    controller.reset()
    backwards = BaseState(0.0, 0.0, 2.0, 0.0, 0.0)
    controller.command(make_situation(0.0, None, backwards))
    assert controller.requested.v_mps == 0.0  # cos(-2) < 0: turn on the spot
    assert controller.requested.omega_radps == pytest.approx(-4.0)


@pytest.mark.parametrize(
    ("field", "value"), [("k_att", 0.0), ("eta", -1.0), ("rho0_m", 0.0), ("k_heading", 200.0)]
)
def test_potential_field_parameters_out_of_range_name_the_field(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        PotentialFieldParameters(**{field: value})


def _build(name: str, cruise: CruiseParameters) -> Controller:
    if name in ("guidance", "immediate-turn"):
        return make_controller(name, parameters=GuidanceParameters(cruise=cruise))
    if name == "cone-guidance":
        from control import ConeParameters

        return make_controller(name, parameters=ConeParameters(cruise=cruise))
    return make_controller(name, cruise=cruise)


def _random_estimate(
    rng: np.random.Generator, time_s: float, make_estimate: Callable[..., PedestrianEstimate]
) -> PedestrianEstimate | None:
    if rng.random() < 0.15:
        return None
    body = rng.uniform(-4.0, 8.0, 2)
    legs = {
        side: (tuple(body + rng.normal(0.0, 0.2, 2)), tuple(rng.normal(0.0, 1.2, 2)))
        for side in ("left", "right")
    }
    return make_estimate(
        time_s,
        idling=rng.choice(["left", "right", None]),
        landing=rng.choice(["left", "right", None], p=[0.1, 0.1, 0.8]),
        cycle_s=float(rng.uniform(0.05, 1.5)),
        **legs,
    )


@pytest.mark.parametrize("name", NAMES)
def test_every_controller_stays_within_the_limits_in_random_situations(
    name: str,
    rng: np.random.Generator,
    make_estimate: Callable[..., PedestrianEstimate],
    make_situation: Callable[..., Situation],
) -> None:
    limits = DriveLimits(
        max_speed_mps=0.9,
        max_turn_rate_radps=1.5,
        max_acceleration_mps2=0.8,
        max_turn_acceleration_radps2=2.0,
        max_wheel_speed_mps=1.0,
    )
    controller = _build(name, CruiseParameters(speed_mps=0.8, c1=4.0, limits=limits))
    t = 0.0
    seen_modes = set()
    for _ in range(600):
        dt = float(rng.choice([1 / 75, 0.05, 0.2]))
        t += dt
        robot = BaseState(
            *rng.uniform(-2.0, 2.0, 2),
            rng.uniform(-math.pi, math.pi),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-2.0, 2.0),
        )
        goal = tuple(rng.uniform(-6.0, 10.0, 2))
        situation = make_situation(t, _random_estimate(rng, t, make_estimate), robot, goal)
        command = controller.command(situation)
        step = controller.dt_s
        assert abs(command.v_mps) <= limits.max_speed_mps + LIMIT_TOL
        assert abs(command.omega_radps) <= limits.max_turn_rate_radps + LIMIT_TOL
        half = PowerBot.load().wheel_separation_m / 2
        for wheel in (
            command.v_mps - half * command.omega_radps,
            command.v_mps + half * command.omega_radps,
        ):
            assert abs(wheel) <= limits.max_wheel_speed_mps + LIMIT_TOL
        # Acceleration from the robot's state, unless the speed or wheel clips cut it further
        # (they only ever bring the command toward zero).
        assert (
            abs(command.v_mps) <= abs(robot.v_mps) + limits.max_acceleration_mps2 * step + LIMIT_TOL
        )
        seen_modes.add(getattr(controller, "mode", None))
    if name in ("guidance", "immediate-turn"):
        assert {"turning", "cruise", "speed"} <= seen_modes
