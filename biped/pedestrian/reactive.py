"""A reactive pedestrian: it decides where its next foot goes only at its own landings.

The seed (§3.3) argues that a walker can redirect only when force can go into the next swing:
at the landing both feet are constrained, and the direction shown to the walker by then can
be acted on from the start of the next swing. :class:`ReactivePedestrian` makes that a rule.
Once per landing it decides, in two moments of the double support that follows it:

- at the heel strike, the next step's length (its gait's; or the walk ends);
- at the toe-off that ends the double support, as force goes into the swing, where that
  swing lands sideways — the one decision that depends on the robot.

Between, its plan is fixed. It looks at the robot itself (the true robot: a person sees it,
it needs no sensor):

1. **Collision course.** It predicts both motions at constant velocity — itself along its
   walking line at its gait's speed, the robot with its current velocity — and finds the
   closest approach. The robot is on a collision course when it is within
   :attr:`PedestrianParameters.reaction_distance_m`, the approach is still ahead, and the
   robot's lateral offset from the walking line at the closest approach is smaller than
   :attr:`~PedestrianParameters.clearance_m`.
2. **Choosing a side.** The robot's *visible lateral motion* is the speed across the
   pedestrian's walking direction that its turning adds over
   :attr:`~PedestrianParameters.anticipation_s` (:meth:`ReactivePedestrian.lateral_cue_mps`);
   it is a cue when faster than :attr:`~PedestrianParameters.lateral_cue_mps`. With a cue,
   the pedestrian takes the side opposite to it with probability ``p_comply`` (the robot
   shows the way, seed Fig. 5 b-1/b-2); otherwise — no cue, or not complying — it takes the
   side away from the robot when the robot is predicted to pass clearly to one side (beyond
   :attr:`~PedestrianParameters.ambiguity_m`), the smaller dodge, and else its preferred side,
   its right with probability ``p_right``.
3. **Dodging by foot placement.** Each following swing lands up to
   :attr:`~PedestrianParameters.max_shift_per_step_m` sideways (the ``lateral_shift_m`` of a
   :class:`biped.Step`) until the predicted passing offset reaches the clearance; the inside
   foot no further than :data:`MIN_STEP_WIDTH_M` short of the stance foot's line (no
   crossover steps).
4. **The dance.** At a later toe-off, if the robot's visible lateral motion is towards the
   side chosen and the robot is again on a collision course, the side is blocked (both
   dodged the same way, Fig. 5 b-3/b-4): the pedestrian re-decides with the same rule, and a
   change of side is counted as a dance.
5. **Yielding.** At each landing, while it predicts a collision with the robot sooner than
   :attr:`~PedestrianParameters.yield_time_s` (itself on along its line, the robot on at
   its velocity), the next step is shorter (:class:`~biped.pedestrian.yielding.Yielding`,
   the rule every walker shares; logged as a ``"yield"`` decision). Its predictions then
   use the speed it walks at.

Every random draw comes from the generator passed in, so the same seed gives the same walk.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from biped.gait import GaitParameters
from biped.pedestrian.names import DECISION_MODELS, DEFAULT_LATENCY_S, DEFAULT_MODEL
from biped.pedestrian.perception import Perception, RobotSighting
from biped.pedestrian.yielding import Yielding
from biped.walk import LiveWalk, Step, Walker
from common.checks import check_in_range
from common.motion import closest_approach

__all__ = [
    "DECISION_MODELS",
    "MIN_STEP_WIDTH_M",
    "PedestrianDecision",
    "PedestrianParameters",
    "ReactivePedestrian",
    "RobotSighting",
    "closest_approach",
]

MIN_STEP_WIDTH_M = 0.05
"""The inside foot of a dodge lands at least this far beside the stance foot's line [m]."""

RIGHT, LEFT = -1, 1
"""Sides in the pedestrian's frame (y to its left): its right is −1, its left +1."""


