"""Eqs. 17-18 against hand-computed angles, the branch near ±π, and the corridor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from control.geometry import (
    collision_check,
    in_corridor,
    lateral_offset,
    relative_velocity_direction,
    tangent_directions,
    wrap_angle,
)
from robot.base import BaseState

ANGLE_TOL = 1e-12
D_R = 0.8
ROBOT = BaseState(0.0, 0.0, 0.0, 0.5, 0.0)  # at the origin, heading +x at 0.5 m/s
ALPHA = math.asin(0.8 / 5.0)  # half-angle of the circle seen from (5, 0): 0.16069 rad


def test_wrap_angle_maps_to_minus_pi_exclusive_pi_inclusive() -> None:
    assert wrap_angle(math.pi) == pytest.approx(math.pi, abs=ANGLE_TOL)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi, abs=ANGLE_TOL)
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi, abs=ANGLE_TOL)
    assert wrap_angle(-0.5 - 4 * math.pi) == pytest.approx(-0.5, abs=ANGLE_TOL)
    assert wrap_angle(2 * math.pi - 0.1) == pytest.approx(-0.1, abs=ANGLE_TOL)


def test_relative_velocity_of_an_oncoming_leg_points_straight_back() -> None:
    # v_rel = (-1.3, 0) - (0.5, 0) = (-1.8, 0): ψ = π.
    assert relative_velocity_direction((-1.3, 0.0), ROBOT) == pytest.approx(math.pi)


def test_relative_velocity_is_measured_from_the_robots_heading() -> None:
    # Heading +y at 1 m/s; a leg moving (-1, 1): v_rel = (-1, 0), world direction π, relative
    # to the heading π - π/2 = π/2 (to the robot's left).
    robot = BaseState(0.0, 0.0, math.pi / 2, 1.0, 0.0)
    assert relative_velocity_direction((-1.0, 1.0), robot) == pytest.approx(math.pi / 2)
    # A leg moving with the robot, a bit faster: straight ahead, 0.
    assert relative_velocity_direction((0.0, 1.5), robot) == pytest.approx(0.0, abs=ANGLE_TOL)


def test_tangents_from_a_point_ahead_are_pi_minus_and_plus_alpha() -> None:
    phi_a, phi_b = tangent_directions((5.0, 0.0), ROBOT, D_R)
    # α = asin(0.8 / 5) = 0.160690653 rad, by hand.
    assert phi_a == pytest.approx(math.pi - 0.160690653, abs=1e-9)
    assert phi_b == pytest.approx(math.pi + 0.160690653, abs=1e-9)
    assert phi_a < phi_b


def test_tangents_follow_the_robot_pose() -> None:
    # Robot at (1, 1) heading +y; start point (4, 5), 5 m away: β = atan2(-4, -3) - π/2.
    robot = BaseState(1.0, 1.0, math.pi / 2, 0.0, 0.0)
    beta = wrap_angle(math.atan2(-4.0, -3.0) - math.pi / 2)
    phi_a, phi_b = tangent_directions((4.0, 5.0), robot, 1.0)
    assert phi_a == pytest.approx(beta - math.asin(1.0 / 5.0))
    assert phi_b == pytest.approx(beta + math.asin(1.0 / 5.0))


def test_inside_the_circle_the_cone_is_the_whole_half_plane_toward_the_robot() -> None:
    phi_a, phi_b = tangent_directions((0.5, 0.0), ROBOT, D_R)
    assert (phi_a, phi_b) == pytest.approx((math.pi / 2, 3 * math.pi / 2))
    assert collision_check(
        (0.5, 0.0), (-0.1, 0.9), ROBOT, D_R
    ).possible  # v_rel (-0.6, 0.9): ψ = 2.16 rad
    assert not collision_check((0.5, 0.0), (1.0, 0.1), ROBOT, D_R).possible  # moving away


def test_head_on_leg_is_a_possible_collision_at_the_cone_midpoint() -> None:
    check = collision_check((5.0, 0.0), (-1.3, 0.0), ROBOT, D_R)
    assert check.possible
    assert check.psi == pytest.approx(math.pi)
    assert (check.phi_a, check.phi_b) == pytest.approx((math.pi - ALPHA, math.pi + ALPHA))
    assert check.midpoint == pytest.approx(math.pi)
    assert check.side == 1  # ψ at the midpoint belongs to eq. 22
    assert check.deviation_a == pytest.approx(-ALPHA)
    assert check.deviation_b == pytest.approx(-ALPHA)


def test_leg_drifting_left_has_psi_below_pi_and_is_nearer_phi_a() -> None:
    # v_rel = (-1.8, 0.2): ψ = π - atan(0.2 / 1.8) = π - 0.110657.
    check = collision_check((5.0, 0.0), (-1.3, 0.2), ROBOT, D_R)
    drift = math.atan2(0.2, 1.8)
    assert check.psi == pytest.approx(math.pi - drift)
    assert check.possible
    assert check.side == -1
    assert check.deviation_a == pytest.approx(drift - ALPHA)  # -0.050033
    assert check.deviation_a == pytest.approx(-0.0500334, abs=1e-7)
    assert check.deviation_b == pytest.approx(-drift - ALPHA)


def test_leg_drifting_right_is_put_on_the_branch_above_pi() -> None:
    # v_rel = (-1.8, -0.2): atan2 gives -π + 0.110657; on β's branch that is π + 0.110657.
    raw = relative_velocity_direction((-1.3, -0.2), ROBOT)
    assert raw == pytest.approx(-math.pi + math.atan2(0.2, 1.8))
    check = collision_check((5.0, 0.0), (-1.3, -0.2), ROBOT, D_R)
    assert check.psi == pytest.approx(math.pi + math.atan2(0.2, 1.8))
    assert check.possible  # a plain comparison of the wrapped raw ψ with φa would say no
    assert not (check.phi_a <= raw <= check.phi_b)
    assert check.side == 1
    assert check.deviation_b == pytest.approx(math.atan2(0.2, 1.8) - ALPHA)


def test_leg_drifting_enough_misses_the_circle_eq_17() -> None:
    # atan(0.3 / 1.8) = 0.165149 > α = 0.160691: ψ < φa.
    check = collision_check((5.0, 0.0), (-1.3, 0.3), ROBOT, D_R)
    assert not check.possible
    assert check.deviation_a == pytest.approx(math.atan2(0.3, 1.8) - ALPHA)
    assert check.deviation_a > 0.0
    assert not collision_check((5.0, 0.0), (-1.3, -0.3), ROBOT, D_R).possible


def test_branch_around_beta_just_below_minus_pi() -> None:
    # Start point slightly right of the axis: β = atan2(-0.01, -5) = -π + 0.002 (wrapped), so
    # φa < -π; an exactly oncoming leg (raw ψ = π) is carried to -π, inside the cone.
    start = (5.0, 0.01)
    beta = math.atan2(-0.01, -5.0)
    check = collision_check(start, (-1.3, 0.0), ROBOT, D_R)
    assert beta == pytest.approx(-math.pi + 0.002, abs=1e-6)
    assert check.phi_a < -math.pi < check.phi_b
    assert check.psi == pytest.approx(-math.pi)
    assert check.possible
    assert check.side == -1  # ψ = -π is below the midpoint β = -π + 0.002


def test_eq_18_agrees_with_the_relative_motion_line_passing_within_d_r(
    rng: np.random.Generator,
) -> None:
    # In the robot's frame the robot stands still: a collision is possible iff the ray from the
    # start point along v_rel comes within D_R of the centre (a reference independent of angles).
    agreed = 0
    for _ in range(3000):
        robot = BaseState(*rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi), rng.uniform(0, 2))
        start = rng.uniform(-6, 6, 2)
        velocity = rng.uniform(-2, 2, 2)
        here = np.array([robot.x_m, robot.y_m])
        relative = velocity - robot.v_mps * np.array(
            [math.cos(robot.yaw_rad), math.sin(robot.yaw_rad)]
        )
        offset = here - start
        distance = float(np.hypot(*offset))
        if distance <= D_R:
            continue
        t_star = max(0.0, float(offset @ relative) / float(relative @ relative))
        closest = float(np.hypot(*(start + relative * t_star - here)))
        if abs(closest - D_R) < 1e-9:
            continue
        check = collision_check(start, velocity, robot, D_R)
        assert check.possible == (closest < D_R)
        assert check.phi_a < check.phi_b
        assert abs(check.psi - (check.phi_a + check.phi_b) / 2) <= math.pi + 1e-12
        agreed += 1
    assert agreed > 2500


def test_corridor_is_a_band_along_the_path_ahead_of_its_start() -> None:
    start, goal = (0.0, 0.0), (10.0, 0.0)
    assert in_corridor((5.0, 0.9), start, goal, 1.0)
    assert in_corridor((5.0, -1.0), start, goal, 1.0)  # on the edge
    assert not in_corridor((5.0, 1.1), start, goal, 1.0)
    assert not in_corridor((-0.5, 0.0), start, goal, 1.0)  # behind the start
    assert in_corridor((15.0, 0.0), start, goal, 1.0)  # the line is infinite ahead


def test_lateral_offset_is_positive_left_of_the_path() -> None:
    assert lateral_offset((5.0, 0.9), (0.0, 0.0), (10.0, 0.0)) == pytest.approx(0.9)
    assert lateral_offset((5.0, -0.4), (0.0, 0.0), (10.0, 0.0)) == pytest.approx(-0.4)
    # Along (0, 0) → (3, 4), e = (0.6, 0.8): (0, 5) is 0.6·5 = 3 m to the left, 4 m along.
    assert lateral_offset((0.0, 5.0), (0.0, 0.0), (3.0, 4.0)) == pytest.approx(3.0)
    assert in_corridor((0.0, 5.0), (0.0, 0.0), (3.0, 4.0), 3.0)
    assert not in_corridor((0.0, 5.0), (0.0, 0.0), (3.0, 4.0), 2.9)


def test_a_path_without_length_or_a_negative_width_is_refused() -> None:
    with pytest.raises(ValueError, match="no length"):
        in_corridor((1.0, 0.0), (2.0, 2.0), (2.0, 2.0), 1.0)
    with pytest.raises(ValueError, match="half_width_m"):
        in_corridor((1.0, 0.0), (0.0, 0.0), (2.0, 2.0), -1.0)
    with pytest.raises(ValueError, match="radius_m"):
        tangent_directions((5.0, 0.0), ROBOT, 0.0)
    with pytest.raises(ValueError, match="start_xy"):
        collision_check((5.0, math.nan), (-1.3, 0.0), ROBOT, D_R)
