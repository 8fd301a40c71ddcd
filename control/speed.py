"""Speed control: keep the path, change the speed (seed ref. [3], Minami & Tsushima 2004).

The seed switches to this method when the pedestrian is outside the corridor along the robot's
path. The path is unchanged — the turn rate is the goal-seeking ω = c1 θ_g of eq. 24 — and the
speed is chosen by predicting the pedestrian at constant velocity (its body position and
velocity from the tracker) and the robot straight along its heading:

    r(t) = (p_ped - p_robot) + (v_ped - s h) t,   h = (cos yaw, sin yaw),   0 ≤ t ≤ t_h
    d_min(s) = |r(t*)|,   t* = clip(-r(0)·v_r / |v_r|², 0, t_h)     (closed form, no sampling)

over candidate speeds s on an even grid in [s_min, s_max]; the choice is the candidate
closest to the cruise speed with d_min(s) ≥ clearance (ties go to the slower one), or, when
none is clear, the one with the largest d_min. The reference's own speed law is not given in
the seed; this is the "accelerate or decelerate along the unchanged path" it names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.checks import check_in_range
from common.motion import closest_approach
from control.controller import Command, Controller, CruiseParameters, Situation

__all__ = ["SpeedControl", "SpeedParameters", "choose_speed", "minimum_distance"]


@dataclass(frozen=True)
class SpeedParameters:
    """The speed search.

    Attributes:
        clearance_m: Least acceptable predicted distance between robot and pedestrian
            centres [m], in (0, 10].
        horizon_s: How far ahead the prediction runs [s], in (0, 60].
        min_speed_mps: Slowest candidate [m/s], in [0, 2].
        max_speed_mps: Fastest candidate [m/s], in (0, 2], > ``min_speed_mps``.
        candidates: Number of candidate speeds, evenly spaced, in [2, 1001].
    """

    clearance_m: float = 0.8
    horizon_s: float = 6.0
    min_speed_mps: float = 0.0
    max_speed_mps: float = 1.0
    candidates: int = 21

    def __post_init__(self) -> None:
        check_in_range("clearance_m", self.clearance_m, 0.0, 10.0, "m", open_low=True)
        check_in_range("horizon_s", self.horizon_s, 0.0, 60.0, "s", open_low=True)
        check_in_range("min_speed_mps", self.min_speed_mps, 0.0, 2.0, "m/s")
        check_in_range("max_speed_mps", self.max_speed_mps, 0.0, 2.0, "m/s", open_low=True)
        if not self.max_speed_mps > self.min_speed_mps:
            raise ValueError(
                f"max_speed_mps must be > min_speed_mps = {self.min_speed_mps:g} m/s, "
                f"got {self.max_speed_mps:g} m/s"
            )
        if isinstance(self.candidates, bool) or not isinstance(self.candidates, int):
            raise ValueError(f"candidates must be an integer in [2, 1001], got {self.candidates!r}")
        check_in_range("candidates", self.candidates, 2, 1001)

    def grid(self) -> np.ndarray:
        """The candidate speeds [m/s], ascending, shape (candidates,)."""
        return np.linspace(self.min_speed_mps, self.max_speed_mps, self.candidates)


def minimum_distance(
    relative_position: np.ndarray, relative_velocity: np.ndarray, horizon_s: float
) -> float:
    """The least |r + v t| over 0 ≤ t ≤ horizon [m], in closed form.

    Args:
        relative_position: r(0), pedestrian minus robot [m].
        relative_velocity: v_r, pedestrian's velocity minus robot's [m/s].
        horizon_s: t_h [s].
    """
    r = np.asarray(relative_position, dtype=float)
    v = np.asarray(relative_velocity, dtype=float)
    _, closest = closest_approach(r, v, horizon_s)
    return float(np.hypot(*closest))


def choose_speed(
    robot_xy: np.ndarray | tuple[float, float],
    heading_rad: float,
    pedestrian_xy: np.ndarray | tuple[float, float],
    pedestrian_velocity: np.ndarray | tuple[float, float],
    preferred_mps: float,
    parameters: SpeedParameters | None = None,
) -> tuple[float, float]:
    """The speed to drive straight along the heading, and its predicted least distance.

    With several pedestrians (positions and velocities of shape (k, 2)), a speed's predicted
    distance is the least over them.

    Args:
        robot_xy: The robot's turning centre, world [m].
        heading_rad: Its heading (yaw) [rad].
        pedestrian_xy: The pedestrian's body position, world [m], shape (2,) or (k, 2).
        pedestrian_velocity: Its velocity, world [m/s], the same shape.
        preferred_mps: The speed to stay closest to (the cruise speed) [m/s].
        parameters: Clearance, horizon and the candidate grid.

    Returns:
        (speed [m/s], d_min at that speed [m]).
    """
    p = parameters if parameters is not None else SpeedParameters()
    heading = np.array([math.cos(heading_rad), math.sin(heading_rad)])
    offsets = np.asarray(pedestrian_xy, dtype=float).reshape(-1, 2) - np.asarray(
        robot_xy, dtype=float
    )
    velocities = np.asarray(pedestrian_velocity, dtype=float).reshape(-1, 2)
    if len(offsets) != len(velocities) or not len(offsets):
        raise ValueError(
            f"need as many pedestrian velocities as positions (at least one), got "
            f"{len(velocities)} and {len(offsets)}"
        )
    speeds = p.grid()
    distances = np.array(
        [
            min(
                minimum_distance(offset, velocity - s * heading, p.horizon_s)
                for offset, velocity in zip(offsets, velocities, strict=True)
            )
            for s in speeds
        ]
    )
    clear = distances >= p.clearance_m
    if np.any(clear):
        gap = np.where(clear, np.abs(speeds - preferred_mps), np.inf)
        best = int(np.argmin(gap))  # the first minimum: the slower of two equally close
    else:
        best = int(np.argmax(distances))
    return float(speeds[best]), float(distances[best])


class SpeedControl(Controller):
    """Speed control along the unchanged path (seed ref. [3]).

    ω = c1 θ_g (eq. 24: the path toward the goal is kept); v from :func:`choose_speed` with
    the cruise speed preferred, the predicted distance the least to every person tracked, or
    the cruise speed when there is nobody. A change of
    more than 0.05 m/s is logged as ``"speed_change"``.

    Args:
        speed: The speed search.
        cruise: Cruise speed, goal gain and limits.

    Attributes:
        speed: As given.
        min_distance_m: d_min predicted for the last speed chosen [m] (NaN with no pedestrian).
    """

    name = "speed"

    def __init__(
        self, speed: SpeedParameters | None = None, cruise: CruiseParameters | None = None
    ) -> None:
        super().__init__(cruise)
        self.speed = speed if speed is not None else SpeedParameters()
        self.min_distance_m = math.nan

    def _reset(self) -> None:
        self.min_distance_m = math.nan

    def _command(self, situation: Situation) -> Command:
        return Command(self.speed_for(situation), self.goal_seeking_omega(situation))

    def speed_for(self, situation: Situation) -> float:
        """The speed to drive at [m/s], logging a change; the cruise speed with no pedestrian."""
        persons = situation.persons
        if not persons:
            speed, self.min_distance_m = self.cruise.speed_mps, math.nan
        else:
            robot = situation.robot
            speed, self.min_distance_m = choose_speed(
                (robot.x_m, robot.y_m),
                robot.yaw_rad,
                np.array([p.body_position for p in persons]),
                np.array([p.body_velocity for p in persons]),
                self.cruise.speed_mps,
                self.speed,
            )
        self._note_speed(situation.time_s, speed)
        return speed
