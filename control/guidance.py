"""Voluntary guidance: turn at the pedestrian's landing, hold for one cycle, recover (eqs. 17-24).

At every scan with a pedestrian in the corridor along the robot's path (seed §3.2), the
collision check of eqs. 17-18 (:func:`~control.geometry.collision_check`) is made with

- ψ from the idling leg's velocity (``estimate.stage.idling`` names it). The seed's ψ is
  undefined when no leg idles (double support, and the landing scan itself, where the landed
  leg has just stopped): then a leg faster than ``v_min_mps`` that has not just landed is taken
  as the idling one (the seed's §3.4 rule, for when the estimator's stage lags), and failing
  that the body velocity is used;
- at a landing scan (t_avo itself), the landed foot's mean velocity over the swing it has
  just completed: its displacement since its own previous landing over the idling time T_i;
  the tangents then start from the other foot, where the next swing starts;
- the start point of eq. 18's tangents: the idling leg's position at the first scan it was
  seen idling (its lift-off point, or where the controller first saw it mid-swing), or the
  body position when ψ comes from the body.

**t_avo** (seed §3.3) is, with :attr:`Trigger.LANDING`, a scan at which the estimator reports
a landing (``estimate.stage.landing is not None``) while a collision is possible; with
:attr:`Trigger.DETECTION` (the immediate-turn baseline) any scan at which a collision is
possible. At t_avo the turn is chosen by the nearer boundary of the cone:

    eq. 20   φa ≤ ψ < φa + (φb - φa)/2:   ω = c2 (φa - ψ)  ≤ 0  (turn right)
    eq. 22   φa + (φb - φa)/2 ≤ ψ ≤ φb:   ω = c2 (ψ - φb)  ≤ 0  as the seed prints it,
                                          ω = c2 (φb - ψ)  ≥ 0  corrected (turn left)

and held, ω_k = ω_{k-1}, for t_avo < t ≤ t_avo + T (eqs. 21, 23; the seed writes "k ≤ T" and
says "kept till t_avo + T"), T being the estimate's learned cycle ``stage.cycle_s`` at t_avo.

Why eq. 22 is corrected: eqs. 20 and 22 as printed give ω of the same sign for the two halves
of the cone, so one of them cannot be right whatever the sign conventions. With angles and ω
anticlockwise positive, take a head-on walker: ψ slightly above π means the relative velocity
points back and to the robot's right (-y), so the walker will pass on the robot's right and the
robot must turn left (ω > 0) to carry ψ out through φb; the printed eq. 22 turns it right, into
the walker's path. Eq. 20 is consistent (ψ below π: the walker drifts left, the robot turns
right). :attr:`TurnForm.SEED` implements eq. 22 as printed, :attr:`TurnForm.CORRECTED`
(the default) the sign that clears.

After the hold: if no collision is possible (eq. 17) the robot recovers toward the goal with
ω = c1 θ_g (eq. 24; the seed's text says "if Eq. (18) is satisfied", but eq. 24's own condition
is eq. 17's, which is what is used). If a collision is still possible it drives straight
(ω = 0) and turns again at the next t_avo. Eq. 17 is checked at every scan, so a recovery
that makes a collision possible again gives way to driving straight until the next t_avo
(as the seed's conditions say; the mode can alternate where ψ sits on a cone edge). Before
its first turn, with a collision possible,
it also drives straight while it waits for t_avo. The speed is the cruise speed throughout.
A hold, once started, runs its full T whatever the estimate does (eqs. 21, 23 depend on
ω_{k-1} only): losing the track or the walker leaving the corridor takes effect after it.

Outside the corridor the controller uses speed control (:mod:`control.speed`): the path is
kept (ω = c1 θ_g) and the speed chosen by :func:`~control.speed.choose_speed`. With no
pedestrian it drives to the goal at cruise speed. The corridor is along the path from the
robot's position at its first call after :meth:`~control.controller.Controller.reset` to the
current goal.

**Several persons** (``Situation.persons``; the seed has one). Eq. 18 is checked for every
person, each with its own memory of swings and landings (by the tracker's id). Guidance acts
on the person in the corridor for whom a collision is possible with the least time to closest
approach at constant velocities (robot along its heading, the person at its body velocity);
its landing is t_avo. When no one in the corridor is on a collision course and someone is
outside it, speed control keeps clear of every person; with nobody outside, it cruises. The
seed's guidance uses no static obstacles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum, StrEnum

import numpy as np

from biped.gait import other
from common.checks import check_in_range
from common.motion import closest_approach
from control.controller import (
    Command,
    Controller,
    CruiseParameters,
    Situation,
    goal_heading_error,
)
from control.geometry import CollisionCheck, collision_check, in_corridor
from control.speed import SpeedParameters, choose_speed
from estimation.tracker import PedestrianEstimate
from robot.base import BaseState

__all__ = [
    "MAX_STRIDE_S",
    "MIN_SWING_S",
    "MIN_SWING_SCANS",
    "RECOVERED_RAD",
    "GuidanceMode",
    "GuidanceParameters",
    "Trigger",
    "TurnForm",
    "VoluntaryGuidance",
    "turn_rate",
]

RECOVERED_RAD = 0.05
"""Recovery (eq. 24) ends, and cruising begins, once |θ_g| is below this [rad]."""

MIN_SWING_S = 0.15
"""Two landings of a foot closer than this give no ψ (the body velocity is used) [s]."""

MIN_SWING_SCANS = 5
"""Without two landings of a foot, ψ at its landing needs this many scans of it idling."""

MAX_STRIDE_S = 2.5
"""Two landings of a foot further apart than this give no ψ (a stop, or a lost track) [s]."""

TCA_HORIZON_S = 60.0
"""Time to closest approach is looked for this far ahead [s]."""

_BODY = "body"
_DEGENERATE_M = 1e-9


class TurnForm(Enum):
    """Which eq. 22 to use for ψ in the upper half of the cone (nearer φb)."""

    SEED = "seed"
    """Eq. 22 as printed: ω = c2 (ψ - φb) ≤ 0, a right turn, the same sign as eq. 20."""
    CORRECTED = "corrected"
    """ω = c2 (φb - ψ) ≥ 0: a left turn, which carries ψ out of the cone through φb."""


class Trigger(Enum):
    """What makes t_avo, the scan at which a turn starts."""

    LANDING = "landing"
    """The seed's avoidance starting point: a landing of the idling leg (§3.3)."""
    DETECTION = "detection"
    """The immediate-turn baseline: any scan at which a collision is possible."""


