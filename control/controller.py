"""The interface every avoidance controller shares: what it sees, what it returns, what it logs.

A controller sees a :class:`Situation` at each scan — the time, the robot's own state, the goal
and the tracker's :class:`~estimation.tracker.PedestrianEstimate` (never ground truth) — and
returns a :class:`Command` (v, ω). :meth:`Controller.command` is a template method: it stops
the robot at the goal, otherwise asks the subclass's :meth:`Controller._command`, and clips
the answer to the base's limits with :meth:`robot.base.DifferentialDrive.clip` (acceleration
from the robot's current v and ω over the time since the previous call, then |v|, |ω| and
each wheel's rim speed), so every command a controller returns can be driven as it is.

The goal-seeking turn rate is seed eq. 24, ω = c1 R θ_g, with θ_g the goal's direction from
the robot's heading (:func:`goal_heading_error`). The seed never defines R; it is read as 1
(absorbed into the gain c1 [1/s]).
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from common.checks import check_in_range
from control.errors import SituationOutOfOrder
from control.geometry import wrap_angle
from estimation.tracker import PedestrianEstimate
from robot.base import BaseState, DifferentialDrive, DriveLimits
from robot.model import PowerBot

__all__ = [
    "EVENT_KINDS",
    "FIRST_STEP_S",
    "SPEED_EVENT_MPS",
    "Command",
    "ControlEvent",
    "Controller",
    "CruiseParameters",
    "Situation",
    "goal_heading_error",
]

EVENT_KINDS = ("turn_start", "hold_end", "recover", "speed_change", "goal_reached")
"""The kinds of :class:`ControlEvent`."""

FIRST_STEP_S = 1 / 75
"""The time step assumed at the first call after a reset [s]: one scan of the LMS200 at 75 Hz."""

SPEED_EVENT_MPS = 0.05
"""A requested speed that moves more than this from the last one logged is a "speed_change"."""


@dataclass(frozen=True)
class Situation:
    """All a controller sees at one scan.

    Attributes:
        time_s: The scan's time [s].
        robot: The robot's pose and velocity in the world.
        goal_xy: The goal, world (x, y) [m], shape (2,); stored as a read-only copy.
        pedestrian: The tracker's person nearest the sensor (its one-person view), ``None``
            while it tracks nobody; given only ``persons``, the one nearest the robot.
        persons: Every person the tracker follows, ``pedestrian`` among them (given only
            ``pedestrian``: that one).
        obstacles: What else the scan shows, world (x, y) points [m], shape (m, 2): walls and
            furniture (:func:`control.obstacles.obstacle_points`); stored read-only.
    """

    time_s: float
    robot: BaseState
    goal_xy: np.ndarray
    pedestrian: PedestrianEstimate | None = None
    persons: tuple[PedestrianEstimate, ...] = ()
    obstacles: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def __post_init__(self) -> None:
        if not math.isfinite(self.time_s):
            raise ValueError(f"time_s must be finite, got {self.time_s!r} s")
        goal = np.array(self.goal_xy, dtype=float)
        if goal.shape != (2,) or not np.all(np.isfinite(goal)):
            raise ValueError(f"goal_xy must be a finite (x, y) pair in m, got {self.goal_xy!r}")
        goal.setflags(write=False)
        object.__setattr__(self, "goal_xy", goal)
        persons = tuple(self.persons)
        if not persons and self.pedestrian is not None:
            persons = (self.pedestrian,)
        elif self.pedestrian is not None and not any(p is self.pedestrian for p in persons):
            raise ValueError("pedestrian must be one of persons")
        object.__setattr__(self, "persons", persons)
        if self.pedestrian is None and persons:
            here = np.array([self.robot.x_m, self.robot.y_m])
            nearest = min(
                persons, key=lambda p: (float(np.hypot(*(p.body_position - here))), p.person_id)
            )
            object.__setattr__(self, "pedestrian", nearest)
        obstacles = np.array(self.obstacles, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(obstacles)):
            raise ValueError("obstacles must be finite (x, y) points in m")
        obstacles.setflags(write=False)
        object.__setattr__(self, "obstacles", obstacles)

    @property
    def goal_distance_m(self) -> float:
        """Distance from the robot's turning centre to the goal [m]."""
        return math.hypot(self.goal_xy[0] - self.robot.x_m, self.goal_xy[1] - self.robot.y_m)


