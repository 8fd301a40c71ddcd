"""Optimal reciprocal collision avoidance (ORCA) as a walker's decision model.

van den Berg, Guy, Lin, Manocha (2011), "Reciprocal n-body collision avoidance", Robotics
Research (STAR 70), 3-19. Each agent A, seeing another B, bounds the velocities that keep
them apart for the time horizon τ_H:

- the truncated velocity obstacle VO^τ_{A|B} = {v | ∃ t ∈ [0, τ_H]: t v ∈ D(p_B − p_A, r_A +
  r_B)}, in the relative velocity v_A − v_B: a cone cut off by the disc of radius
  (r_A + r_B)/τ_H around (p_B − p_A)/τ_H;
- u, the smallest change of the relative velocity v_A^opt − v_B^opt (the agents' current
  velocities) out of VO, and n the outward normal of VO's boundary there;
- ORCA_{A|B} = {v | (v − (v_A^opt + ρ u)) · n ≥ 0}, the half-plane of velocities that, if B
  does its share, avoid the collision — ρ = ½ when each takes half the responsibility (the
  paper's reciprocity, the default here), 1 when A takes it all;
- the new velocity: the one closest to the preferred velocity (toward the goal, at the
  preferred speed) in the intersection of the half-planes with the disc of the largest speed,
  by an incremental 2-D linear program; when the half-planes leave nothing, the velocity that
  intrudes least into the worst of them (a 3-D linear program, the paper's §5.2).

The programs follow the paper's §5 as its authors' library RVO2 implements them (Snape, van
den Berg, Guy, Manocha, RVO2 Library 2.0); the tests hold this module to that library (the
``pyrvo`` binding, a test-only dependency) on random encounters. An agent already overlapping
another uses the cut-off disc of one time step (RVO2's rule, the paper leaves it open).

:class:`OrcaModel` makes it a decision model: the walker's comfort radius is its personal
space, not its body — 0.55 m, so two walkers keep 1.1 m between centres and a walker and the
PowerBot (0.1 m wider than a person) 1.2 m, about the MPDs walkers keep (Olivier et al. 2012:
~1 m; the MPD model's 1.1 m against the robot) — and τ_H = 3 s (walker–walker interactions
start ~3 s before crossing, Olivier et al. 2012). It sees the robot moving on at its
perceived velocity and assumes, as ORCA agents do, that the robot takes half the avoiding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from biped.pedestrian.mpd import Intent, WalkerView, minimal_predicted_distance, taken_side
from biped.pedestrian.perception import Percept
from common.checks import check_in_range

__all__ = ["OrcaLine", "OrcaModel", "OrcaParameters", "orca_line", "orca_velocity"]

_EPSILON = 1e-5  # RVO2's RVO_EPSILON: lines this close to parallel are parallel


@dataclass(frozen=True)
class OrcaLine:
    """A half-plane of velocities: those left of ``direction`` through ``point`` (RVO2's Line).

    A velocity v is allowed when det(direction, point − v) ≤ 0.
    """

    point: tuple[float, float]
    direction: tuple[float, float]


def _det(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


def orca_line(
    position: np.ndarray,
    velocity: np.ndarray,
    other_position: np.ndarray,
    other_velocity: np.ndarray,
    combined_radius_m: float,
    time_horizon_s: float,
    time_step_s: float,
    responsibility: float = 0.5,
) -> OrcaLine:
    """ORCA_{A|B}: the half-plane of A's velocities that avoid B for ``time_horizon_s``.

    Args:
        position: A's position p_A [m].
        velocity: A's velocity v_A^opt (its current one) [m/s].
        other_position: B's position p_B [m].
        other_velocity: B's velocity v_B^opt [m/s].
        combined_radius_m: r_A + r_B [m].
        time_horizon_s: τ_H [s].
        time_step_s: The step the new velocity holds for [s] (used only when already
            overlapping).
        responsibility: ρ, A's share of the avoidance, in [0.5, 1] (½: reciprocal).
    """
    rx, ry = (float(other_position[0] - position[0]), float(other_position[1] - position[1]))
    vx, vy = (float(velocity[0] - other_velocity[0]), float(velocity[1] - other_velocity[1]))
    dist_sq = rx * rx + ry * ry
    radius = combined_radius_m
    radius_sq = radius * radius
    if dist_sq > radius_sq:
        inv_horizon = 1.0 / time_horizon_s
        # w: from the cut-off disc's centre to the relative velocity.
        wx, wy = vx - inv_horizon * rx, vy - inv_horizon * ry
        w_sq = wx * wx + wy * wy
        dot = wx * rx + wy * ry
        if dot < 0.0 and dot * dot > radius_sq * w_sq:
            # Nearest the cut-off disc.
            w = math.sqrt(w_sq)
            ux, uy = wx / w, wy / w
            direction = (uy, -ux)
            scale = radius * inv_horizon - w
            u = (scale * ux, scale * uy)
        else:
            # Nearest one of the cone's legs.
            leg = math.sqrt(dist_sq - radius_sq)
            if _det(rx, ry, wx, wy) > 0.0:  # the left leg
                direction = (
                    (rx * leg - ry * radius) / dist_sq,
                    (rx * radius + ry * leg) / dist_sq,
                )
            else:  # the right leg
                direction = (
                    -(rx * leg + ry * radius) / dist_sq,
                    -(-rx * radius + ry * leg) / dist_sq,
                )
            along = vx * direction[0] + vy * direction[1]
            u = (along * direction[0] - vx, along * direction[1] - vy)
    else:
        # Already overlapping: out of the cut-off disc of one time step.
        inv_step = 1.0 / time_step_s
        wx, wy = vx - inv_step * rx, vy - inv_step * ry
        w = math.hypot(wx, wy)
        ux, uy = wx / w, wy / w
        direction = (uy, -ux)
        scale = radius * inv_step - w
        u = (scale * ux, scale * uy)
    point = (
        float(velocity[0]) + responsibility * u[0],
        float(velocity[1]) + responsibility * u[1],
    )
    return OrcaLine(point, direction)


def _program1(
    lines: list[OrcaLine],
    number: int,
    radius: float,
    optimum: tuple[float, float],
    direction_opt: bool,
) -> tuple[float, float] | None:
    """The best velocity on line ``number`` within the earlier lines and the disc; None: none."""
    line = lines[number]
    (px, py), (dx, dy) = line.point, line.direction
    dot = px * dx + py * dy
    discriminant = dot * dot + radius * radius - (px * px + py * py)
    if discriminant < 0.0:
        return None  # the disc of the largest speed lies wholly outside the line
    root = math.sqrt(discriminant)
    t_left, t_right = -dot - root, -dot + root
    for i in range(number):
        (qx, qy), (ex, ey) = lines[i].point, lines[i].direction
        denominator = _det(dx, dy, ex, ey)
        numerator = _det(ex, ey, px - qx, py - qy)
        if abs(denominator) <= _EPSILON:
            if numerator < 0.0:
                return None  # parallel, and wholly outside line i
            continue
        t = numerator / denominator
        if denominator >= 0.0:
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return None
    if direction_opt:
        t = t_right if optimum[0] * dx + optimum[1] * dy > 0.0 else t_left
    else:
        t = dx * (optimum[0] - px) + dy * (optimum[1] - py)
        t = min(max(t, t_left), t_right)
    return (px + t * dx, py + t * dy)


def _program2(
    lines: list[OrcaLine],
    radius: float,
    optimum: tuple[float, float],
    direction_opt: bool,
    result: tuple[float, float],
) -> tuple[int, tuple[float, float]]:
    """The velocity closest to ``optimum`` within every line and the disc, incrementally.

    Returns the number of lines it satisfied (``len(lines)``: all) and the velocity.
    """
    ox, oy = optimum
    if direction_opt:
        result = (ox * radius, oy * radius)
    elif ox * ox + oy * oy > radius * radius:
        norm = math.hypot(ox, oy)
        result = (ox / norm * radius, oy / norm * radius)
    else:
        result = (ox, oy)
    for i, line in enumerate(lines):
        (px, py), (dx, dy) = line.point, line.direction
        if _det(dx, dy, px - result[0], py - result[1]) > 0.0:
            found = _program1(lines, i, radius, optimum, direction_opt)
            if found is None:
                return i, result
            result = found
    return len(lines), result


def _program3(
    lines: list[OrcaLine], begin: int, radius: float, result: tuple[float, float]
) -> tuple[float, float]:
    """The velocity that intrudes least into the worst line (the paper's 3-D program)."""
    distance = 0.0
    for i in range(begin, len(lines)):
        (px, py), (dx, dy) = lines[i].point, lines[i].direction
        if _det(dx, dy, px - result[0], py - result[1]) <= distance:
            continue
        projected: list[OrcaLine] = []
        for j in range(i):
            (qx, qy), (ex, ey) = lines[j].point, lines[j].direction
            determinant = _det(dx, dy, ex, ey)
            if abs(determinant) <= _EPSILON:
                if dx * ex + dy * ey > 0.0:
                    continue  # parallel, the same way
                point = (0.5 * (px + qx), 0.5 * (py + qy))
            else:
                t = _det(ex, ey, px - qx, py - qy) / determinant
                point = (px + t * dx, py + t * dy)
            ux, uy = ex - dx, ey - dy
            norm = math.hypot(ux, uy)
            projected.append(OrcaLine(point, (ux / norm, uy / norm)))
        count, found = _program2(projected, radius, (-dy, dx), True, result)
        if count == len(projected):
            result = found
        distance = _det(dx, dy, px - result[0], py - result[1])
    return result


def orca_velocity(
    lines: list[OrcaLine], preferred: np.ndarray, max_speed_mps: float
) -> tuple[np.ndarray, bool]:
    """The new velocity: closest to ``preferred`` within ``lines`` and the largest speed.

    Returns it and whether every line could be met (False: the least intrusion instead).
    """
    optimum = (float(preferred[0]), float(preferred[1]))
    count, result = _program2(lines, max_speed_mps, optimum, False, (0.0, 0.0))
    feasible = count == len(lines)
    if not feasible:
        result = _program3(lines, count, max_speed_mps, result)
    return np.array(result), feasible


@dataclass(frozen=True)
class OrcaParameters:
    """ORCA's parameters as a walker's (see the module's docstring for their sources).

    Attributes:
        radius_m: The walker's comfort radius (personal space) [m], in [0.2, 1.5].
        robot_extra_m: The robot's radius is the walker's plus this (the PowerBot's
            half-width 0.34 m against a person's ~0.25 m) [m], in [0, 1].
        time_horizon_s: τ_H, how far ahead it keeps clear [s], in [0.5, 10].
        responsibility: ρ, its share of the avoidance, in [0.5, 1] (½: the paper's
            reciprocity, the robot assumed to do its half).
        max_speed_factor: Its largest speed, as a multiple of its preferred one, in [1, 1.5]
            (the step adapter walks no faster than the gait).
        time_step_s: How long a decided velocity holds [s], about a step, in [0.05, 2].
        reacting_mps: A new velocity this far from the preferred one is an avoidance
            [m/s], in [0, 0.5].
        optimise: The walker's v^opt, the velocity its half-plane is built around:
            ``"preferred"`` (its preferred velocity, which the paper finds works where
            agents are few, the default) or ``"current"`` (its velocity now, RVO2's choice
            and the paper's compromise between that and 0, for dense crowds); the other's
            v^opt is its velocity as seen either way. Around its velocity now, a walker
            setting off from standing (slower than it prefers) cuts off its preferred
            velocity and turns away from a robot on a parallel path 1.7-2 m aside (7 of the
            pedestrian report's 20 conflict-free runs, V1 not met); around the preferred
            one it does not (0 of 20).
    """

    radius_m: float = 0.55
    robot_extra_m: float = 0.1
    time_horizon_s: float = 3.0
    responsibility: float = 0.5
    max_speed_factor: float = 1.0
    time_step_s: float = 0.55
    reacting_mps: float = 0.02
    optimise: str = "preferred"

    def __post_init__(self) -> None:
        check_in_range("radius_m", self.radius_m, 0.2, 1.5, "m")
        check_in_range("robot_extra_m", self.robot_extra_m, 0.0, 1.0, "m")
        check_in_range("time_horizon_s", self.time_horizon_s, 0.5, 10.0, "s")
        check_in_range("responsibility", self.responsibility, 0.5, 1.0)
        check_in_range("max_speed_factor", self.max_speed_factor, 1.0, 1.5)
        check_in_range("time_step_s", self.time_step_s, 0.05, 2.0, "s")
        check_in_range("reacting_mps", self.reacting_mps, 0.0, 0.5, "m/s")
        if self.optimise not in ("current", "preferred"):
            raise ValueError(f"optimise must be current or preferred, got {self.optimise!r}")


class OrcaModel:
    """ORCA as a decision model (see the module's docstring).

    Args:
        parameters: ORCA's parameters.
        reaction_distance_m: It does not react to anyone further than this [m] (RVO2's
            neighbour distance).
    """

    name = "orca"

    def __init__(self, parameters: OrcaParameters, *, reaction_distance_m: float = 6.0) -> None:
        check_in_range("reaction_distance_m", reaction_distance_m, 0.5, 20.0, "m")
        self.parameters = parameters
        self.reaction_distance_m = reaction_distance_m
        self.side = 0
        self.adapting = False

    def in_reach(self, me: WalkerView, other: Percept) -> bool:
        """Whether the other was within the reaction distance when it was seen."""
        return me.distance_when_seen(other) <= self.reaction_distance_m

    def decide(self, me: WalkerView, robot: Percept | None) -> Intent:
        """The ORCA velocity (from where both will be when it takes effect), as an intent."""
        p = self.parameters
        goal = me.goal_heading_rad
        velocity = me.speed_mps * np.array([math.cos(me.heading_rad), math.sin(me.heading_rad)])
        if robot is None or not self.in_reach(me, robot):
            reason = "passed" if self.adapting else "goal"
            self.adapting, self.side = False, 0
            return Intent(goal, me.preferred_speed_mps, reason)
        other_velocity = np.asarray(robot.velocity, dtype=float)
        mpd, t_star = minimal_predicted_distance(robot.xy - me.xy, other_velocity - velocity)
        if float(t_star) <= 0.0 and self.adapting:
            # The closest approach is behind: the interaction is over, back to the goal.
            self.adapting, self.side = False, 0
            return Intent(goal, me.preferred_speed_mps, "passed", mpd_m=float(mpd))
        # Where both will be when the new velocity takes effect.
        position = np.asarray(me.xy, dtype=float) + velocity * me.lead_s
        other = np.asarray(robot.xy, dtype=float) + other_velocity * me.lead_s
        radius = 2.0 * p.radius_m + (0.0 if robot.seen.person else p.robot_extra_m)
        preferred = me.preferred_speed_mps * np.array([math.cos(goal), math.sin(goal)])
        line = orca_line(
            position,
            velocity if p.optimise == "current" else preferred,
            other,
            other_velocity,
            radius,
            p.time_horizon_s,
            p.time_step_s,
            p.responsibility,
        )
        new, _ = orca_velocity([line], preferred, p.max_speed_factor * me.preferred_speed_mps)
        speed = float(np.hypot(*new))
        heading = float(math.atan2(new[1], new[0])) if speed > 1e-9 else me.heading_rad
        reacting = float(np.hypot(*(new - preferred))) > p.reacting_mps
        changed = reversed_ = False
        if reacting:
            self.side, changed, reversed_ = taken_side(self.side, heading, goal)
        # The side is kept while the interaction lasts (a later dodge the other way is a
        # reversal), whether or not this decision is constrained.
        self.adapting = self.adapting or reacting
        reason = "avoid" if reacting else ("clear" if self.adapting else "goal")
        return Intent(
            heading,
            speed,
            reason,
            side=self.side,
            changed=changed,
            reversed=reversed_,
            mpd_m=float(mpd),
            adapting=self.adapting,
        )
