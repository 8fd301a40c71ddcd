"""Minimal predicted distance regulation: how walkers avoid one another (Olivier et al.).

Olivier, Marin, Crétual, Pettré (2012), "Minimal predicted distance: a common metric for
collision avoidance during pairwise interactions between walkers", Gait & Posture 36:399, and
Olivier, Marin, Crétual, Berthoz, Pettré (2013), "Collision avoidance between two walkers:
role-dependent strategies", Gait & Posture 38:751, measured what walkers regulate when their
paths would meet: the **minimal predicted distance** (MPD) — how close they would come if both
kept their current velocities. They adapt only when it is below about 1 m; they raise it
(observation, reaction, then a plateau) and the adaptation is over before they cross; the one
who passes second (gives way) adapts more, and slows, the one who passes first mostly keeps
its speed. Head-on, the avoidance is by path, not speed (Huber et al. 2014, PLoS ONE
9:e89589); the side is taken early and kept (Knorr et al. 2016); walkers give way to a robot
that does not react (Vassallo et al. 2017).

:class:`MpdModel` makes that a decision model: each time it is asked (at a step's landing, and
at its toe-off for a trim), from the robot as perceived, it finds the walking direction and
speed nearest its goal's that keep the MPD at or above :attr:`MpdParameters.threshold_m`,
on the side it took (its give-way / pass-first role, or the side away from the robot's
predicted passing, or its preference when that is undetermined), and returns it as an
:class:`Intent`. A new MPD below the threshold starts an interaction, when the closest
approach is within the horizon (or earlier for a walker too slow to clear it in time); once
its own motion keeps the threshold it walks on as it walks — the plateau: re-aiming at the
goal by the least turn that still clears would let the MPD sag back below the threshold
before the crossing — and the crossing's passing ends it. It sees the robot wherever it is
(no reaction distance: when it reacts is the horizon's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from biped.pedestrian.perception import Percept
from common.checks import check_in_range
from common.motion import minimal_predicted_distance

__all__ = [
    "Intent",
    "MpdModel",
    "MpdParameters",
    "WalkerView",
    "dodge_side",
    "minimal_predicted_distance",
    "taken_side",
]

RIGHT, LEFT = -1, 1


def dodge_side(heading_rad: float, goal_heading_rad: float) -> int:
    """The side a heading dodges to from the goal's: :data:`LEFT`, :data:`RIGHT`, or 0 within 1°."""
    across = math.remainder(heading_rad - goal_heading_rad, 2 * math.pi)
    return 0 if abs(across) < math.radians(1.0) else (LEFT if across > 0 else RIGHT)


def taken_side(side: int, heading_rad: float, goal_heading_rad: float) -> tuple[int, bool, bool]:
    """After a decision that avoids: the side, whether it was taken or changed, and reversed.

    ``side`` is the side held before (0: none); a heading within 1° of the goal's keeps it.
    """
    new = dodge_side(heading_rad, goal_heading_rad)
    if new and new != side:
        return new, True, side != 0
    return side, False, False


@dataclass(frozen=True)
class WalkerView:
    """What the walker knows of itself when deciding.

    Attributes:
        time_s: Now [s].
        xy: Where it is (between its feet) [m].
        heading_rad: The direction it walks now [rad].
        speed_mps: Its speed now [m/s].
        preferred_speed_mps: Its gait's speed [m/s].
        goal_xy: Where it walks to [m].
        lead_s: How long before a new heading takes effect [s]: a step decided at a landing
            starts at the toe-off and carries the body for a step (about half a gait cycle),
            meanwhile it walks on as it walks now; a trim acts at once (0).
    """

    time_s: float
    xy: np.ndarray
    heading_rad: float
    speed_mps: float
    preferred_speed_mps: float
    goal_xy: np.ndarray
    lead_s: float = 0.0

    @property
    def goal_heading_rad(self) -> float:
        """The direction of its goal [rad]."""
        to_goal = self.goal_xy - self.xy
        return float(math.atan2(to_goal[1], to_goal[0]))

    def distance_when_seen(self, other: Percept) -> float:
        """How far the other was when it was seen, from where the walker was then [m].

        The walker's position then is its position now carried back by the sighting's age
        at its velocity now. Measured from where it is now instead, a walker closing in
        would react sooner than its latency after the other came into reach.
        """
        velocity = self.speed_mps * np.array(
            [math.cos(self.heading_rad), math.sin(self.heading_rad)]
        )
        then = np.asarray(self.xy, dtype=float) - velocity * max(other.age_s, 0.0)
        return float(np.hypot(*(np.asarray(other.xy, dtype=float) - then)))