class GuidanceMode(StrEnum):
    """What :class:`VoluntaryGuidance` is doing (compares equal to its string value)."""

    CRUISE = "cruise"
    """No collision possible, heading at the goal: ω = c1 θ_g."""
    TURNING = "turning"
    """In the hold t_avo < t ≤ t_avo + T of eqs. 21, 23."""
    WAITING = "waiting"
    """A collision is possible, waiting for t_avo: driving straight (ω = 0)."""
    RECOVERING = "recovering"
    """After a turn, no collision possible: ω = c1 θ_g (eq. 24) until |θ_g| < 0.05 rad."""
    SPEED = "speed"
    """Pedestrian outside the corridor: speed control along the unchanged path."""


@dataclass(frozen=True)
class GuidanceParameters:
    """Voluntary guidance's tuning.

    Attributes:
        judgement_radius_m: D_R, the judgement circle's radius [m], in (0, 5].
        c2: Turn gain of eqs. 20, 22 [1/s], in (0, 100].
        corridor_half_width_m: Half the width of the corridor along the robot's path inside
            which guidance is used (speed control outside) [m], in [0, 20].
        v_min_mps: Only used when the estimate names no idling leg: a leg faster than this
            (and not the one landing at this scan) is then taken as idling [m/s], in (0, 5].
        form: Eq. 22 as printed or corrected (see :class:`TurnForm`).
        trigger: What makes t_avo (see :class:`Trigger`).
        cruise: Cruise speed, goal gain c1, tolerance and limits.
        speed: Speed control's search, outside the corridor.
    """

    judgement_radius_m: float = 0.8
    c2: float = 2.0
    corridor_half_width_m: float = 1.0
    v_min_mps: float = 0.6
    form: TurnForm = TurnForm.CORRECTED
    trigger: Trigger = Trigger.LANDING
    cruise: CruiseParameters = field(default_factory=CruiseParameters)
    speed: SpeedParameters = field(default_factory=SpeedParameters)

    def __post_init__(self) -> None:
        check_in_range("judgement_radius_m", self.judgement_radius_m, 0.0, 5.0, "m", open_low=True)
        check_in_range("c2", self.c2, 0.0, 100.0, "1/s", open_low=True)
        check_in_range("corridor_half_width_m", self.corridor_half_width_m, 0.0, 20.0, "m")
        check_in_range("v_min_mps", self.v_min_mps, 0.0, 5.0, "m/s", open_low=True)
        if not isinstance(self.form, TurnForm):
            raise ValueError(f"form must be a TurnForm, got {self.form!r}")
        if not isinstance(self.trigger, Trigger):
            raise ValueError(f"trigger must be a Trigger, got {self.trigger!r}")


