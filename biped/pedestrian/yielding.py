"""The walker's last resort, whatever its decision model: it gives way before a collision it sees.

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
heading. While the predicted time to collision (centres closer than
:attr:`Yielding.contact_m`) is shorter than :attr:`Yielding.time_s`:

- the seed's walker, which keeps its heading and dodges by shifting its line, takes the
  longest of its step lengths — from its gait's down to :attr:`Yielding.min_speed_factor` of
  it — that keeps the time, or the shortest (:meth:`Yielding.speed_factor`); its side and
  its shifts stay its decision's;
- a walker that steers by heading (``mpd``, ``social-force``) takes the nearest heading and
  speed that keep it, turns within :attr:`Yielding.max_turn_rad` of its intent and slowing
  costing alike (:meth:`Yielding.velocity`): slowing alone cannot get it out of the way of a
  robot that drives at it. It turns only to the side its model took, and only slows while
  its model is choosing one (a hesitation): the side stays the model's.

A walk that is not on a collision course within that time is never touched.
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


def _touch_times(
    relative: np.ndarray, relative_velocity: np.ndarray, contact_m: float
) -> np.ndarray:
    """:func:`time_to_collision` for one relative position and many relative velocities."""
    c = float(relative @ relative) - contact_m * contact_m
    if c <= 0.0:
        return np.zeros(len(relative_velocity))
    b = relative_velocity @ relative
    a = np.einsum("ij,ij->i", relative_velocity, relative_velocity)
    discriminant = b * b - a * c
    approaching = (b < 0.0) & (a >= 1e-12) & (discriminant >= 0.0)
    root = np.sqrt(np.where(approaching, discriminant, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(approaching, c / (-b + root), np.inf)
    return out


@dataclass(frozen=True)
class Yielding:
    """How a walker gives way before a collision it predicts (see the module's docstring).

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
        max_turn_rad: A walker that steers by heading (not the seed's, which keeps its
            heading and shifts its line) may also turn this far from the intent's heading
            [rad], in [0, π/2].
        turn_quantum_rad: The headings it tries, in steps of this [rad], in [0.01, 0.5].
    """

    time_s: float = 3.0
    contact_m: float = 0.75
    min_speed_factor: float = 0.3
    speed_quantum: float = 0.1
    max_turn_rad: float = math.radians(60.0)
    turn_quantum_rad: float = math.radians(5.0)

    def __post_init__(self) -> None:
        check_in_range("time_s", self.time_s, 0.0, 5.0, "s")
        check_in_range("contact_m", self.contact_m, 0.2, 2.0, "m")
        check_in_range("min_speed_factor", self.min_speed_factor, 0.2, 1.0)
        check_in_range("speed_quantum", self.speed_quantum, 0.01, 0.5)
        check_in_range("max_turn_rad", self.max_turn_rad, 0.0, math.pi / 2, "rad")
        check_in_range("turn_quantum_rad", self.turn_quantum_rad, 0.01, 0.5, "rad")

    def velocity(
        self,
        xy: np.ndarray,
        heading_rad: float,
        speed_mps: float,
        robot_xy: np.ndarray,
        robot_velocity: np.ndarray,
        side: int = 0,
        *,
        choosing: bool = False,
    ) -> tuple[float, float]:
        """The heading [rad] and the fraction of ``speed_mps`` a steering walker takes.

        Its intent's own (``heading_rad``, 1) while that keeps the time to collision; else the
        nearest that does among its speeds and the headings within :attr:`max_turn_rad` —
        the cost (turn / max turn)² + (slowing / most slowing)² — and where none does, the
        one that puts the collision off longest (touching already: that moves it away
        fastest). The side stays its decision model's: with ``side`` (+1 its left, −1 its
        right) it turns only that way; with none, while its model is ``choosing`` one (a
        hesitation), it only slows; else either way, ties away from the robot. Other
        arguments as :meth:`speed_factor`'s.
        """
        if self.time_s <= 0.0:
            return heading_rad, 1.0
        relative = np.asarray(robot_xy, dtype=float) - np.asarray(xy, dtype=float)
        robot_velocity = np.asarray(robot_velocity, dtype=float)
        forward = np.array([math.cos(heading_rad), math.sin(heading_rad)])
        own = speed_mps * forward
        if time_to_collision(relative, robot_velocity - own, self.contact_m) >= self.time_s:
            return heading_rad, 1.0
        n_turns = math.floor(self.max_turn_rad / self.turn_quantum_rad + 1e-9)
        turns = self.turn_quantum_rad * np.arange(-n_turns, n_turns + 1)
        if side != 0:
            turns = turns[np.sign(turns) != -side]  # its model's side, or straight on
        elif choosing:
            turns = np.zeros(1)
        else:
            # Either way; ties away from the robot: to the right when it is to the left.
            lateral = float(relative @ np.array([-forward[1], forward[0]]))
            side = -1 if lateral > 0.0 else 1
        n_speeds = math.floor((1.0 - self.min_speed_factor) / self.speed_quantum + 1e-9)
        factors = np.round(1.0 - self.speed_quantum * np.arange(n_speeds + 1), 6)
        factors = np.append(factors[factors > self.min_speed_factor + 1e-9], self.min_speed_factor)
        turn, factor = (a.ravel() for a in np.meshgrid(turns, factors))
        angle = heading_rad + turn
        own = speed_mps * factor[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        ttc = _touch_times(relative, robot_velocity - own, self.contact_m)
        slowing = (1.0 - factor) / max(1.0 - self.min_speed_factor, 1e-9)
        cost = (turn / max(self.max_turn_rad, 1e-9)) ** 2 + slowing**2
        cost = cost + 1e-6 * (np.sign(turn) == -side)  # ties to its side
        keeps = ttc >= self.time_s
        if keeps.any():
            best = int(np.argmin(np.where(keeps, cost, np.inf)))
        else:
            # The longest time, then the least cost; touching already, the fastest apart.
            touching = float(relative @ relative) <= self.contact_m**2
            score = (robot_velocity - own) @ relative if touching else ttc
            best = int(np.lexsort((cost, -score))[0])
        return float(angle[best]), float(factor[best])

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
