"""A walker that steers by heading and speed: a decision model, and the steps that carry it out.

Decision and execution apart: a decision model (:class:`~biped.pedestrian.mpd.MpdModel`)
says which way and how fast to walk from what the walker perceives of the robot, after its
perceptual latency (:class:`~biped.pedestrian.perception.Perception`); the step adapter of
:class:`SteeringPedestrian` turns that into foot placements:

- **a step ahead** (Patla et al. 1991: foot placement is planned a step ahead): at each
  landing the next step's heading change (at most :attr:`StepAdapter.max_turn_per_step_rad`
  a step: turns of 30-60° fit in one stride when cued a step ahead, Hollands, Patla, Vickers
  2002) and its length (the speed, at the gait's cadence: shorter steps to slow);
- **a trim in the swing** (Zhang et al. 2020: mid-swing corrections of foot placement, ~155 ms
  latency, gain ~0.8): at the toe-off the landing of the swing that starts is moved sideways
  toward the heading the model now wants, by at most :attr:`StepAdapter.max_trim_m`.

So the walker turns (its heading follows its path, no crab-walk), slows by shorter steps, and
comes to rest at its goal. Whatever the model decides, the step turns away or shortens while
a collision with the robot is predicted too soon (:class:`~biped.pedestrian.yielding.Yielding`,
the rule every walker shares, the seed's too).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from biped.gait import GaitParameters
from biped.pedestrian.mpd import Intent, MpdModel, MpdParameters, WalkerView
from biped.pedestrian.orca import OrcaModel, OrcaParameters
from biped.pedestrian.perception import Percept, Perception, RobotSighting
from biped.pedestrian.reactive import PedestrianDecision, PedestrianParameters, ReactivePedestrian
from biped.pedestrian.social_force import SocialForceModel, SocialForceParameters
from biped.walk import LiveWalk, Step, Walker
from common.checks import check_in_range

__all__ = [
    "DecisionModel",
    "Pedestrian",
    "SteeringPedestrian",
    "StepAdapter",
    "decision_model",
    "make_pedestrian",
]


class DecisionModel(Protocol):
    """What a steering walker asks of its decision model."""

    name: str

    def decide(self, me: WalkerView, robot: Percept | None) -> Intent:
        """The heading and speed to walk, from the walker's view of itself and of the robot."""
        ...


@dataclass(frozen=True)
class StepAdapter:
    """How an intent becomes steps (see the module's docstring).

    Attributes:
        max_turn_per_step_rad: The largest heading change of one step [rad], in [0, 0.8].
        max_trim_m: The largest sideways trim of a landing at toe-off [m], in [0, 0.2].
        trim_gain: The share of the wanted sideways change a trim makes, in [0, 1] (Zhang
            et al. 2020: ~0.8).
        min_trim_m: Trims smaller than this are not made [m], in [0, 0.05].
        length_quantum_m: Step lengths are whole multiples of this [m], in [0.001, 0.05], so
            that the swings of a slowing walker repeat (each new length is a new swing OCP).
        min_speed_factor: The shortest step as a fraction of the gait's, in [0.3, 1].
        swing_quantum_m: The walker's :attr:`~biped.walk.Walker.swing_quantum_m` at least
            [m], in [1e-6, 0.01]: a turned step starts its swing at any distance behind the
            stance foot, and each distance would be a new OCP.
    """

    max_turn_per_step_rad: float = math.radians(20.0)
    max_trim_m: float = 0.05
    trim_gain: float = 0.8
    min_trim_m: float = 0.005
    length_quantum_m: float = 0.01
    min_speed_factor: float = 0.5
    swing_quantum_m: float = 0.005

    def __post_init__(self) -> None:
        check_in_range("max_turn_per_step_rad", self.max_turn_per_step_rad, 0.0, 0.8, "rad")
        check_in_range("max_trim_m", self.max_trim_m, 0.0, 0.2, "m")
        check_in_range("trim_gain", self.trim_gain, 0.0, 1.0)
        check_in_range("min_trim_m", self.min_trim_m, 0.0, 0.05, "m")
        check_in_range("length_quantum_m", self.length_quantum_m, 0.001, 0.05, "m")
        check_in_range("min_speed_factor", self.min_speed_factor, 0.3, 1.0)
        check_in_range("swing_quantum_m", self.swing_quantum_m, 1e-6, 0.01, "m")

    def step(
        self,
        intent: Intent,
        heading_rad: float,
        gait: GaitParameters,
        min_speed_factor: float | None = None,
    ) -> Step:
        """The next step toward ``intent`` from walking along ``heading_rad``.

        ``min_speed_factor``: the shortest step this once, instead of
        :attr:`min_speed_factor` (a walker yielding before a collision).
        """
        turn = _wrap(intent.heading_rad - heading_rad)
        turn = min(max(turn, -self.max_turn_per_step_rad), self.max_turn_per_step_rad)
        shortest = self.min_speed_factor if min_speed_factor is None else min_speed_factor
        factor = min(max(intent.speed_mps / gait.speed_mps, shortest), 1.0)
        quantum = self.length_quantum_m
        length = round(factor * gait.step_length_m / quantum) * quantum
        return Step(round(length, 6), gait.step_width_m, heading_change_rad=turn)

    def trim(self, intent: Intent, heading_rad: float, length_m: float) -> float:
        """The sideways trim [m, + left] of a landing ``length_m`` ahead along ``heading_rad``."""
        wanted = self.trim_gain * length_m * math.sin(_wrap(intent.heading_rad - heading_rad))
        trim = min(max(wanted, -self.max_trim_m), self.max_trim_m)
        return trim if abs(trim) >= self.min_trim_m else 0.0