def turn_rate(check: CollisionCheck, c2: float, form: TurnForm = TurnForm.CORRECTED) -> float:
    """ω at t_avo by eq. 20 (ψ below the cone's midpoint) or eq. 22 (at or above it) [rad/s].

    Args:
        check: The collision check at t_avo (a collision possible, eq. 18).
        c2: The turn gain [1/s].
        form: Eq. 22 as printed (:attr:`TurnForm.SEED`) or corrected.
    """
    if check.side < 0:
        return c2 * check.deviation_a  # eq. 20: c2 (φa - ψ) ≤ 0
    if form is TurnForm.SEED:
        return c2 * check.deviation_b  # eq. 22 as printed: c2 (ψ - φb) ≤ 0
    return -c2 * check.deviation_b  # corrected: c2 (φb - ψ) ≥ 0


def _sign(value: float) -> int:
    return 1 if value > 0 else -1 if value < 0 else 0


class VoluntaryGuidance(Controller):
    """The seed's voluntary-guidance collision avoidance (eqs. 17-24), see the module text.

    Args:
        parameters: Gains, radius, corridor, trigger and the form of eq. 22.

    Attributes:
        parameters: As given.
        mode: What it is doing now (:class:`GuidanceMode`).
        last_check: The collision check of the last scan that made one, else ``None``.
        psi_source: Where the last ψ came from: ``"left"``, ``"right"`` or ``"body"``.
        swing_start: The start point used for the last check [m], else ``None``.
        hold_until_s: End of the current or last hold, t_avo + T [s], else ``None``.
        hold_omega_radps: ω held in the current or last hold [rad/s].
        target_id: The tracker's id of the person acted on at the last scan, else ``None``.
    """

    name = "guidance"
    mode: GuidanceMode

    def __init__(self, parameters: GuidanceParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else GuidanceParameters()
        super().__init__(self.parameters.cruise)
        self._clear()

    def _clear(self) -> None:
        self.mode = GuidanceMode.CRUISE
        self.last_check: CollisionCheck | None = None
        self.psi_source: str | None = None
        self.swing_start: np.ndarray | None = None
        self.hold_until_s: float | None = None
        self.hold_omega_radps = 0.0
        self._turn_direction = 0
        self._turned = False
        self._path_start: np.ndarray | None = None
        self._path_heading = np.array([1.0, 0.0])
        self._memory: dict[int, _Memory] = {}
        self.target_id: int | None = None

    def _reset(self) -> None:
        self._clear()

    def _command(self, situation: Situation) -> Command:
        t = situation.time_s
        robot = situation.robot
        cruise = self.cruise.speed_mps
        if self._path_start is None:
            self._path_start = np.array([robot.x_m, robot.y_m])
            self._path_heading = np.array([math.cos(robot.yaw_rad), math.sin(robot.yaw_rad)])
        checks = self._checks(situation.persons, robot)
        target = self._target(checks, situation)
        previous = self.mode
        if previous is GuidanceMode.TURNING and self.hold_until_s is not None:
            if t <= self.hold_until_s:  # eqs. 21, 23: ω_k = ω_{k-1}
                self._note_speed(t, cruise)
                return Command(cruise, self.hold_omega_radps)
            self._log(
                t, "hold_end", self._turn_direction, f"held {self.hold_omega_radps:.4f} rad/s"
            )
        if target is None or not target[1].possible:  # eq. 17 for everyone in the corridor
            outside = [p for p, _ in checks if not self._in_corridor(p, situation.goal_xy)]
            if not outside:
                return self._cruise(situation, previous)
            self.mode = GuidanceMode.SPEED
            self._turned = False
            speed, _ = choose_speed(
                (robot.x_m, robot.y_m),
                robot.yaw_rad,
                np.array([p.body_position for p, _ in checks]),
                np.array([p.body_velocity for p, _ in checks]),
                cruise,
                self.parameters.speed,
            )
            self._note_speed(t, speed)
            return Command(speed, self.goal_seeking_omega(situation))
        pedestrian, check = target
        self._note_speed(t, cruise)
        landing = pedestrian.stage.landing is not None
        if self.parameters.trigger is Trigger.DETECTION or landing:  # t_avo
            return self._start_turn(t, check, pedestrian.stage.cycle_s)
        self.mode = GuidanceMode.WAITING
        return Command(cruise, 0.0)

    def _cruise(self, situation: Situation, previous: GuidanceMode) -> Command:
        """Eq. 24 (ω = c1 θ_g) at cruise speed: recovery after a turn, or plain cruising.

        Recovery follows a hold at once; after a turn and a wait it lasts while
        |θ_g| ≥ :data:`RECOVERED_RAD`. The turn rate is the same either way.
        """
        t = situation.time_s
        theta_g = goal_heading_error(situation.robot, situation.goal_xy)
        omega = self.cruise.c1 * theta_g
        if previous is GuidanceMode.TURNING:
            recovering = True
        else:
            recovering = (
                self._turned
                and previous in (GuidanceMode.WAITING, GuidanceMode.RECOVERING)
                and abs(theta_g) >= RECOVERED_RAD
            )
        if recovering and previous is not GuidanceMode.RECOVERING:
            self._log(t, "recover", _sign(omega), f"theta_g={theta_g:.4f} rad")
        self.mode = GuidanceMode.RECOVERING if recovering else GuidanceMode.CRUISE
        self._turned = self._turned and recovering
        self._note_speed(t, self.cruise.speed_mps)
        return Command(self.cruise.speed_mps, omega)

    def _start_turn(self, t: float, check: CollisionCheck, cycle_s: float) -> Command:
        """t_avo: eq. 20 or 22, held until t_avo + T."""
        omega = turn_rate(check, self.parameters.c2, self.parameters.form)
        self.mode = GuidanceMode.TURNING
        self.hold_until_s = t + cycle_s
        self.hold_omega_radps = omega
        self._turn_direction = _sign(omega)
        self._turned = True
        equation = "20" if check.side < 0 else "22"
        self._log(
            t,
            "turn_start",
            self._turn_direction,
            f"eq. {equation}: psi={check.psi:.4f} phi_a={check.phi_a:.4f} "
            f"phi_b={check.phi_b:.4f} omega={omega:.4f} rad/s T={cycle_s:.3f} s "
            f"({self.psi_source})",
        )
        return Command(self.cruise.speed_mps, omega)

    def _in_corridor(self, pedestrian: PedestrianEstimate, goal_xy: np.ndarray) -> bool:
        start = self._path_start
        assert start is not None  # set at the first call
        if float(np.hypot(*(goal_xy - start))) > _DEGENERATE_M:
            end = goal_xy
        else:  # a goal at the start: the corridor is along the start heading
            end = start + self._path_heading
        return in_corridor(
            pedestrian.body_position, start, end, self.parameters.corridor_half_width_m
        )

    def _idling_side(self, pedestrian: PedestrianEstimate) -> str | None:
        """The estimate's idling leg; in double support a fast leg that has not just landed."""
        stage = pedestrian.stage
        if stage.idling is not None:
            return stage.idling
        landed = stage.landing.side if stage.landing is not None else None
        speeds = {
            side: float(np.hypot(*leg.velocity))
            for side, leg in pedestrian.legs.items()
            if side != landed
        }
        fastest = max(sorted(speeds), key=lambda side: speeds[side], default=None)
        if fastest is None or speeds[fastest] <= self.parameters.v_min_mps:
            return None
        return fastest

    def _checks(
        self, persons: tuple[PedestrianEstimate, ...], robot: BaseState
    ) -> list[tuple[PedestrianEstimate, CollisionCheck]]:
        """Eq. 18 for every person tracked, each with its own swing memory (by id)."""
        if not persons:
            self.swing_start, self.psi_source, self.target_id = None, None, None
        return [
            (
                person,
                self._check(person, robot, self._memory.setdefault(person.person_id, _Memory())),
            )
            for person in persons
        ]

    def _target(
        self, checks: list[tuple[PedestrianEstimate, CollisionCheck]], situation: Situation
    ) -> tuple[PedestrianEstimate, CollisionCheck] | None:
        """The person guidance acts on, and its check (``None``: nobody in the corridor).

        In the corridor, of those a collision is possible with (eq. 18), the one with the least
        time to closest approach at constant velocities; failing that, the nearest.
        """
        robot = situation.robot
        here = np.array([robot.x_m, robot.y_m])
        velocity = robot.v_mps * np.array([math.cos(robot.yaw_rad), math.sin(robot.yaw_rad)])
        inside = [(p, c) for p, c in checks if self._in_corridor(p, situation.goal_xy)]
        threats = [(p, c) for p, c in inside if c.possible]

        def soonest(pair: tuple[PedestrianEstimate, CollisionCheck]) -> tuple[float, float, int]:
            offset = np.asarray(pair[0].body_position, dtype=float) - here
            when, _ = closest_approach(offset, pair[0].body_velocity - velocity, TCA_HORIZON_S)
            return when, float(np.hypot(*offset)), pair[0].person_id

        def nearest(pair: tuple[PedestrianEstimate, CollisionCheck]) -> tuple[float, int]:
            offset = np.asarray(pair[0].body_position, dtype=float) - here
            return float(np.hypot(*offset)), pair[0].person_id

        target = min(threats, key=soonest) if threats else min(inside, key=nearest, default=None)
        if target is None:
            return None
        memory = self._memory[target[0].person_id]
        self.target_id = target[0].person_id
        self.last_check, self.swing_start, self.psi_source = (
            target[1],
            memory.swing_start,
            memory.psi_source,
        )
        return target

    @staticmethod
    def _completed_swing(
        pedestrian: PedestrianEstimate, memory: _Memory
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """At a landing: where the next swing starts, and the landed foot's swing velocity.

        The seed's ψ is undefined at t_avo, where the idling leg has just stopped. The landed
        foot's displacement since its own previous landing is the swing it has just completed
        (a foot moves only while it idles; if the tracker missed landings in between, as many
        swings as cycles T have passed); over the idling time T_i it is that swing's mean
        velocity, on the same scale as an idling leg's velocity mid-swing, from two
        measurements of a foot at rest. Before the foot has landed twice (within
        :data:`MAX_STRIDE_S`), the mean of its filtered velocity over the scans it was idling,
        if there were :data:`MIN_SWING_SCANS`. The next swing starts from the other foot,
        where it stands now.
        """
        landing = pedestrian.stage.landing
        if landing is None:
            return None
        previous = memory.landings.get(landing.side)
        position = np.asarray(landing.position, dtype=float)
        memory.landings[landing.side] = (landing.time_s, position)
        other_side = other(landing.side)
        start = np.array(pedestrian.legs[other_side].position, dtype=float)
        swing = memory.swing_velocities.pop(landing.side, [])
        idle_s = pedestrian.stage.idle_time_s
        if (
            previous is not None
            and MIN_SWING_S <= landing.time_s - previous[0] <= MAX_STRIDE_S
            and idle_s > 0.0
        ):
            # Landings of this foot the tracker missed in between: as many more swings.
            swings = max(1, round((landing.time_s - previous[0]) / pedestrian.stage.cycle_s))
            velocity = (position - previous[1]) / (swings * idle_s)
        elif len(swing) >= MIN_SWING_SCANS:
            velocity = np.mean(swing, axis=0)
        else:
            return None
        return start, velocity

    def _check(
        self, pedestrian: PedestrianEstimate, robot: BaseState, memory: _Memory
    ) -> CollisionCheck:
        """Eq. 18 for this scan, remembering the swing's start point as the idling leg changes."""
        side = self._idling_side(pedestrian)
        landing = pedestrian.stage.landing
        swing = self._completed_swing(pedestrian, memory)
        if swing is not None and landing is not None:
            # t_avo: the landed leg has just stopped; its swing's mean velocity is the walk's.
            memory.psi_source = f"{landing.side} swing"
            memory.swing_start, velocity = swing
            memory.swing_side = None
        elif side is None:
            memory.swing_side = None
            memory.psi_source = _BODY
            memory.swing_start = np.array(pedestrian.body_position, dtype=float)
            velocity = pedestrian.body_velocity
        else:
            leg = pedestrian.legs[side]
            if side != memory.swing_side or memory.swing_start is None:
                memory.swing_side = side
                memory.swing_start = np.array(leg.position, dtype=float)
            memory.psi_source = side
            velocity = leg.velocity
            memory.swing_velocities.setdefault(side, []).append(np.array(velocity, dtype=float))
        return collision_check(
            memory.swing_start, velocity, robot, self.parameters.judgement_radius_m
        )


@dataclass
class _Memory:
    """What guidance remembers of one person's swings (by the tracker's id)."""

    swing_side: str | None = None
    swing_start: np.ndarray | None = None
    psi_source: str | None = None
    landings: dict[str, tuple[float, np.ndarray]] = field(default_factory=dict)
    swing_velocities: dict[str, list[np.ndarray]] = field(default_factory=dict)