@dataclass(frozen=True)
class PedestrianParameters:
    """How the pedestrian reacts.

    ``pedlab evaluate`` samples every one of them per trial
    (:func:`~validation.run.scenario.sample_scenario`), with the walker and the sensor.

    Attributes:
        p_comply: Probability of taking the side opposite to the robot's visible lateral
            motion when there is one, in [0, 1].
        p_right: Probability that its own preferred side is its right, in [0, 1].
        lateral_cue_mps: Lateral robot speed seen as a cue [m/s], in [0.01, 1].
        anticipation_s: How far ahead the robot's lateral motion is read from its turning
            [s], in [0, 2] (see :meth:`ReactivePedestrian.lateral_cue_mps`).
        reaction_distance_m: The pedestrian reacts to a robot closer than this [m], in
            [0.5, 20].
        ambiguity_m: Without a cue (or not complying), a robot predicted to pass further than
            this to one side sends the pedestrian to the other, the smaller dodge; closer
            to its line, the pedestrian follows its preference [m], in [0, 2].
        clearance_m: Lateral centre-to-centre distance it wants when passing [m], in
            [0.2, 3] (half the PowerBot's 0.68 m width, a leg's reach and a margin).
        max_shift_per_step_m: Largest sideways shift of the walking line in one step [m], in
            [0, 0.5].
        redecide: May re-decide at later landings when its side is blocked (the dance).
        walk_distance_m: It stops after walking this far along its initial direction [m],
            in [1, 50].
        model: Its decision model, one of :data:`DECISION_MODELS` (default
            :data:`~biped.pedestrian.names.DEFAULT_MODEL`, ``mpd``); the fields above are the
            ``seed`` model's, but for ``p_right``, ``ambiguity_m`` and ``walk_distance_m``,
            which every model reads, and ``reaction_distance_m``, which ``social-force`` and
            ``orca`` read too (``mpd`` reacts by its horizon, wherever the robot is).
        latency_s: Its perceptual latency [s], in [0, 1]: it acts on the robot as it was this
            long ago (0: at once, the seed's reading; people: ~0.15 s and more, the default).
        yield_time_s: Every model's last resort (:class:`~biped.pedestrian.yielding.Yielding`):
            it gives way — the seed's walker by a shorter step, a steering one by a turn or a
            shorter step — while it predicts a collision with the robot sooner than this [s],
            in [0, 5] (0: never; the walks of the versions before).
    """

    p_comply: float = 0.8
    p_right: float = 0.5
    lateral_cue_mps: float = 0.08
    anticipation_s: float = 1.0
    reaction_distance_m: float = 4.5
    ambiguity_m: float = 0.2
    clearance_m: float = 0.9
    max_shift_per_step_m: float = 0.25
    redecide: bool = True
    walk_distance_m: float = 9.0
    model: str = DEFAULT_MODEL
    latency_s: float = DEFAULT_LATENCY_S
    yield_time_s: float = Yielding.time_s

    def __post_init__(self) -> None:
        check_in_range("p_comply", self.p_comply, 0.0, 1.0)
        check_in_range("p_right", self.p_right, 0.0, 1.0)
        check_in_range("lateral_cue_mps", self.lateral_cue_mps, 0.01, 1.0, "m/s")
        check_in_range("anticipation_s", self.anticipation_s, 0.0, 2.0, "s")
        check_in_range("reaction_distance_m", self.reaction_distance_m, 0.5, 20.0, "m")
        check_in_range("ambiguity_m", self.ambiguity_m, 0.0, 2.0, "m")
        check_in_range("clearance_m", self.clearance_m, 0.2, 3.0, "m")
        check_in_range("max_shift_per_step_m", self.max_shift_per_step_m, 0.0, 0.5, "m")
        check_in_range("walk_distance_m", self.walk_distance_m, 1.0, 50.0, "m")
        if self.model not in DECISION_MODELS:
            raise ValueError(
                f"model must be one of {', '.join(DECISION_MODELS)}, got {self.model!r}"
            )
        check_in_range("latency_s", self.latency_s, 0.0, 1.0, "s")
        check_in_range("yield_time_s", self.yield_time_s, 0.0, 5.0, "s")

    @property
    def yielding(self) -> Yielding:
        """Its last resort before a collision: :attr:`yield_time_s` with the rule's defaults."""
        return Yielding(time_s=self.yield_time_s)


@dataclass(frozen=True)
class PedestrianDecision:
    """What the pedestrian decided after one landing.

    Attributes:
        time_s: When it was taken: the toe-off after a landing (``"stop"``, ``"yield"``: the
            landing) [s].
        on_course: The robot was on a collision course.
        side: The side chosen (−1 right, +1 left, 0 none yet).
        changed: The side changed at this decision (a dance when one was chosen before).
        blocked: The chosen side was blocked by the robot's lateral motion.
        reason: ``"comply"``, ``"natural"``, ``"prefer"``, ``"keep"``, ``"none"``,
            ``"stop"`` or ``"yield"`` (the seed's walker, at a landing: a shorter step before
            a predicted collision); a steering model's :attr:`~biped.pedestrian.mpd.Intent.reason`.
        cue_mps: The robot's visible lateral speed, positive to the pedestrian's left [m/s].
        offset_m: Predicted lateral offset of the robot at the closest approach, positive to
            the pedestrian's left [m].
        shift_m: The sideways shift given to the next step, positive to the left [m].
        heading_change_rad: The turn given to the next step, anticlockwise [rad] (the
            steering models; the seed's walker keeps its heading).
        speed_factor: The next step's length over the gait's (the steering models; 1: its
            gait's).
        mpd_m: The minimal predicted distance when deciding [m] (the steering models; NaN:
            not computed).
    """

    time_s: float
    on_course: bool
    side: int
    changed: bool
    blocked: bool
    reason: str
    cue_mps: float
    offset_m: float
    shift_m: float
    heading_change_rad: float = 0.0
    speed_factor: float = 1.0
    mpd_m: float = math.nan