@dataclass(frozen=True)
class Intent:
    """What a decision model wants: a walking direction and a speed.

    Attributes:
        heading_rad: The direction to walk [rad].
        speed_mps: The speed to walk at [m/s].
        reason: Why: ``"goal"`` (no interaction), ``"clear"`` (an interaction, the MPD
            already above the threshold), ``"hesitate"`` (the side undetermined: a step
            slower before taking one), ``"avoid"`` (head-on or a still robot: by path),
            ``"give-way"``, ``"pass-first"`` (a crossing's roles), ``"hold"`` (the MPD raised
            above the threshold: walking on as it walks, the plateau), ``"passed"`` (the
            crossing is behind: back to the goal).
        side: The side it passes the robot on, as the dodge's direction (−1 right, +1 left,
            0 none).
        changed: The side was taken or changed at this decision.
        reversed: The side was given up for the other one (a reversal).
        mpd_m: The MPD of its current motion, as perceived [m] (NaN: not computed, nothing
            seen yet or at its goal).
        adapting: It is in an interaction.
    """

    heading_rad: float
    speed_mps: float
    reason: str
    side: int = 0
    changed: bool = False
    reversed: bool = False
    mpd_m: float = math.nan
    adapting: bool = False


@dataclass(frozen=True)
class MpdParameters:
    """The MPD regulation's parameters, with their sources.

    Attributes:
        threshold_m: The MPD walkers keep [m], in [0.3, 3]: ~1 m between walkers (Olivier et
            al. 2012: no adaptation above, the plateau near it); 1.1 m against the PowerBot
            (its half-width 0.34 m against a person's ~0.25 m).
        horizon_s: An interaction starts when the closest approach is at most this far ahead
            [s], in [0.5, 10] (a static obstacle's avoidance starts ~2.7 m ahead at 1.2 m/s,
            Hackney et al. 2013; walker–walker interactions ~3 s before crossing).
        max_deviation_rad: The largest heading away from the goal's it considers [rad], in
            [0.1, 1.5].
        deviation_scale_rad: The heading change that costs as much as ``speed_weight`` times a
            unit speed change [rad], in [0.05, 1].
        speed_weight: How much a change of speed costs against one of path head-on, in
            [0, 100] (large: by path, Huber et al. 2014).
        give_way_speed_weight: The same for the one who gives way at a crossing, in [0, 100]
            (it slows: Olivier et al. 2013).
        crossing_angle_rad: Paths meeting at more than this (and less than π minus it) cross
            and give the two roles; below, it is head-on (or overtaking) [rad], in
            [0.1, 1.5].
        robot_priority_s: It gives way unless it would reach the crossing this much earlier
            than the robot [s], in [0, 5] (walkers let a robot pass first: Vassallo et al.
            2017).
        hesitation_speed_factor: Where the robot's passing side is ambiguous, the walker's
            first step of the interaction keeps its heading at this fraction of its speed
            before it takes a side [-], in [0.5, 1] (1: no hesitation). Hesitation rises when
            the avoidance side is undetermined (Honma, Koyama, Kawamura 2015); how much a
            walker slows is not measured there: 0.9 keeps head-on avoidance by path (Huber
            et al. 2014).
        hesitation_time_s: It hesitates only with at least this long to the closest approach
            [s], in [0, 10] (later, it has no step to spare).
        clearing_heading_rad: A walker too slow to clear the threshold within the horizon
            starts as early as it needs: when the closest approach is less than 1.5 times the
            time it takes to move the missing MPD sideways walking this far off its goal's
            heading [rad], in [0.1, 1.2]. At 1.3 m/s the horizon decides; at the seed's short
            stride (0.4 m, ~0.4 m/s) it starts ~8 s ahead (older, slower walkers start
            their avoidance earlier: Hackney et al. 2013).
        release_m: An interaction whose straight path to the goal clears the threshold by
            this much (the robot turned away) goes back to the goal [m], in [0, 2].
    """

    threshold_m: float = 1.1
    horizon_s: float = 3.0
    max_deviation_rad: float = math.radians(60.0)
    deviation_scale_rad: float = math.radians(20.0)
    speed_weight: float = 20.0
    give_way_speed_weight: float = 1.0
    crossing_angle_rad: float = math.radians(30.0)
    robot_priority_s: float = 1.0
    hesitation_speed_factor: float = 0.9
    hesitation_time_s: float = 2.0
    clearing_heading_rad: float = math.radians(30.0)
    release_m: float = 0.3

    def __post_init__(self) -> None:
        check_in_range("threshold_m", self.threshold_m, 0.3, 3.0, "m")
        check_in_range("horizon_s", self.horizon_s, 0.5, 10.0, "s")
        check_in_range("max_deviation_rad", self.max_deviation_rad, 0.1, 1.5, "rad")
        check_in_range("deviation_scale_rad", self.deviation_scale_rad, 0.05, 1.0, "rad")
        check_in_range("speed_weight", self.speed_weight, 0.0, 100.0)
        check_in_range("give_way_speed_weight", self.give_way_speed_weight, 0.0, 100.0)
        check_in_range("crossing_angle_rad", self.crossing_angle_rad, 0.1, 1.5, "rad")
        check_in_range("robot_priority_s", self.robot_priority_s, 0.0, 5.0, "s")
        check_in_range("hesitation_speed_factor", self.hesitation_speed_factor, 0.5, 1.0)
        check_in_range("hesitation_time_s", self.hesitation_time_s, 0.0, 10.0, "s")
        check_in_range("clearing_heading_rad", self.clearing_heading_rad, 0.1, 1.2, "rad")
        check_in_range("release_m", self.release_m, 0.0, 2.0, "m")

    def onset_horizon_s(self, mpd_m: float, speed_mps: float) -> float:
        """How far ahead a closest approach at ``mpd_m`` starts an interaction [s].

        The horizon, or 1.5 times the time the walker needs to move the missing MPD sideways
        at :attr:`clearing_heading_rad` off its goal's heading, whichever is longer.
        """
        sideways = max(speed_mps, 0.05) * math.sin(self.clearing_heading_rad)
        return max(self.horizon_s, 1.5 * max(0.0, self.threshold_m - mpd_m) / sideways)