def _wrap(angle: float) -> float:
    return float(math.remainder(angle, 2 * math.pi))


@dataclass
class SteeringPedestrian:
    """A walker steered by a decision model (see the module's docstring).

    Its interface is :class:`~biped.pedestrian.ReactivePedestrian`'s: :meth:`see` the robot
    at every simulation step, :meth:`configuration` at each sample; :attr:`decisions` logs
    every step decided and every trim made.

    Args:
        walker: The walker (human and gait).
        parameters: The pedestrian's parameters: its latency, preferred side, reaction
            distance, ambiguity and walking distance are read.
        rng: The source of its random choices.
        origin_xy: Where it starts in the world [m] (between its feet).
        heading_rad: Its initial walking direction in the world [rad]; its goal lies
            ``parameters.walk_distance_m`` ahead.
        model: Its decision model (default: the one ``parameters.model`` names).
        adapter: How its intents become steps.
    """

    walker: Walker
    parameters: PedestrianParameters
    rng: np.random.Generator
    origin_xy: Sequence[float] = (0.0, 0.0)
    heading_rad: float = 0.0
    model: DecisionModel | None = None
    adapter: StepAdapter = field(default_factory=StepAdapter)
    decisions: list[PedestrianDecision] = field(default_factory=list)
    side: int = 0
    dances: int = 0
    walk: LiveWalk = field(init=False)
    perception: Perception = field(init=False)
    goal_xy: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        p, gait = self.parameters, self.walker.gait
        if self.walker.swing_quantum_m < self.adapter.swing_quantum_m:
            self.walker = copy.copy(self.walker)  # the same human, gait and cache
            self.walker.swing_quantum_m = self.adapter.swing_quantum_m
        self.perception = Perception(p.latency_s)
        if self.model is None:
            self.model = decision_model(p, self.rng)
        self.walk = LiveWalk(
            self.walker,
            Step(gait.step_length_m / 2, gait.step_width_m),
            origin_xy=self.origin_xy,
            heading_rad=self.heading_rad,
        )
        direction = np.array([math.cos(self.heading_rad), math.sin(self.heading_rad)])
        self.goal_xy = np.asarray(self.origin_xy, dtype=float) + p.walk_distance_m * direction

    @property
    def gait(self) -> GaitParameters:
        """The pedestrian's gait."""
        return self.walker.gait

    def see(self, sighting: RobotSighting) -> None:
        """Record where the robot is now (called at every simulation step)."""
        self.perception.see(sighting)

    def configuration(self, time_s: float) -> np.ndarray:
        """The whole-body configuration at ``time_s``: deciding first at a landing or a toe-off."""
        if self.walk.awaiting_step(time_s):
            step, longer = self._next_step(time_s)
            self.walk.plan(step, time_s=time_s, alternatives=longer)
        if self.walk.can_steer(time_s):
            trim = self._trim(time_s)
            if trim:
                self.walk.steer(trim, time_s=time_s)
        return self.walk.configuration(time_s)

    def view(self, time_s: float, lead_s: float = 0.0) -> WalkerView:
        """The walker as it knows itself at ``time_s``: between its landed feet, its heading.

        ``lead_s``: how long before what it decides now takes effect (:class:`WalkerView`).
        """
        feet = self.walk.feet_xy(time_s)
        gait = self.gait
        speed = self.walk.steps[-1].length_m / gait.step_length_m * gait.speed_mps
        return WalkerView(
            float(time_s),
            (feet["left"] + feet["right"]) / 2,
            self.walk.walking_heading_rad,
            speed,
            gait.speed_mps,
            self.goal_xy,
            lead_s,
        )

    def _next_step(self, time_s: float) -> tuple[Step | None, list[Step]]:
        """At a landing: the step toward the model's intent, and its alternatives.

        The step is ``None`` at the goal; the alternatives, where yielding shortened it, are
        longer ones (:meth:`~biped.walk.LiveWalk.plan`).
        """
        gait = self.gait
        me = self.view(time_s, lead_s=gait.period_s / 2)  # the step carries it from toe-off
        if float(np.hypot(*(self.goal_xy - me.xy))) < gait.step_length_m:
            self._record(time_s, Intent(me.heading_rad, 0.0, "stop"), None, 0.0, None)
            return None, []
        assert self.model is not None
        percept = self.perception.at(time_s)
        decided = self.model.decide(me, percept)
        intent = self._yield(me, decided, percept)
        if intent is decided:
            step, longer = self.adapter.step(intent, me.heading_rad, gait), []
        else:
            yielding = self.parameters.yielding
            step = self.adapter.step(intent, me.heading_rad, gait, yielding.min_speed_factor)
            unhurried = self.adapter.step(decided, me.heading_rad, gait)
            longer = yielding.longer_steps(step, unhurried.length_m, gait.step_length_m)
        self._record(time_s, intent, percept, 0.0, step)
        return step, longer

    def _yield(self, me: WalkerView, intent: Intent, percept: Percept | None) -> Intent:
        """``intent``, turned and slowed while a collision with the robot is predicted too soon."""
        if percept is None:
            return intent
        heading, factor = self.parameters.yielding.velocity(
            me.xy,
            intent.heading_rad,
            intent.speed_mps,
            percept.xy,
            percept.velocity,
            intent.side,
            choosing=intent.adapting,
        )
        if factor >= 1.0 and heading == intent.heading_rad:
            return intent
        return dataclasses.replace(
            intent, heading_rad=heading, speed_mps=factor * intent.speed_mps, adapting=True
        )

    def _trim(self, time_s: float) -> float:
        """At a toe-off: the sideways trim of the landing toward the model's intent now [m]."""
        assert self.model is not None
        percept = self.perception.at(time_s)
        me = self.view(time_s)
        intent = self._yield(me, self.model.decide(me, percept), percept)
        trim = self.adapter.trim(
            intent, self.walk.walking_heading_rad, self.walk.steps[-1].length_m
        )
        if trim or intent.changed:
            self._record(time_s, intent, percept, trim, None)
        return trim

    def _record(
        self,
        time_s: float,
        intent: Intent,
        percept: Percept | None,
        trim_m: float,
        step: Step | None,
    ) -> None:
        me = self.view(time_s)
        left = np.array([-math.sin(me.heading_rad), math.cos(me.heading_rad)])
        cue = offset = 0.0
        if percept is not None:
            cue = float(percept.velocity @ left)
            relative = percept.xy - me.xy
            own = me.speed_mps * np.array([math.cos(me.heading_rad), math.sin(me.heading_rad)])
            w = percept.velocity - own
            speed2 = float(w @ w)
            t = 0.0 if speed2 < 1e-12 else max(0.0, -float(relative @ w) / speed2)
            offset = float((relative + w * t) @ left)
        # A change of side is a change from the last side taken (a model that takes the same
        # side again after an interaction ended has not changed it).
        changed = intent.side != 0 and intent.side != self.side
        if changed and self.side != 0:
            self.dances += 1
        if intent.side:
            self.side = intent.side
        self.decisions.append(
            PedestrianDecision(
                time_s=float(time_s),
                on_course=intent.adapting,
                side=intent.side,
                changed=changed,
                blocked=intent.reversed,
                reason=intent.reason,
                cue_mps=cue,
                offset_m=offset,
                shift_m=float(trim_m),
                heading_change_rad=0.0 if step is None else step.heading_change_rad,
                speed_factor=(
                    intent.speed_mps / self.gait.speed_mps
                    if step is None
                    else step.length_m / self.gait.step_length_m
                ),
                mpd_m=intent.mpd_m,
            )
        )