@dataclass(frozen=True)
class Command:
    """What a controller asks the base to do.

    Attributes:
        v_mps: Forward speed [m/s].
        omega_radps: Turn rate, anticlockwise positive (> 0 turns left) [rad/s].
    """

    v_mps: float
    omega_radps: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.v_mps) and math.isfinite(self.omega_radps)):
            raise ValueError(
                f"a command must be finite, got v={self.v_mps!r} m/s, "
                f"omega={self.omega_radps!r} rad/s"
            )


@dataclass(frozen=True)
class ControlEvent:
    """Something a controller decided, for logs and tests.

    Attributes:
        time_s: When [s].
        kind: One of :data:`EVENT_KINDS`: ``"turn_start"`` (t_avo), ``"hold_end"`` (t_avo + T),
            ``"recover"`` (eq. 24 begins), ``"speed_change"``, ``"goal_reached"``.
        direction: +1 left (or faster), -1 right (or slower), 0 neither.
        detail: Free text, e.g. the angles a turn was chosen from.
    """

    time_s: float
    kind: str
    direction: int
    detail: str = ""

    def __post_init__(self) -> None:
        if self.kind not in EVENT_KINDS:
            raise ValueError(f"kind must be one of {', '.join(EVENT_KINDS)}, got {self.kind!r}")
        if self.direction not in (-1, 0, 1):
            raise ValueError(f"direction must be -1, 0 or +1, got {self.direction!r}")


@dataclass(frozen=True)
class CruiseParameters:
    """How every controller drives when nothing is in the way.

    Attributes:
        speed_mps: Cruise speed [m/s], in (0, 2] and within ``limits``.
        c1: Goal-heading gain of eq. 24, ω = c1 θ_g [1/s], in (0, 100].
        goal_tolerance_m: The goal is reached within this distance [m], in (0, 10].
        limits: The base's limits every command is clipped to.
    """

    speed_mps: float = 0.5
    c1: float = 1.5
    goal_tolerance_m: float = 0.2
    limits: DriveLimits = field(default_factory=DriveLimits)

    def __post_init__(self) -> None:
        check_in_range("speed_mps", self.speed_mps, 0.0, 2.0, "m/s", open_low=True)
        check_in_range("c1", self.c1, 0.0, 100.0, "1/s", open_low=True)
        check_in_range("goal_tolerance_m", self.goal_tolerance_m, 0.0, 10.0, "m", open_low=True)
        check_in_range(
            "speed_mps", self.speed_mps, 0.0, self.limits.max_speed_mps, "m/s", open_low=True
        )

    def goal_reached(self, situation: Situation) -> bool:
        """Whether the robot is within :attr:`goal_tolerance_m` of the situation's goal."""
        return situation.goal_distance_m <= self.goal_tolerance_m


def goal_heading_error(robot: BaseState, goal_xy: np.ndarray | tuple[float, float]) -> float:
    """θ_g: the goal's direction from the robot's heading, wrapped to (-π, π] [rad].

    Positive when the goal is to the left. At the goal itself it is atan2(0, 0) - yaw.
    """
    bearing = math.atan2(goal_xy[1] - robot.y_m, goal_xy[0] - robot.x_m)
    return wrap_angle(bearing - robot.yaw_rad)


