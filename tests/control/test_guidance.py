"""Voluntary guidance: eq. 20 or 22 at t_avo, the hold of one T, recovery by eq. 24."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from control.baselines import ImmediateTurn
from control.controller import CruiseParameters, Situation
from control.geometry import collision_check
from control.guidance import (
    GuidanceMode,
    GuidanceParameters,
    Trigger,
    TurnForm,
    VoluntaryGuidance,
    turn_rate,
)
from control.speed import choose_speed
from estimation.tracker import PedestrianEstimate
from robot.base import BaseState, DriveLimits

DT = 1 / 75
D_R = 0.8
ROBOT = BaseState(0.0, 0.0, 0.0, 0.5, 0.0)
ALPHA = math.asin(0.8 / 5.0)  # the judgement circle seen from (5, 0): 0.160691 rad
DRIFT = math.atan2(0.2, 1.8)  # v_rel = (-1.8, ±0.2): 0.110657 rad off the axis
PASSES_RIGHT = (-1.3, -0.2)  # ψ = π + DRIFT: nearer φb (eq. 22), the robot should turn left
PASSES_LEFT = (-1.3, 0.2)  # ψ = π - DRIFT: nearer φa (eq. 20), the robot should turn right
CLEAR = (-1.3, 1.0)  # ψ = π - 0.507: outside the cone (eq. 17)
OMEGA_TOL = 1e-12

EstimateFactory = Callable[..., PedestrianEstimate]
SituationFactory = Callable[..., Situation]


def _guidance(quick_limits: DriveLimits, **kwargs: object) -> VoluntaryGuidance:
    cruise = CruiseParameters(limits=quick_limits)
    return VoluntaryGuidance(GuidanceParameters(cruise=cruise, **kwargs))  # type: ignore[arg-type]


def _kinds(controller: VoluntaryGuidance) -> list[str]:
    return [event.kind for event in controller.events]


def test_eq_20_turns_right_by_c2_times_phi_a_minus_psi_in_both_forms() -> None:
    check = collision_check((5.0, 0.0), PASSES_LEFT, ROBOT, D_R)
    assert check.side == -1
    expected = 2.0 * (DRIFT - ALPHA)  # c2 (φa - ψ) = 2 (-0.050033) = -0.100067 rad/s
    assert expected == pytest.approx(-0.100067, abs=1e-6)
    assert turn_rate(check, 2.0, TurnForm.CORRECTED) == pytest.approx(expected)
    assert turn_rate(check, 2.0, TurnForm.SEED) == pytest.approx(expected)


def test_eq_22_as_printed_turns_right_and_corrected_turns_left() -> None:
    check = collision_check((5.0, 0.0), PASSES_RIGHT, ROBOT, D_R)
    assert check.side == 1
    seed = turn_rate(check, 2.0, TurnForm.SEED)  # c2 (ψ - φb)
    corrected = turn_rate(check, 2.0, TurnForm.CORRECTED)  # c2 (φb - ψ)
    assert seed == pytest.approx(2.0 * (DRIFT - ALPHA))
    assert corrected == pytest.approx(2.0 * (ALPHA - DRIFT))
    assert seed < 0.0 < corrected
    # The corrected sign is the one that clears: all angles are taken from the heading, so a
    # turn acts through v_rel only; heading 0.1 rad left moves ψ up, toward φb and out.
    left = collision_check((5.0, 0.0), PASSES_RIGHT, BaseState(0.0, 0.0, 0.1, 0.5, 0.0), D_R)
    right = collision_check((5.0, 0.0), PASSES_RIGHT, BaseState(0.0, 0.0, -0.1, 0.5, 0.0), D_R)
    assert right.deviation_b < check.deviation_b < left.deviation_b


def _landing_run(
    controller: VoluntaryGuidance,
    make_estimate: EstimateFactory,
    make_situation: SituationFactory,
    velocity: tuple[float, float],
    landing_scan: int = 10,
) -> list[float]:
    """The requested ω at scans 0 .. landing_scan, a landing at the last.

    The right leg swings at (5, 0); at the landing scan the left one lifts off at (5, 0),
    moving as the right did.
    """
    omegas = []
    for k in range(landing_scan + 1):
        if k < landing_scan:
            estimate = make_estimate(
                k * DT, idling="right", right=((5.0, 0.0), velocity), left=((5.3, 0.2), (0.0, 0.0))
            )
        else:
            estimate = make_estimate(
                k * DT,
                idling="left",
                landing="right",
                right=((5.3, -0.2), (0.0, 0.0)),
                left=((5.0, 0.0), velocity),
            )
        controller.command(make_situation(k * DT, estimate))
        assert controller.requested is not None
        omegas.append(controller.requested.omega_radps)
    return omegas


def test_the_turn_starts_exactly_at_the_scan_with_a_landing(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    omegas = _landing_run(controller, make_estimate, make_situation, PASSES_RIGHT)
    assert omegas[:10] == [0.0] * 10  # collision possible: straight on, waiting for t_avo
    assert _kinds(controller) == ["turn_start"]
    event = controller.events[0]
    assert event.time_s == 10 * DT
    assert event.direction == 1  # the walker passes on the robot's right: turn left
    assert "eq. 22" in event.detail
    assert omegas[10] == pytest.approx(2.0 * (ALPHA - DRIFT))
    assert controller.mode == "turning"
    # At the landing ψ is the landed (right) foot's mean velocity while it idled, from the
    # other foot, where the next swing starts.
    assert controller.psi_source == "right swing"
    np.testing.assert_allclose(controller.swing_start, [5.0, 0.0])


def test_the_seed_form_turns_toward_the_side_the_walker_passes(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits, form=TurnForm.SEED)
    omegas = _landing_run(controller, make_estimate, make_situation, PASSES_RIGHT)
    assert omegas[10] == pytest.approx(2.0 * (DRIFT - ALPHA))
    assert controller.events[0].direction == -1


def test_eq_20_turns_right_at_the_landing(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits, c2=3.0)
    omegas = _landing_run(controller, make_estimate, make_situation, PASSES_LEFT)
    assert omegas[10] == pytest.approx(3.0 * (DRIFT - ALPHA))
    assert controller.events[0].direction == -1
    assert "eq. 20" in controller.events[0].detail


def test_at_a_landing_with_no_idling_leg_psi_comes_from_the_body(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    estimate = make_estimate(
        0.0,
        idling=None,
        landing="right",
        right=((5.2, -0.1), (0.0, 0.0)),
        left=((4.8, 0.1), (-0.4, 0.0)),
        body_position=(5.0, 0.0),
        body_velocity=PASSES_RIGHT,
    )
    controller.command(make_situation(0.0, estimate))
    assert controller.psi_source == "body"
    np.testing.assert_allclose(controller.swing_start, [5.0, 0.0])
    assert controller.requested is not None
    assert controller.requested.omega_radps == pytest.approx(2.0 * (ALPHA - DRIFT))


def test_the_hold_lasts_one_cycle_at_constant_omega_then_recovers_by_eq_24(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    first = make_estimate(0.0, idling="left", landing="right", left=((5.0, 0.0), PASSES_RIGHT))
    controller.command(make_situation(0.0, first))
    held = controller.hold_omega_radps
    assert held == pytest.approx(2.0 * (ALPHA - DRIFT))
    assert controller.hold_until_s == pytest.approx(1.1)
    # The turned robot; the walker now clear (eq. 17), a shorter learned T, a landing mid-hold.
    robot = BaseState(1.0, 0.1, 0.2, 0.5, held)
    theta_g = math.atan2(0.0 - 0.1, 10.0 - 1.0) - 0.2
    k = 1
    while k * DT <= 0.0 + 1.1:
        estimate = make_estimate(
            k * DT,
            idling="right",
            landing="left" if k == 40 else None,
            right=((4.0, 0.0), CLEAR),
            cycle_s=0.7,
        )
        command = controller.command(make_situation(k * DT, estimate, robot))
        assert controller.mode == "turning"
        assert command.omega_radps == held  # ω_k = ω_{k-1}, exactly
        assert command.v_mps == pytest.approx(0.5)
        k += 1
    assert k == 83  # 1.1 s at 75 Hz: scans 1-82 hold
    assert _kinds(controller) == ["turn_start"]
    estimate = make_estimate(k * DT, idling="right", right=((4.0, 0.0), CLEAR))
    command = controller.command(make_situation(k * DT, estimate, robot))
    assert _kinds(controller) == ["turn_start", "hold_end", "recover"]
    assert controller.mode == "recovering"
    assert command.omega_radps == pytest.approx(1.5 * theta_g)
    assert command.omega_radps < 0.0  # back toward the goal, to the right
    assert controller.events[-1].direction == -1


def test_a_collision_still_possible_after_the_hold_means_straight_on_until_the_next_landing(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits, c2=1.0)
    head_on = {"idling": "left", "left": ((5.0, 0.0), PASSES_RIGHT), "cycle_s": 0.5}
    controller.command(make_situation(0.0, make_estimate(0.0, landing="right", **head_on)))
    omegas = []
    for k in range(1, 60):
        landing = "left" if k == 50 else None
        command = controller.command(
            make_situation(k * DT, make_estimate(k * DT, landing=landing, **head_on))
        )
        omegas.append(command.omega_radps)
    # Scans 1-37 hold (0.5 s), 38-49 straight on, 50 turns again (the left foot has not
    # landed before, so ψ is still the leg's velocity, not its stride's).
    assert omegas[:37] == [pytest.approx(ALPHA - DRIFT)] * 37
    assert omegas[37:49] == [0.0] * 12
    assert omegas[49] == pytest.approx(ALPHA - DRIFT)
    assert _kinds(controller) == ["turn_start", "hold_end", "turn_start"]
    assert [e.time_s for e in controller.events] == [0.0, 38 * DT, 50 * DT]
    assert controller.mode == "turning"


def _detection_run(
    controller: VoluntaryGuidance,
    make_estimate: EstimateFactory,
    make_situation: SituationFactory,
) -> None:
    """No landing ever; clear for scans 0-4, on a collision course from scan 5."""
    for k in range(12):
        velocity = (-1.3, 0.5) if k < 5 else PASSES_LEFT
        estimate = make_estimate(k * DT, idling="right", right=((5.0, 0.0), velocity))
        controller.command(make_situation(k * DT, estimate))


def test_the_detection_trigger_turns_at_the_first_collision_possible_scan(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = ImmediateTurn(GuidanceParameters(cruise=CruiseParameters(limits=quick_limits)))
    assert controller.parameters.trigger is Trigger.DETECTION
    _detection_run(controller, make_estimate, make_situation)
    assert _kinds(controller) == ["turn_start"]
    assert controller.events[0].time_s == 5 * DT
    assert controller.hold_omega_radps == pytest.approx(2.0 * (DRIFT - ALPHA))
    # The landing trigger on the same scans waits.
    waiting = _guidance(quick_limits)
    _detection_run(waiting, make_estimate, make_situation)
    assert waiting.events == []
    assert waiting.mode == "waiting"


def test_a_landing_without_a_possible_collision_starts_nothing(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    estimate = make_estimate(0.0, idling="left", landing="right", left=((5.0, 0.0), CLEAR))
    command = controller.command(make_situation(0.0, estimate))
    assert controller.events == []
    assert controller.mode == "cruise"
    assert command.omega_radps == pytest.approx(0.0, abs=OMEGA_TOL)


def test_outside_the_corridor_speed_control_takes_over(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    # Body at (5, 3): 3 m off the path (half width 1 m); its legs head for the robot.
    toward = (-1.3, -0.78)
    estimate = make_estimate(
        0.0,
        idling="left",
        landing="right",
        right=((5.0, 3.1), (0.0, 0.0)),
        left=((5.0, 2.9), toward),
        body_velocity=(-0.65, -0.39),
    )
    robot = BaseState(0.0, 0.0, 0.05, 0.5, 0.0)
    command = controller.command(make_situation(0.0, estimate, robot))
    assert controller.mode == "speed"
    assert "turn_start" not in _kinds(controller)
    speed, _ = choose_speed((0.0, 0.0), 0.05, (5.0, 3.0), (-0.65, -0.39), 0.5)
    assert command.v_mps == pytest.approx(speed)
    assert command.omega_radps == pytest.approx(1.5 * (0.0 - 0.05))


def test_without_a_pedestrian_it_drives_to_the_goal(
    quick_limits: DriveLimits, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    robot = BaseState(0.0, 0.0, 0.3, 0.5, 0.0)
    command = controller.command(make_situation(0.0, None, robot, goal=(4.0, 4.0)))
    assert controller.mode == "cruise"
    assert command.v_mps == pytest.approx(0.5)
    assert command.omega_radps == pytest.approx(1.5 * (math.pi / 4 - 0.3))


def test_the_swing_start_is_where_the_idling_leg_was_first_seen_idling(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    steps = [
        ("right", ((5.0, 0.0), (-1.3, 0.0)), ((5.3, 0.2), (0.0, 0.0)), [5.0, 0.0]),
        ("right", ((4.98, 0.0), (-1.3, 0.0)), ((5.3, 0.2), (0.0, 0.0)), [5.0, 0.0]),
        ("left", ((4.6, -0.1), (0.0, 0.0)), ((5.3, 0.2), (-1.3, 0.0)), [5.3, 0.2]),
        ("left", ((4.6, -0.1), (0.0, 0.0)), ((5.2, 0.2), (-1.3, 0.0)), [5.3, 0.2]),
    ]
    for k, (idling, right, left, start) in enumerate(steps):
        estimate = make_estimate(k * DT, idling=idling, right=right, left=left)
        controller.command(make_situation(k * DT, estimate))
        assert controller.psi_source == idling
        np.testing.assert_allclose(controller.swing_start, start)


def test_in_double_support_a_leg_faster_than_v_min_stands_in_for_the_idling_leg(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits, v_min_mps=0.6)
    fast = make_estimate(0.0, idling=None, right=((5.0, 0.0), (-0.7, 0.0)))
    controller.command(make_situation(0.0, fast))
    assert controller.psi_source == "right"
    # The same leg at this scan's landing is not the idling one; nor is a leg at 0.5 m/s.
    landed = make_estimate(DT, idling=None, landing="right", right=((5.0, 0.0), (-0.7, 0.0)))
    controller.command(make_situation(DT, landed))
    assert controller.psi_source == "body"
    slow = make_estimate(2 * DT, idling=None, right=((5.0, 0.0), (-0.5, 0.0)))
    controller.command(make_situation(2 * DT, slow))
    assert controller.psi_source == "body"


def test_a_hold_runs_its_cycle_when_the_track_is_lost(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    first = make_estimate(
        0.0, idling="left", landing="right", left=((5.0, 0.0), PASSES_RIGHT), cycle_s=0.21
    )
    controller.command(make_situation(0.0, first))
    held = controller.hold_omega_radps
    turned = BaseState(0.0, 0.0, 0.1, 0.5, held)
    omegas = [
        controller.command(make_situation(k * DT, None, turned)).omega_radps for k in range(1, 17)
    ]
    assert omegas[:15] == [held] * 15  # 0.21 s: 15 scans
    assert omegas[15] == pytest.approx(1.5 * -0.1)
    assert _kinds(controller) == ["turn_start", "hold_end", "recover"]


def test_reset_forgets_the_turn_and_the_path(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    controller = _guidance(quick_limits)
    _landing_run(controller, make_estimate, make_situation, PASSES_RIGHT)
    controller.reset()
    assert controller.events == []
    assert controller.mode is GuidanceMode.CRUISE
    assert controller.hold_until_s is None
    assert controller.swing_start is None
    omegas = _landing_run(controller, make_estimate, make_situation, PASSES_RIGHT)
    assert omegas[10] == pytest.approx(2.0 * (ALPHA - DRIFT))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("judgement_radius_m", 0.0),
        ("c2", -1.0),
        ("corridor_half_width_m", -0.1),
        ("v_min_mps", 0.0),
        ("form", "seed"),
        ("trigger", "landing"),
    ],
)
def test_guidance_parameters_out_of_range_name_the_field(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        GuidanceParameters(**{field: value})  # type: ignore[arg-type]


@pytest.mark.parametrize(("lateral_m", "direction"), [(0.08, -1), (-0.08, 1)])
def test_at_a_landing_psi_is_the_landed_foots_velocity_since_its_previous_landing(
    quick_limits: DriveLimits,
    make_estimate: EstimateFactory,
    make_situation: SituationFactory,
    lateral_m: float,
    direction: int,
) -> None:
    # A head-on walker's left foot lands at (5.7, 0), swings 0.7 m towards the robot and
    # lands 8 cm to one side: the robot turns away from the side the walker drifts to.
    controller = _guidance(quick_limits, c2=1.0)
    swing_s = 0.45
    scans = round(swing_s / DT)
    for k in range(scans + 1):
        f = k / scans
        position = (5.7 - 0.7 * f, lateral_m * f)
        landing = "left" if k in (0, scans) else None
        velocity = (0.0, 0.0) if landing else (-0.7 / swing_s, lateral_m / swing_s)
        idling = None if landing else "left"
        estimate = make_estimate(
            k * DT,
            idling=idling,
            landing=landing,
            left=(position, velocity),
            right=((5.35, -0.05), (0.0, 0.0)),
            cycle_s=1.1,
        )
        # A robot standing still: no collision is possible while the feet are at rest.
        controller.command(make_situation(k * DT, estimate, robot=BaseState()))
    assert controller.psi_source == "left swing"
    turns = [e for e in controller.events if e.kind == "turn_start"]
    assert len(turns) == 1 and turns[0].time_s == pytest.approx(scans * DT)
    assert turns[0].direction == direction
    # v_rel = (landing - previous landing) / T_i - v_robot (0), on the branch around the line
    # of sight (the direction does not depend on T_i with the robot still).
    expected = math.atan2(lateral_m / (scans * DT), -0.7 / (scans * DT))
    assert controller.last_check is not None
    psi = controller.last_check.psi  # the check made at t_avo
    assert math.remainder(psi - expected, math.tau) == pytest.approx(0.0, abs=1e-9)


def test_a_stride_spanning_a_missed_landing_counts_two_swings(
    quick_limits: DriveLimits, make_estimate: EstimateFactory, make_situation: SituationFactory
) -> None:
    # The left foot lands at (6.4, 0), its next landing is missed, and it lands again two
    # cycles later at (5.0, 0.16): two swings of 0.7 m and 8 cm. With the robot moving, ψ
    # depends on the speed: the swings' mean velocity is the displacement over 2 T_i.
    controller = _guidance(quick_limits, c2=1.0)
    cycle, idle = 1.1, 0.44
    robot = BaseState(0.0, 0.0, 0.0, 0.5, 0.0)
    for t, position, landing in ((0.0, (6.4, 0.0), "left"), (2 * cycle, (5.0, 0.16), "left")):
        estimate = make_estimate(
            t,
            idling=None,
            landing=landing,
            left=(position, (0.0, 0.0)),
            right=((5.35, -0.05), (0.0, 0.0)),
            cycle_s=cycle,
        )
        controller.command(make_situation(t, estimate, robot=robot))
    assert controller.psi_source == "left swing"
    assert controller.last_check is not None
    velocity = np.array([-1.4, 0.16]) / (2 * idle)  # the factory's T_i is 0.4 T
    expected = math.atan2(velocity[1], velocity[0] - 0.5)
    assert math.remainder(controller.last_check.psi - expected, math.tau) == pytest.approx(
        0.0, abs=1e-9
    )