def decision_model(parameters: PedestrianParameters, rng: np.random.Generator) -> DecisionModel:
    """The steering model ``parameters.model`` names, with the pedestrian's shared parameters.

    Raises:
        ValueError: For ``"seed"`` (not a steering model: :class:`ReactivePedestrian`).
    """
    p = parameters
    if p.model == "mpd":
        return MpdModel(
            MpdParameters(),
            rng,
            p_right=p.p_right,
            ambiguity_m=p.ambiguity_m,
        )
    if p.model == "social-force":
        return SocialForceModel(SocialForceParameters(), reaction_distance_m=p.reaction_distance_m)
    if p.model == "orca":
        return OrcaModel(OrcaParameters(), reaction_distance_m=p.reaction_distance_m)
    raise ValueError(f"{p.model!r} is not a steering model (mpd, social-force, orca)")


def make_pedestrian(
    walker: Walker,
    parameters: PedestrianParameters,
    rng: np.random.Generator,
    *,
    origin_xy: Sequence[float] = (0.0, 0.0),
    heading_rad: float = 0.0,
) -> Pedestrian:
    """The pedestrian of ``parameters.model`` (:data:`~biped.pedestrian.DECISION_MODELS`)."""
    if parameters.model == "seed":
        return ReactivePedestrian(
            walker, parameters, rng, origin_xy=origin_xy, heading_rad=heading_rad
        )
    return SteeringPedestrian(walker, parameters, rng, origin_xy=origin_xy, heading_rad=heading_rad)


Pedestrian = ReactivePedestrian | SteeringPedestrian
"""Any of the lab's pedestrians (they share ``see``, ``configuration``, ``walk``,
``decisions``)."""
