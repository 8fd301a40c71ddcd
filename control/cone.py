"""A sound guidance variant: the least turn that clears the collision cone, shown and kept.

The seed's guidance (:mod:`control.guidance`, eqs. 17-24) is kept as written: it is what the
lab tests. Measured against it (issue "A pedestrian the evidence supports"), its failures come
from the law itself: the turn's size is a gain times ψ's distance to the cone's edge, so it
can be too small to be seen or to clear; it is decided once at a landing and held for a cycle
whatever the walker does; the eq. 24 recovery turns the robot back toward its goal line —
the walker's side — as soon as eq. 17 says no collision, when the walker may still be short
of its clearance; and D_R is a tuning constant. :class:`ConeGuidance` changes each of these,
against the equations:

- **eqs. 17-18 (the cone)**: the same idea — the relative velocity's direction against the
  cone of directions that would bring the walker within D_R — but as the minimal predicted
  distance (MPD) of the two straight motions, with D_R from proxemics: the robot's
  half-diagonal, the intimate zone (0.45 m, Hall) and half a stride of the legs
  (:attr:`ConeParameters.clearance_m`);
- **eqs. 20-23 (the turn)**: instead of ω = c2 (φ - ψ) held for T, the *smallest heading
  change* whose straight motion keeps the MPD at or above D_R plus a margin, re-evaluated
  every scan (so it follows what the walker does), but never smaller than before until the
  walker has committed (turning back toward the walker is what a walker reads as a cue); at
  least the heading change whose lateral speed a person can see
  (:attr:`ConeParameters.visible_lateral_mps`; the seed's premise is that the walker reads
  the turn); ties (the walker straight ahead) go to the robot's right
  (keep right); the side taken is kept — where no heading on it clears, the robot slows
  (to 3/4, 1/2, 1/4 of its cruise speed); only when the other side alone has cleared for
  :attr:`ConeParameters.switch_after_s` (the walker has taken the robot's side) does it
  change sides, once an avoidance;
- **eq. 24 (the recovery)**: back toward the goal only when the goal's heading itself clears
  *and* the walker has committed — its MPD to the robot as it would have driven on, straight
  from where it started avoiding (which only the walker's own motion changes), has stayed
  10 cm above its value then through the last :attr:`ConeParameters.commitment_s` — or the
  walker is behind the robot, clear of its rear (:data:`PASSED_FRACTION`); a walker whose
  track is lost unpassed is still avoided for :attr:`ConeParameters.lost_hold_s`.

Like the seed's, it reads only the tracker's persons (body position and velocity); it drives
at cruise speed but where its side does not clear, and ignores static obstacles.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field

import numpy as np

from common.checks import check_in_range
from common.motion import minimal_predicted_distance
from control.controller import Command, Controller, CruiseParameters, Situation
from control.geometry import wrap_angle

__all__ = ["ConeGuidance", "ConeParameters"]

RIGHT, LEFT = -1, 1


@dataclass(frozen=True)
class ConeParameters:
    """The cone guidance's tuning, with the sources of its defaults.

    Attributes:
        clearance_m: D_R, the centre-to-centre distance the walker is kept at [m], in
            [0.3, 3]: the PowerBot's half-diagonal (~0.45 m), the intimate zone's 0.45 m
            (Hall 1966; passing-distance studies: Pacchierotti et al. 2006) and ~0.45 m for
            the legs about the body's centre (the swinging foot half a step ahead of it).
        margin_m: Added to D_R when choosing a heading [m], in [0, 1].
        visible_lateral_mps: A turn shows at least this lateral speed [m/s], in [0, 0.5].
        max_turn_rad: The largest heading away from the goal it takes [rad], in [0.1, 1.5].
        horizon_s: Only a closest approach within this long ahead is a conflict [s], in
            [1, 20].
        commitment_s: The recovery waits for the MPD to have risen over this long [s], in
            [0, 3].
        switch_after_s: Where only the other side clears for this long, the robot takes it —
            once an avoidance (the walker has taken the robot's side) [s], in [0, 3].
        lost_hold_s: The walker it avoids unseen (hidden, its track lost), it keeps its
            avoidance this long before it recovers [s], in [0, 5].
        heading_gain: ω = gain × the heading error [1/s], in (0, 20].
        cruise: Cruise speed, goal gain and limits.
    """

    clearance_m: float = 1.35
    margin_m: float = 0.15
    visible_lateral_mps: float = 0.1
    max_turn_rad: float = math.radians(70.0)
    horizon_s: float = 8.0
    commitment_s: float = 0.5
    switch_after_s: float = 0.3
    lost_hold_s: float = 1.0
    heading_gain: float = 2.0
    cruise: CruiseParameters = field(default_factory=CruiseParameters)

    def __post_init__(self) -> None:
        check_in_range("clearance_m", self.clearance_m, 0.3, 3.0, "m")
        check_in_range("margin_m", self.margin_m, 0.0, 1.0, "m")
        check_in_range("visible_lateral_mps", self.visible_lateral_mps, 0.0, 0.5, "m/s")
        check_in_range("max_turn_rad", self.max_turn_rad, 0.1, 1.5, "rad")
        check_in_range("horizon_s", self.horizon_s, 1.0, 20.0, "s")
        check_in_range("commitment_s", self.commitment_s, 0.0, 3.0, "s")
        check_in_range("switch_after_s", self.switch_after_s, 0.0, 3.0, "s")
        check_in_range("lost_hold_s", self.lost_hold_s, 0.0, 5.0, "s")
        check_in_range("heading_gain", self.heading_gain, 0.0, 20.0, "1/s", open_low=True)


COMMITTED_RISE_M = 0.1
"""The walker has committed when its MPD to the reference stays this much above where it was
when the avoidance started [m]."""

PASSED_FRACTION = 0.5
"""A walker being avoided is passed once it is this fraction of D_R behind the robot's centre
along its way to the goal (clear of its rear, the legs included): a recovery while the walker
is still beside the robot turns the robot toward it, and a walker that reads the robot's
turning (the seed's) takes that for a cue."""

SLOWER = (0.75, 0.5, 0.25)
"""Where no heading on its side clears at cruise speed: these fractions of it are tried."""

DEVIATION_STEP_RAD = math.radians(1.0)
"""The headings considered are this far apart [rad]."""


def _mpd_of(relative: np.ndarray, velocity: np.ndarray, horizon_s: float) -> np.ndarray:
    """The MPD alone (:func:`common.motion.minimal_predicted_distance`)."""
    return minimal_predicted_distance(relative, velocity, horizon_s)[0]


class ConeGuidance(Controller):
    """The sound guidance variant (see the module's docstring).

    Args:
        parameters: Its tuning.
    """

    name = "cone-guidance"

    def __init__(self, parameters: ConeParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else ConeParameters()
        super().__init__(self.parameters.cruise)
        count = round(self.parameters.max_turn_rad / DEVIATION_STEP_RAD)
        self._deviations = np.arange(-count, count + 1) * DEVIATION_STEP_RAD
        self._clear()

    def _clear(self) -> None:
        self.side = 0
        self.target_id: int | None = None
        self._mpd_history: collections.deque[tuple[float, float]] = collections.deque()
        self._reference: tuple[float, np.ndarray, np.ndarray] = (0.0, np.zeros(2), np.zeros(2))
        self._baseline, self._baseline_t = 0.0, 0.0
        self._blocked_since = math.nan
        self._switched = False
        self._seen_s = -math.inf
        self._last = (0.0, 0.0)
        self._held, self._held_side = 0.0, 0

    def _reset(self) -> None:
        self._clear()

    def _command(self, situation: Situation) -> Command:
        p = self.parameters
        robot = situation.robot
        here = np.array([robot.x_m, robot.y_m])
        to_goal = situation.goal_xy - here
        goal = math.atan2(to_goal[1], to_goal[0])
        speed = p.cruise.speed_mps
        conflict = self._conflict(situation, here, goal, speed)
        self.mode = "cruise" if conflict is None else ("avoid" if self.side else "cruise")
        lost = self.side != 0 and not any(
            person.person_id == self.target_id for person in situation.persons
        )
        if conflict is None and lost and situation.time_s - self._seen_s < p.lost_hold_s:
            # The walker it avoids is not tracked this scan (hidden, or its track lost near the
            # robot): it keeps its avoidance for a while rather than turn back toward it.
            self.mode = "avoid"
            return self._steer(situation, *self._last)
        if conflict is None:
            if self.side:
                self._log(situation.time_s, "recover", 0, "clear")
            self.side, self.target_id = 0, None
            return self._steer(situation, goal, speed)
        relative, person_velocity, person_id = conflict
        self._seen_s = situation.time_s
        fresh = person_id != self.target_id or self.side == 0
        if fresh:
            self._mpd_history.clear()
            self.target_id = person_id
            # The reference: the robot as it would have driven on, straight to its goal.
            self._reference = (
                situation.time_s,
                here.copy(),
                np.array([math.cos(goal), math.sin(goal)]),
            )
        # The walker's commitment: its MPD to the reference, which only its own motion changes.
        t0, start, direction = self._reference
        virtual = start + speed * (situation.time_s - t0) * direction
        reference = float(
            _mpd_of(here + relative - virtual, person_velocity - speed * direction, p.horizon_s)
        )
        self._mpd_history.append((situation.time_s, reference))
        if fresh:
            self._baseline, self._baseline_t = reference, situation.time_s
        oldest = situation.time_s - 2 * p.commitment_s - 1e-9
        while self._mpd_history and self._mpd_history[0][0] < oldest:
            self._mpd_history.popleft()
        headings = goal + self._deviations
        velocities = speed * np.stack([np.cos(headings), np.sin(headings)], axis=1)
        distance = _mpd_of(relative, person_velocity - velocities, p.horizon_s)
        wanted = p.clearance_m + p.margin_m
        goal_clears = distance[len(self._deviations) // 2] >= wanted
        if goal_clears and (self.side == 0 or self._committed(p.commitment_s)):
            if self.side:
                self._log(situation.time_s, "recover", 0, "the walker committed")
            self.side = 0
            self.mode = "cruise"
            return self._steer(situation, goal, speed)
        visible = math.asin(min(1.0, p.visible_lateral_mps / max(speed, 1e-9)))
        feasible = (distance >= wanted) & (np.abs(self._deviations) >= visible - 1e-12)
        self.mode = "avoid"
        if self.side == 0:  # a new avoidance: nothing held from an earlier one
            self._switched, self._blocked_since = False, math.nan
            self._held, self._held_side = 0.0, 0
            self.side = self._choose_side(feasible, distance)
            self._log(situation.time_s, "turn_start", self.side, "least clearing turn")
        on_side = np.sign(self._deviations) == self.side
        choice = feasible & on_side
        other = feasible & ~on_side & (self._deviations != 0.0)
        if choice.any() or not other.any():
            self._blocked_since = math.nan
        elif math.isnan(self._blocked_since):
            self._blocked_since = situation.time_s
        if not self._switched and situation.time_s - self._blocked_since >= p.switch_after_s - 1e-9:
            # The walker has taken the robot's side for a while: the robot gives it up (once).
            self.side, self._switched = -self.side, True
            self._blocked_since = math.nan
            self._log(situation.time_s, "turn_start", self.side, "the walker took its side")
            on_side = np.sign(self._deviations) == self.side
            choice = feasible & on_side
        if choice.any():
            index = int(np.argmin(np.where(choice, np.abs(self._deviations), np.inf)))
            return self._avoid(situation, float(headings[index]), speed)
        # Nothing on its side clears at cruise speed: slower, the least turn that clears;
        # failing that, the most clearance on its side, at the slowest.
        for factor in SLOWER:
            slow = speed * factor
            velocities = slow * np.stack([np.cos(headings), np.sin(headings)], axis=1)
            distance = _mpd_of(relative, person_velocity - velocities, p.horizon_s)
            choice = (distance >= wanted) & on_side
            if choice.any():
                index = int(np.argmin(np.where(choice, np.abs(self._deviations), np.inf)))
                return self._avoid(situation, float(headings[index]), slow)
        index = int(np.argmax(np.where(on_side, distance, -np.inf)))
        return self._avoid(situation, float(headings[index]), speed * SLOWER[-1])

    def _conflict(
        self, situation: Situation, here: np.ndarray, goal: float, speed: float
    ) -> tuple[np.ndarray, np.ndarray, int] | None:
        """The person to avoid (the soonest conflict), or ``None``.

        A conflict: the closest approach ahead within the horizon, and, driving to the goal,
        closer than D_R plus the margin — or the person being avoided, until passed.
        """
        p = self.parameters
        best: tuple[float, np.ndarray, np.ndarray, int] | None = None
        straight = speed * np.array([math.cos(goal), math.sin(goal)])
        for person in situation.persons:
            relative = np.asarray(person.body_position, dtype=float) - here
            velocity = np.asarray(person.body_velocity, dtype=float)
            mpd_goal = float(_mpd_of(relative, velocity - straight, p.horizon_s))
            w = velocity - straight
            speed2 = float(w @ w)
            t_star = 0.0 if speed2 < 1e-12 else -float(relative @ w) / speed2
            involved = self.side != 0 and person.person_id == self.target_id
            if involved:
                behind = -PASSED_FRACTION * p.clearance_m * float(np.hypot(*straight))
                if float(relative @ straight) <= behind:
                    continue  # passed: behind the robot, clear of its rear, on its way
                t_star = max(t_star, 0.0)  # a walker's velocity is noisy: not a reason to stop
            elif not 0.0 < t_star <= p.horizon_s or mpd_goal >= p.clearance_m + p.margin_m:
                continue  # moving apart, too far ahead to matter yet, or clear
            if best is None or t_star < best[0]:
                best = (t_star, relative, velocity, person.person_id)
        return None if best is None else best[1:]

    def _choose_side(self, feasible: np.ndarray, distance: np.ndarray) -> int:
        """The side of the least clearing turn; a tie (within 2°) goes right (keep right)."""
        magnitudes = np.abs(self._deviations)
        right = feasible & (self._deviations < 0)
        left = feasible & (self._deviations > 0)
        if not right.any() and not left.any():  # nothing clears: the side with more room
            room_right = distance[self._deviations < 0].max()
            room_left = distance[self._deviations > 0].max()
            return RIGHT if room_right >= room_left else LEFT
        least_right = magnitudes[right].min() if right.any() else math.inf
        least_left = magnitudes[left].min() if left.any() else math.inf
        return LEFT if least_left < least_right - math.radians(2.0) else RIGHT

    def _committed(self, window_s: float) -> bool:
        """Whether the walker committed: its MPD to the reference stayed up for ``window_s``.

        Up: :data:`COMMITTED_RISE_M` above its value when the avoidance started.
        """
        history = self._mpd_history
        if not history:
            return False
        now = history[-1][0]
        if self._baseline_t > now - window_s + 1e-9:
            return False  # not avoiding for a whole window yet
        recent = [m for t, m in history if t >= now - window_s - 1e-9]
        return all(m >= self._baseline + COMMITTED_RISE_M for m in recent)

    def _avoid(self, situation: Situation, heading: float, speed: float) -> Command:
        """Steer the avoidance: never back toward the walker's side before it has committed.

        The least clearing turn shrinks as the walker moves aside; following it would turn the
        robot back toward the walker, which a walker reading the robot's turning (the seed's)
        takes for a cue to change sides. So the deviation only grows until the walker has
        committed (or the side changes).
        """
        to_goal = situation.goal_xy - np.array([situation.robot.x_m, situation.robot.y_m])
        goal = math.atan2(to_goal[1], to_goal[0])
        deviation = wrap_angle(heading - goal)
        held = self._held if self._held_side == self.side else 0.0
        if not self._committed(self.parameters.commitment_s):
            deviation = self.side * max(abs(deviation), abs(held))
        self._held, self._held_side = deviation, self.side
        heading = goal + deviation
        self._last = (heading, speed)
        return self._steer(situation, heading, speed)

    def _steer(self, situation: Situation, heading: float, speed: float) -> Command:
        error = wrap_angle(heading - situation.robot.yaw_rad)
        return Command(speed, self.parameters.heading_gain * error)