class Controller(abc.ABC):
    """Base class of the avoidance controllers.

    Subclasses set :attr:`name` and implement :meth:`_command` (and :meth:`_reset` when they
    keep state); callers use :meth:`command` and :meth:`reset`.

    Args:
        cruise: Cruise speed, goal gain and tolerance, and the base's limits.

    Attributes:
        name: The registry name (class attribute).
        cruise: As given.
        events: What the controller decided so far, oldest first.
        requested: The last command before clipping, ``None`` before the first call.
        dt_s: The time step of the last call [s].
        mode: What it is doing now, one word (``""`` for a controller without modes; see
            :class:`~control.guidance.GuidanceMode`).
    """

    name: ClassVar[str] = "controller"

    def __init__(self, cruise: CruiseParameters | None = None) -> None:
        self.cruise = cruise if cruise is not None else CruiseParameters()
        # The PowerBot's wheels, from its URDF, as the simulation drives them.
        self._drive = DifferentialDrive(
            self.cruise.limits, wheel_separation_m=PowerBot.load().wheel_separation_m
        )
        self.events: list[ControlEvent] = []
        self.requested: Command | None = None
        self.dt_s = FIRST_STEP_S
        self.mode: str = ""
        self._last_time_s: float | None = None
        self._reached_goal: np.ndarray | None = None
        self._logged_speed_mps = self.cruise.speed_mps

    def reset(self) -> None:
        """Forget everything: events, timing, the goal reached, the subclass's state."""
        self.events = []
        self.requested = None
        self.dt_s = FIRST_STEP_S
        self._last_time_s = None
        self._reached_goal = None
        self._logged_speed_mps = self.cruise.speed_mps
        self._reset()

    def _reset(self) -> None:  # noqa: B027 - an optional hook, empty by default
        """Forget the subclass's own state (a hook for subclasses; nothing by default)."""

    def command(self, situation: Situation) -> Command:
        """The command for this scan, within the base's limits.

        Within ``goal_tolerance_m`` of the goal the request is (0, 0) (logged once as
        ``"goal_reached"``, and kept until :meth:`reset` or a goal that moves by more than the
        tolerance); the stop is clipped like any command, so the base decelerates at its limit.

        Raises:
            SituationOutOfOrder: If the situation is older than the previous one.
        """
        t = float(situation.time_s)
        if self._last_time_s is not None:
            if t < self._last_time_s:
                raise SituationOutOfOrder(t, self._last_time_s)
            self.dt_s = t - self._last_time_s
        self._last_time_s = t
        tolerance = self.cruise.goal_tolerance_m
        if self._reached_goal is not None and (
            float(np.hypot(*(situation.goal_xy - self._reached_goal))) > tolerance
        ):
            self._reached_goal = None
        if self._reached_goal is None and self.cruise.goal_reached(situation):
            self._reached_goal = situation.goal_xy.copy()
            self._log(t, "goal_reached", 0, f"{situation.goal_distance_m:.3f} m from the goal")
        if self._reached_goal is not None:
            requested = Command(0.0, 0.0)
        else:
            requested = self._command(situation)
        self.requested = requested
        v, omega, _ = self._drive.clip(
            requested.v_mps, requested.omega_radps, situation.robot, self.dt_s
        )
        return Command(v, omega)

    @abc.abstractmethod
    def _command(self, situation: Situation) -> Command:
        """The unclipped command for a situation away from the goal."""

    def goal_seeking_omega(self, situation: Situation) -> float:
        """Eq. 24: ω = c1 θ_g [rad/s] (the seed's R read as 1)."""
        return self.cruise.c1 * goal_heading_error(situation.robot, situation.goal_xy)

    def _log(self, time_s: float, kind: str, direction: int, detail: str = "") -> None:
        self.events.append(ControlEvent(time_s, kind, direction, detail))

    def _note_speed(self, time_s: float, speed_mps: float) -> None:
        """Log a ``"speed_change"`` when the speed moved > 0.05 m/s from the last logged one."""
        change = speed_mps - self._logged_speed_mps
        if abs(change) > SPEED_EVENT_MPS:
            self._log(
                time_s,
                "speed_change",
                1 if change > 0 else -1,
                f"{self._logged_speed_mps:.2f} -> {speed_mps:.2f} m/s",
            )
            self._logged_speed_mps = speed_mps
