"""The walker's last resort, whatever its decision model: it slows before a collision it sees.

A decision model chooses a side and a path; what it cannot guarantee is that the path is
walked in time. A robot that keeps driving through (no avoidance) may be on the walker's
line still when the dodge has used the steps there were. People do not walk into a robot
they see: the one who gives way slows (Olivier et al. 2012, Gait & Posture 36:399 — the agent
passing second adapts more, and by speed as well as path), and the interaction between two
walkers grows sharply as their predicted *time to collision* falls below a few seconds
(Karamouzas, Skinner, Guy 2014, Phys. Rev. Lett. 113:238701: an interaction energy ∝ τ⁻²
e^(−τ/τ0), τ0 ≈ 3 s), so the speed walkers choose keeps that time up (Moussaïd, Helbing,
Theraulaz 2011, PNAS 108:6884: the speed is bounded by the distance to the first collision
over a time, their τ = 0.5 s).

:class:`Yielding` makes that an execution rule shared by every walker: at each step it
decides (a step ahead, as foot placement is planned), the walker predicts the robot as it
perceives it (after its latency) moving on at its velocity, and itself along the intended
heading; it takes the longest of its step lengths — from its gait's down to
:attr:`Yielding.min_speed_factor` of it — whose predicted time to collision (centres closer
than :attr:`Yielding.contact_m`) is at least :attr:`Yielding.time_s`, or the shortest when
none is. It changes the speed only: the side and the path stay the decision model's. A walk
that is not on a collision course within that time is never touched.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from biped.walk import Step
from common.checks import check_in_range

__all__ = ["Yielding", "time_to_collision"]


def time_to_collision(
    relative_xy: np.ndarray, relative_velocity: np.ndarray, contact_m: float
) -> float:
    """The first time at which two discs at constant velocities touch [s].

    The smallest t ≥ 0 with |r + ṙ t| ≤ R: 0 when they touch already, ``inf`` when they
    never do (moving apart, or passing wider than R).

    Args:
        relative_xy: Position of the other relative to oneself [m].
        relative_velocity: Its velocity relative to oneself [m/s].
        contact_m: R, the centre distance at which they touch [m].
    """
    r = np.asarray(relative_xy, dtype=float)
    w = np.asarray(relative_velocity, dtype=float)
    c = float(r @ r) - contact_m * contact_m
    if c <= 0.0:
        return 0.0
    b = float(r @ w)
    a = float(w @ w)
    if b >= 0.0 or a < 1e-12:
        return math.inf
    discriminant = b * b - a * c
    if discriminant < 0.0:
        return math.inf
    # The smaller root, written so that it does not cancel: c / (−b + √disc) = (−b − √disc) / a.
    return c / (-b + math.sqrt(discriminant))


@dataclass(frozen=True)
class Yielding:
    """How a walker slows before a collision it predicts (see the module's docstring).

    Attributes:
        time_s: The shortest predicted time to collision it walks on at [s], in [0, 5]
            (0: it never slows for one): Karamouzas et al.'s τ0, beyond which walkers
            hardly interact.
        contact_m: The centre distance at which it touches the robot [m], in [0.2, 2]: the
            PowerBot's front corners are 0.50 m from its turning centre, a walker's legs reach
            ~0.25 m from the point between its feet.
        min_speed_factor: Its slowest step, as a fraction of its gait's length, in [0.2, 1]
            (below the :class:`~biped.pedestrian.steering.StepAdapter`'s slowest intent: a
            walker about to collide shortens its steps more than one that regulates).
        speed_quantum: The fractions it tries, from 1 down in steps of this, in [0.01, 0.5].
    """

    time_s: float = 3.0
    contact_m: float = 0.75
    min_speed_factor: float = 0.3
    speed_quantum: float = 0.1

    def __post_init__(self) -> None:
        check_in_range("time_s", self.time_s, 0.0, 5.0, "s")
        check_in_range("contact_m", self.contact_m, 0.2, 2.0, "m")
        check_in_range("min_speed_factor", self.min_speed_factor, 0.2, 1.0)
        check_in_range("speed_quantum", self.speed_quantum, 0.01, 0.5)

    def speed_factor(
        self,
        xy: np.ndarray,
        heading_rad: float,
        speed_mps: float,
        robot_xy: np.ndarray,
        robot_velocity: np.ndarray,
    ) -> float:
        """The fraction of ``speed_mps`` to walk at along ``heading_rad`` (1: not slowed).

        Args:
            xy: Where the walker is [m].
            heading_rad: The direction it is to walk [rad].
            speed_mps: The speed it is to walk at [m/s].
            robot_xy: Where it perceives the robot [m].
            robot_velocity: The robot's perceived velocity [m/s].
        """
        if self.time_s <= 0.0:
            return 1.0
        direction = np.array([math.cos(heading_rad), math.sin(heading_rad)])
        relative = np.asarray(robot_xy, dtype=float) - np.asarray(xy, dtype=float)
        robot_velocity = np.asarray(robot_velocity, dtype=float)
        factor = 1.0
        while factor > self.min_speed_factor + 1e-9:
            own = factor * speed_mps * direction
            if time_to_collision(relative, robot_velocity - own, self.contact_m) >= self.time_s:
                return factor
            factor = round(factor - self.speed_quantum, 6)
        return self.min_speed_factor

    def longer_steps(self, step: Step, longest_m: float, gait_step_m: float) -> list[Step]:
        """``step`` lengthened a quantum of ``gait_step_m`` at a time, up to ``longest_m``.

        The alternatives of a shortened step (:meth:`~biped.walk.LiveWalk.plan`): the swing
        from a long step to a much shorter one may have no solution, and the walker then
        shortens its step less.
        """
        out, length = [], step.length_m
        while length < longest_m - 1e-9:
            length = min(round(length + self.speed_quantum * gait_step_m, 6), longest_m)
            out.append(dataclasses.replace(step, length_m=length))
        return out
