"""Collision possibility (seed eqs. 17-18) and the corridor along the robot's path.

All directions are angles in the horizontal plane measured anticlockwise from the robot's
heading (the seed: "the reference line of the arguments ... is the direction of movement of
the robot") [rad]:

- ψ, the direction of the idling leg's velocity relative to the robot,
  ``v_rel = v_leg - v_robot`` with ``v_robot = v (cos yaw, sin yaw)``;
- β, the direction from the point where the idling leg started its swing to the robot's
  turning centre, and α = asin(D_R / distance), the half-angle under which that point sees the
  robot's judgement circle of radius D_R;
- φa = β - α and φb = β + α (φa < φb), the two tangents from that point to the circle.

A collision is possible iff φa ≤ ψ ≤ φb (eq. 18) and impossible iff ψ < φa or φb < ψ
(eq. 17). For an oncoming pedestrian β and ψ are both near ±π, where a plain wrap to
(-π, π] puts them on different branches (ψ = -3.1 and φb = 3.3 compare wrongly), so ψ is
carried onto the branch around β: ψ := β + wrap(ψ - β), φa, φb := β ∓ α. Then φa < φb
always and |ψ - β| ≤ π, and eq. 18 is a plain comparison.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot.base import BaseState

__all__ = [
    "STILL_MPS",
    "CollisionCheck",
    "collision_check",
    "in_corridor",
    "lateral_offset",
    "relative_velocity_direction",
    "tangent_directions",
    "wrap_angle",
]

STILL_MPS = 1e-6
"""A relative speed below this has no direction: no collision is possible [m/s]."""

_DEGENERATE_M = 1e-12


def wrap_angle(angle_rad: float) -> float:
    """The angle wrapped to (-π, π] [rad]."""
    wrapped = math.remainder(float(angle_rad), math.tau)
    return wrapped + math.tau if wrapped <= -math.pi else wrapped


def _xy(value: np.ndarray | tuple[float, float], name: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (2,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be a finite (x, y) pair, got {value!r}")
    return array


def relative_velocity_direction(
    leg_velocity_world: np.ndarray | tuple[float, float], robot: BaseState
) -> float:
    """ψ: the direction of the leg's velocity relative to the robot, from its heading [rad].

    ψ = atan2(v_rel,y, v_rel,x) - yaw, wrapped to (-π, π], with
    v_rel = v_leg - v (cos yaw, sin yaw). A zero relative velocity has no direction (atan2
    gives -yaw); :func:`collision_check` reports no collision possible for it.

    Args:
        leg_velocity_world: (v_x, v_y) of the leg in the world [m/s].
        robot: The robot's pose and forward speed.
    """
    velocity = _xy(leg_velocity_world, "leg_velocity_world")
    relative_x = velocity[0] - robot.v_mps * math.cos(robot.yaw_rad)
    relative_y = velocity[1] - robot.v_mps * math.sin(robot.yaw_rad)
    return wrap_angle(math.atan2(relative_y, relative_x) - robot.yaw_rad)


def _bearing_to_robot(start: np.ndarray, robot: BaseState) -> tuple[float, float]:
    """β [rad] (from the robot's heading, wrapped) and the distance [m] from start to robot."""
    dx, dy = robot.x_m - start[0], robot.y_m - start[1]
    return wrap_angle(math.atan2(dy, dx) - robot.yaw_rad), math.hypot(dx, dy)


def tangent_directions(
    start_xy: np.ndarray | tuple[float, float], robot: BaseState, radius_m: float
) -> tuple[float, float]:
    """(φa, φb): the tangents from the swing's start point to the judgement circle [rad].

    φa = β - α, φb = β + α with β the direction from the start point to the robot's centre
    (from its heading, in (-π, π]) and α = asin(D_R / distance); so φa < φb, and either may lie
    outside (-π, π] (they are on the branch around β).

    Inside the circle (distance ≤ D_R) there is no tangent: every direction into the half
    plane toward the robot's centre comes closer than D_R, so (β - π/2, β + π/2) is returned
    (the limit of α → π/2) instead of raising. At the centre itself β is atan2(0, 0) = 0 - yaw.

    Args:
        start_xy: Where the idling leg started its swing, world (x, y) [m].
        robot: The robot's pose.
        radius_m: D_R, the judgement circle's radius [m], > 0.
    """
    if not (radius_m > 0.0 and math.isfinite(radius_m)):
        raise ValueError(f"radius_m must be a finite number > 0 m, got {radius_m!r}")
    beta, distance = _bearing_to_robot(_xy(start_xy, "start_xy"), robot)
    alpha = math.pi / 2 if distance <= radius_m else math.asin(radius_m / distance)
    return beta - alpha, beta + alpha


@dataclass(frozen=True)
class CollisionCheck:
    """Eqs. 17-18 at one instant, all angles on one branch around β [rad].

    Attributes:
        psi: ψ, the relative velocity's direction from the robot's heading [rad].
        phi_a: φa, the right-hand tangent (the smaller angle) [rad].
        phi_b: φb, the left-hand tangent [rad].
        possible: Eq. 18, φa ≤ ψ ≤ φb: a collision is possible.
        side: -1 if ψ is below the cone's midpoint (φa is the nearer boundary: eq. 20),
            +1 otherwise (φb is nearer: eq. 22).
        deviation_a: φa - ψ [rad]; ≤ 0 inside the cone.
        deviation_b: ψ - φb [rad]; ≤ 0 inside the cone.
    """

    psi: float
    phi_a: float
    phi_b: float
    possible: bool
    side: int
    deviation_a: float
    deviation_b: float

    @property
    def midpoint(self) -> float:
        """φa + (φb - φa) / 2, the boundary between eqs. 20 and 22 [rad]."""
        return self.phi_a + (self.phi_b - self.phi_a) / 2


def collision_check(
    start_xy: np.ndarray | tuple[float, float],
    leg_velocity: np.ndarray | tuple[float, float],
    robot: BaseState,
    radius_m: float,
) -> CollisionCheck:
    """Whether the leg, moving as it does relative to the robot, can hit its circle (eq. 18).

    Args:
        start_xy: Where the idling leg started its swing, world (x, y) [m].
        leg_velocity: The leg's velocity in the world [m/s].
        robot: The robot's pose and forward speed.
        radius_m: D_R, the judgement circle's radius [m].
    """
    start = _xy(start_xy, "start_xy")
    phi_a, phi_b = tangent_directions(start, robot, radius_m)
    beta = (phi_a + phi_b) / 2
    psi = beta + wrap_angle(relative_velocity_direction(leg_velocity, robot) - beta)
    velocity = _xy(leg_velocity, "leg_velocity")
    relative = velocity - robot.v_mps * np.array([math.cos(robot.yaw_rad), math.sin(robot.yaw_rad)])
    # Nothing moves relative to the robot: the leg never reaches the circle (ψ is undefined).
    moving = float(np.hypot(*relative)) > STILL_MPS
    return CollisionCheck(
        psi=psi,
        phi_a=phi_a,
        phi_b=phi_b,
        possible=moving and phi_a <= psi <= phi_b,
        side=-1 if psi < beta else 1,
        deviation_a=phi_a - psi,
        deviation_b=psi - phi_b,
    )


def _path_frame(
    path_start_xy: np.ndarray | tuple[float, float], path_end_xy: np.ndarray | tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    start = _xy(path_start_xy, "path_start_xy")
    direction = _xy(path_end_xy, "path_end_xy") - start
    length = float(np.hypot(*direction))
    if length < _DEGENERATE_M:
        raise ValueError(
            f"the path from {path_start_xy!r} to {path_end_xy!r} has no length (< 1e-12 m); "
            "it has no direction"
        )
    return start, direction / length


def lateral_offset(
    point_xy: np.ndarray | tuple[float, float],
    path_start_xy: np.ndarray | tuple[float, float],
    path_end_xy: np.ndarray | tuple[float, float],
) -> float:
    """Signed distance of the point from the line through start → end [m], + on the left.

    ``e × (p - s)`` with ``e`` the unit direction from start to end.

    Raises:
        ValueError: If start and end coincide.
    """
    start, direction = _path_frame(path_start_xy, path_end_xy)
    offset = _xy(point_xy, "point_xy") - start
    return float(direction[0] * offset[1] - direction[1] * offset[0])


def in_corridor(
    point_xy: np.ndarray | tuple[float, float],
    path_start_xy: np.ndarray | tuple[float, float],
    path_end_xy: np.ndarray | tuple[float, float],
    half_width_m: float,
) -> bool:
    """Whether the point is in the corridor along the robot's path (seed §3.2).

    Inside means: its perpendicular distance to the infinite line through start → end is at
    most the half width, and it is not behind the start (projection on the direction ≥ 0).

    Args:
        point_xy: The point, world (x, y) [m].
        path_start_xy: Where the robot's path starts [m].
        path_end_xy: Where it ends (the goal) [m].
        half_width_m: Half the corridor's width [m], ≥ 0.

    Raises:
        ValueError: If start and end coincide or the half width is negative.
    """
    if not (half_width_m >= 0.0 and math.isfinite(half_width_m)):
        raise ValueError(f"half_width_m must be a finite number >= 0 m, got {half_width_m!r}")
    start, direction = _path_frame(path_start_xy, path_end_xy)
    offset = _xy(point_xy, "point_xy") - start
    along = float(direction @ offset)
    across = float(direction[0] * offset[1] - direction[1] * offset[0])
    return along >= 0.0 and abs(across) <= half_width_m