SPEED_FACTORS = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5)
"""The speeds it considers, as fractions of its preferred one (slowing, never stopping)."""

DEVIATION_STEP_RAD = math.radians(1.0)
"""The headings it considers are this far apart [rad]."""


def _wrap(angle: float | np.ndarray) -> float | np.ndarray:
    return np.remainder(np.asarray(angle) + math.pi, 2 * math.pi) - math.pi


class MpdModel:
    """The MPD regulation as a decision model (see the module's docstring).

    Args:
        parameters: The regulation's parameters.
        rng: Draws its preferred side, once per interaction whose side is undetermined.
        p_right: Probability that the preferred side is the right, in [0, 1].
        ambiguity_m: The robot predicted to pass closer than this to its line leaves the side
            undetermined: it takes its preference [m].
    """

    name = "mpd"

    def __init__(
        self,
        parameters: MpdParameters,
        rng: np.random.Generator,
        *,
        p_right: float = 0.5,
        ambiguity_m: float = 0.2,
    ) -> None:
        check_in_range("p_right", p_right, 0.0, 1.0)
        self.parameters = parameters
        self.rng = rng
        self.p_right = p_right
        self.ambiguity_m = ambiguity_m
        self.side = 0
        self.role = ""
        self.adapting = False
        self.hesitated = False
        p = parameters
        count = round(p.max_deviation_rad / DEVIATION_STEP_RAD)
        self._deviations = np.arange(-count, count + 1) * DEVIATION_STEP_RAD
        self._speeds = np.array(SPEED_FACTORS)

    def decide(self, me: WalkerView, robot: Percept | None) -> Intent:
        """The direction and speed to walk, from the robot as perceived (``None``: not seen)."""
        p = self.parameters
        goal = me.goal_heading_rad
        if robot is None:
            return Intent(goal, me.preferred_speed_mps, "goal")
        current = me.speed_mps * np.array([math.cos(me.heading_rad), math.sin(me.heading_rad)])
        mpd_now, _ = minimal_predicted_distance(robot.xy - me.xy, robot.velocity - current)
        # Where both will be when the new heading takes effect: the choice starts from there.
        relative = robot.xy - me.xy + (robot.velocity - current) * me.lead_s
        straight = me.preferred_speed_mps * np.array([math.cos(goal), math.sin(goal)])
        mpd, t_star = minimal_predicted_distance(relative, robot.velocity - straight)
        mpd0, t0 = float(mpd), float(t_star)
        _, t_now = minimal_predicted_distance(robot.xy - me.xy, robot.velocity - straight)
        if float(t_now) <= 0.0 or (t0 <= 0.0 and not self.adapting):
            # Nothing ahead (or the crossing is behind): to the goal.
            reason = "passed" if self.adapting else "goal"
            self.adapting, self.side, self.role, self.hesitated = False, 0, "", False
            return Intent(goal, me.preferred_speed_mps, reason, mpd_m=float(mpd_now))
        if not self.adapting and (
            mpd0 >= p.threshold_m or t0 > p.onset_horizon_s(mpd0, me.preferred_speed_mps)
        ):
            return Intent(goal, me.preferred_speed_mps, "goal", mpd_m=float(mpd_now))
        if self.adapting and self.side != 0:
            if mpd0 >= p.threshold_m + p.release_m:
                # The straight way clears with room to spare (the robot turned away): goal.
                return Intent(
                    goal,
                    me.preferred_speed_mps,
                    "clear",
                    side=self.side,
                    mpd_m=float(mpd_now),
                    adapting=True,
                )
            held, _ = minimal_predicted_distance(relative, robot.velocity - current)
            if float(held) >= p.threshold_m:
                # The MPD regulated: walk on as it walks (the plateau) until the crossing.
                return Intent(
                    me.heading_rad,
                    me.speed_mps,
                    "hold",
                    side=self.side,
                    mpd_m=float(mpd_now),
                    adapting=True,
                )
        self.adapting = True
        headings = goal + self._deviations
        speeds = self._speeds * me.preferred_speed_mps
        velocities = (
            speeds[None, :, None]
            * np.stack([np.cos(headings), np.sin(headings)], axis=-1)[:, None, :]
        )  # (headings, speeds, 2)
        distance, _ = minimal_predicted_distance(relative, robot.velocity - velocities)
        role = self._role(me, robot, goal)
        weight = p.give_way_speed_weight if role == "give-way" else p.speed_weight
        cost = (self._deviations[:, None] / p.deviation_scale_rad) ** 2 + weight * (
            1.0 - self._speeds[None, :]
        ) ** 2
        feasible = distance >= p.threshold_m
        changed = reversed_ = False
        if self.side == 0:
            side = self._choose_side(me, robot, relative, straight, t0, role)
            if side == 0:  # undetermined: a step slower on its way, looking (Honma et al.)
                return Intent(
                    goal,
                    p.hesitation_speed_factor * me.preferred_speed_mps,
                    "hesitate",
                    mpd_m=float(mpd_now),
                    adapting=True,
                )
            self.side = side
            changed = True
        dodge = np.sign(self._deviations)[:, None]
        on_side = (dodge == self.side) | (dodge == 0)
        allowed = feasible & on_side
        if not allowed.any() and (feasible & ~on_side).any():
            if not self._gives_up_side(robot):
                # It keeps its side and the way it walks on it, slowly, while the other gives
                # up its own (the largest MPD on its side would turn it back toward the
                # middle, across the other's way back).
                return Intent(
                    me.heading_rad,
                    float(self._speeds[-1] * me.preferred_speed_mps),
                    "keep-side",
                    side=self.side,
                    mpd_m=float(mpd_now),
                    adapting=True,
                )
            self.side, changed, reversed_ = -self.side, True, True
            allowed = feasible & (dodge != -self.side)
        if allowed.any():
            index = np.unravel_index(np.argmin(np.where(allowed, cost, np.inf)), cost.shape)
        else:  # no motion keeps the threshold: the largest MPD on its side
            index = np.unravel_index(np.argmax(np.where(on_side, distance, -np.inf)), cost.shape)
        reason = role or "avoid"
        if index == (len(self._deviations) // 2, 0) and mpd0 >= p.threshold_m:
            reason = "clear"
        return Intent(
            float(headings[index[0]]),
            float(speeds[index[1]]),
            reason,
            side=self.side,
            changed=changed,
            reversed=reversed_,
            mpd_m=float(mpd_now),
            adapting=True,
        )

    def _gives_up_side(self, other: Percept) -> bool:
        """Whether it takes the other side when its own is blocked (the other came into it).

        Against the robot, always. Between two walkers, only the one that took its left: two
        walkers head-on who chose at the same moment, neither seeing the other's choice, took
        the same side of the corridor (one its right, the other its left); when both see it
        and both reverse at once they meet again, the dance of the pavement (a model of this
        "sidewalk salsa": Siebinga 2025) — before this rule, 2 of the pedestrian report's 20
        head-on pairs touched. People settle it by the side they keep to with one another
        (~70 % pass on the right, Xiao et al. 2019), a convention a robot is not known to
        share (≈ 50/50 against one, Yamauchi et al. 2025): the one on its left gives way, the
        one on its right keeps its side and its heading, and slows.
        """
        return not other.seen.person or self.side == LEFT

    def _role(self, me: WalkerView, robot: Percept, goal: float) -> str:
        """``"give-way"`` or ``"pass-first"`` where the paths cross; else ``""`` (head-on)."""
        p = self.parameters
        if self.role:
            return "" if self.role == "head-on" else self.role  # settled early and kept
        heading = robot.heading_rad
        if math.isnan(heading) or robot.speed_mps < 0.1:
            self.role = "head-on"  # a still robot: an obstacle, passed by path
            return ""
        angle = abs(float(_wrap(heading - goal)))
        if not p.crossing_angle_rad < angle < math.pi - p.crossing_angle_rad:
            self.role = "head-on"  # not a crossing: a robot turning later does not make one
            return ""
        # Where the two straight paths meet, and when each gets there.
        mine = np.array([math.cos(goal), math.sin(goal)])
        theirs = robot.velocity / robot.speed_mps
        matrix = np.column_stack([mine, -theirs])
        along = np.linalg.solve(matrix, robot.xy - me.xy)
        t_me = along[0] / max(me.preferred_speed_mps, 1e-6)
        t_robot = along[1] / robot.speed_mps
        self.role = "pass-first" if t_me < t_robot - p.robot_priority_s else "give-way"
        return self.role

    def _choose_side(
        self,
        me: WalkerView,
        robot: Percept,
        relative: np.ndarray,
        straight: np.ndarray,
        t0: float,
        role: str,
    ) -> int:
        """The dodge's side: the role's, else away from the robot's passing, else preferred.

        0 (undetermined) once per interaction where the robot's passing side is ambiguous and
        the model hesitates (:attr:`MpdParameters.hesitation_speed_factor` below 1).
        """
        goal = me.goal_heading_rad
        left = np.array([-math.sin(goal), math.cos(goal)])
        if role:
            # Giving way passes behind the robot: the dodge is against the robot's motion
            # across the walker's line; passing first, with it.
            across = float(robot.velocity @ left)
            behind = RIGHT if across > 0.0 else LEFT
            return behind if role == "give-way" else -behind
        miss = float((relative + (robot.velocity - straight) * t0) @ left)
        if abs(miss) >= self.ambiguity_m:
            return RIGHT if miss > 0.0 else LEFT
        p = self.parameters
        if not self.hesitated and p.hesitation_speed_factor < 1.0 and t0 >= p.hesitation_time_s:
            self.hesitated = True
            return 0
        return RIGHT if self.rng.random() < self.p_right else LEFT