@dataclass
class ReactivePedestrian:
    """A walker that chooses a side at its landings (see the module's docstring).

    Args:
        walker: The walker (human and gait).
        parameters: The reaction parameters.
        rng: The source of its random choices.
        origin_xy: Where it starts in the world [m] (between its feet).
        heading_rad: Its initial walking direction in the world [rad].
    """

    walker: Walker
    parameters: PedestrianParameters
    rng: np.random.Generator
    origin_xy: Sequence[float] = (0.0, 0.0)
    heading_rad: float = 0.0
    decisions: list[PedestrianDecision] = field(default_factory=list)
    side: int = 0
    dances: int = 0
    walk: LiveWalk = field(init=False)
    perception: Perception = field(init=False)
    _last_seen_s: float = field(init=False, default=-math.inf)
    _speed_factor: float = field(init=False, default=1.0)

    def __post_init__(self) -> None:
        self.perception = Perception(self.parameters.latency_s)
        gait = self.walker.gait
        self.walk = LiveWalk(
            self.walker,
            Step(gait.step_length_m / 2, gait.step_width_m),
            origin_xy=self.origin_xy,
            heading_rad=self.heading_rad,
        )

    @property
    def gait(self) -> GaitParameters:
        """The pedestrian's gait."""
        return self.walker.gait

    def see(self, sighting: RobotSighting) -> None:
        """Record where the robot is now (called at every simulation step)."""
        self.perception.see(sighting)
        self._last_seen_s = sighting.time_s

    def _seen(self, time_s: float | None) -> tuple[RobotSighting | None, float]:
        """The sighting acted on at ``time_s`` (default: the last one's time), and that time."""
        now = self._last_seen_s if time_s is None else time_s
        percept = self.perception.at(now)
        return (None if percept is None else percept.seen), now

    def configuration(self, time_s: float) -> np.ndarray:
        """The whole-body configuration at ``time_s``, deciding first if a foot has landed.

        At a landing the next step's length is fixed (or the walk ends); at the toe-off that
        ends the double support, the side and the shift of that step are decided.
        """
        if self.walk.awaiting_step(time_s):
            step = self._next_step(time_s)
            longer = [] if step is None else self._longer(step)
            self.walk.plan(step, time_s=time_s, alternatives=longer)
            if step is not None:  # the step taken: a shortened one may have been lengthened
                self._speed_factor = self.walk.steps[-1].length_m / self.gait.step_length_m
        if self.walk.can_steer(time_s):
            shift = self._decide(time_s)
            if shift:
                self.walk.steer(shift, time_s=time_s)
        return self.walk.configuration(time_s)

    # --- Perception -------------------------------------------------------------------------

    def _frame(self, time_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Its position on the walking line (between the feet on the floor), forward, left."""
        heading = self.walk.walking_heading_rad
        forward = np.array([math.cos(heading), math.sin(heading)])
        left = np.array([-forward[1], forward[0]])
        landed = [xy for _, xy, t in self.walk.foot_placements() if t <= time_s + 1e-9]
        feet = landed[-2:]
        while len(feet) < 2:
            feet.append(self.walk.to_world(np.zeros(2)))
        return (feet[0] + feet[1]) / 2, forward, left

    def lateral_cue_mps(self, time_s: float | None = None) -> float:
        """The robot's visible lateral motion, + to the pedestrian's left [m/s].

        The lateral speed its turning adds in :attr:`PedestrianParameters.anticipation_s`
        (its lateral acceleration ω × v, read ahead): a person reads a robot veering to a side
        from its turning. A robot that keeps a straight path across the walker's shows no cue
        — its path is in the collision prediction already.
        """
        last, now = self._seen(time_s)
        if last is None:
            return 0.0
        _, _, left = self._frame(now)
        velocity = np.asarray(last.velocity, dtype=float)
        turning = last.turn_rate_radps * np.array([-velocity[1], velocity[0]])
        return float(self.parameters.anticipation_s * turning @ left)

    def predicted_offset(self, time_s: float | None = None) -> tuple[bool, float]:
        """Whether the robot is on a collision course, and its offset at the closest approach."""
        robot, now = self._seen(time_s)
        if robot is None:
            return False, math.inf
        here, forward, left = self._frame(now)
        relative = robot.xy - here
        distance = float(np.hypot(*relative))
        velocity = forward * self.gait.speed_mps * self._speed_factor
        horizon = self.parameters.reaction_distance_m / max(self.gait.speed_mps, 0.1)
        t_star, at = closest_approach(relative, robot.velocity - velocity, horizon)
        offset = float(at @ left)
        ahead = float(relative @ forward) > 0.0
        on_course = (
            distance < self.parameters.reaction_distance_m
            and ahead
            and t_star > 0.0
            and abs(offset) < self.parameters.clearance_m
        )
        return on_course, offset

    # --- Decisions --------------------------------------------------------------------------

    def _choose(self, cue: float, offset: float) -> tuple[int, str]:
        p = self.parameters
        draw_comply, draw_side = self.rng.random(), self.rng.random()
        if abs(cue) > p.lateral_cue_mps and draw_comply < p.p_comply:
            return (RIGHT if cue > 0.0 else LEFT), "comply"
        if abs(offset) >= p.ambiguity_m:
            # The robot clearly to one side: the side away from it needs the smaller dodge.
            return (RIGHT if offset > 0.0 else LEFT), "natural"
        return (RIGHT if draw_side < p.p_right else LEFT), "prefer"

    def _next_step(self, time_s: float) -> Step | None:
        """At a landing: a full step of its gait, or ``None`` once it has walked far enough."""
        p, gait = self.parameters, self.gait
        here, _, _ = self._frame(time_s)
        direction = np.array([math.cos(self.heading_rad), math.sin(self.heading_rad)])
        travelled = float((here - np.asarray(self.origin_xy)) @ direction)
        if travelled >= p.walk_distance_m - gait.step_length_m:
            on_course, offset = self.predicted_offset(time_s)
            self._record(time_s, on_course, False, False, "stop", self.lateral_cue_mps(), offset, 0)
            return None
        factor = self._yield_factor(time_s)
        if factor < 1.0:
            # A collision predicted too soon: a shorter step (the side stays its decision's).
            on_course, offset = self.predicted_offset(time_s)
            cue = self.lateral_cue_mps(time_s)
            self._record(time_s, True, False, False, "yield", cue, offset, 0.0, factor)
        length = gait.step_length_m if factor >= 1.0 else round(factor * gait.step_length_m, 6)
        return Step(length, gait.step_width_m)

    def _longer(self, step: Step) -> list[Step]:
        """The alternatives of a step shortened by yielding, up to a full one."""
        full = self.gait.step_length_m
        return self.parameters.yielding.longer_steps(step, full, full)

    def _yield_factor(self, time_s: float) -> float:
        """The fraction of its gait's step it takes next (:class:`Yielding`; 1: a full one)."""
        percept = self.perception.at(time_s)
        if percept is None:
            return 1.0
        here, _, _ = self._frame(time_s)
        return self.parameters.yielding.speed_factor(
            here, self.walk.walking_heading_rad, self.gait.speed_mps, percept.xy, percept.velocity
        )

    def _decide(self, time_s: float) -> float:
        """At a toe-off: the side, and the sideways shift of the swing that starts [m]."""
        p = self.parameters
        cue = self.lateral_cue_mps(time_s)
        on_course, offset = self.predicted_offset(time_s)
        changed = blocked = False
        reason = "none"
        if on_course and self.side == 0:
            self.side, reason = self._choose(cue, offset)
            changed = True
        elif on_course:
            # The robot moving towards the side taken blocks it (both dodged the same way).
            blocked = abs(cue) > p.lateral_cue_mps and (cue > 0.0) == (self.side == LEFT)
            reason = "keep"
            if blocked and p.redecide:
                side, reason = self._choose(cue, offset)
                if side != self.side:
                    self.side, changed = side, True
                    self.dances += 1
        shift = 0.0
        if on_course and self.side != 0:
            # Robot offset after shifting s to the side: offset - side * s; wanted: -side * clear.
            needed = max(0.0, p.clearance_m + self.side * offset)
            limit = p.max_shift_per_step_m
            swinging = self.walk.swings[-1].side
            if (swinging == "left") == (self.side == RIGHT):
                # The inside foot (the left one when going right): it lands no closer than
                # MIN_STEP_WIDTH_M to the stance foot's line, it does not cross over; the rest
                # of the dodge goes to the next, outside, foot.
                limit = min(limit, max(0.0, self.gait.step_width_m - MIN_STEP_WIDTH_M))
            shift = self.side * min(needed, limit)
        self._record(time_s, on_course, changed, blocked, reason, cue, offset, shift)
        return shift

    def _record(
        self,
        time_s: float,
        on_course: bool,
        changed: bool,
        blocked: bool,
        reason: str,
        cue: float,
        offset: float,
        shift: float,
        speed_factor: float = 1.0,
    ) -> None:
        self.decisions.append(
            PedestrianDecision(
                time_s,
                on_course,
                self.side,
                changed,
                blocked,
                reason,
                cue,
                offset,
                shift,
                speed_factor=speed_factor,
            )
        )
