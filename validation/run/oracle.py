"""The oracle estimator: what a perfect tracker would report, from past gait events only.

It stands in for :class:`~estimation.tracker.MultiPersonTracker` in the closed loop
(``run_encounter(..., estimator="oracle")``, ``pedlab encounter --estimator oracle``), so that a
controller's failures can be told apart from the estimator's. Each walker's legs are the true
0.1 m sections' centroids (what the laser sees of a leg; velocities by differences between
scans), never hidden; its stage and landings come from its true gait events (toe-off,
mid-swing, heel strike) once ``delay_s`` has passed since each — never from the future — and
T_i, d and T are learned from those events as the tracker learns them from its landings. A
landing is reported at the first scan ``delay_s`` or more after its heel strike, dated to the
heel strike, with confidence 1.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np

from biped.gait import (
    SIDES,
    AccelerationForm,
    GaitEvent,
    GaitParameters,
    Stage,
    seed_acceleration_magnitude,
)
from biped.section import LegSection
from common.checks import check_in_range
from estimation.landing import Landing
from estimation.person import LegEstimate, PedestrianEstimate
from estimation.stage import StageState

__all__ = ["ESTIMATORS", "OracleEstimator", "WalkerTruth"]

ESTIMATORS = ("tracker", "oracle")
"""The estimators the closed loop runs with."""

_COVARIANCE = np.diag([1e-6, 1e-6, 1e-4, 1e-4])
"""The oracle's stated covariance: a millimetre, a centimetre a second."""


@dataclass(frozen=True)
class WalkerTruth:
    """One walker at one scan, as the simulator knows it.

    Attributes:
        person_id: The id it is reported under.
        sections: Its legs' cuts by the laser's plane.
        events: Its gait events in world time (any order; future ones are not read).
    """

    person_id: int
    sections: dict[str, LegSection]
    events: tuple[GaitEvent, ...]


@dataclass
class _Memory:
    """What the oracle keeps of a walker between scans."""

    time_s: float | None = None
    positions: dict[str, np.ndarray] = field(default_factory=dict)
    reported: set[float] = field(default_factory=set)
    landings: list[Landing] = field(default_factory=list)

    @property
    def last_landing(self) -> Landing | None:
        """The latest landing reported."""
        return self.landings[-1] if self.landings else None


class OracleEstimator:
    """True legs, stages and landings of every walker (see the module's docstring).

    Args:
        delay_s: How long after an event the oracle knows of it [s], in [0, 1].
        form: The A_ave form its reported a_ave follows (the seed's by default).
    """

    def __init__(self, delay_s: float = 0.0, form: AccelerationForm = AccelerationForm.SEED):
        check_in_range("oracle delay_s", delay_s, 0.0, 1.0, "s")
        self.delay_s = delay_s
        self.form = form
        self._prior = GaitParameters.normal()  # T_i, d and T until the events give them
        self._memory: dict[int, _Memory] = {}

    def step(self, time_s: float, walkers: list[WalkerTruth]) -> list[PedestrianEstimate]:
        """Every walker whose both legs the plane cuts, at scan time ``time_s``."""
        estimates = []
        for walker in walkers:
            memory = self._memory.setdefault(walker.person_id, _Memory())
            positions = {s: np.asarray(walker.sections[s].centroid, dtype=float) for s in SIDES}
            if not all(np.all(np.isfinite(p)) for p in positions.values()):
                continue  # a foot above the plane: a tracker would not see this leg either
            dt = time_s - memory.time_s if memory.time_s is not None else 0.0
            velocities = {
                s: (positions[s] - memory.positions[s]) / dt
                if dt > 0.0 and s in memory.positions
                else np.zeros(2)
                for s in SIDES
            }
            memory.time_s, memory.positions = time_s, positions
            known = sorted(
                (e for e in walker.events if e.time_s <= time_s - self.delay_s + 1e-12),
                key=lambda e: e.time_s,
            )
            stage = self._stage(time_s, known, positions, memory)
            legs = {
                s: LegEstimate(positions[s].copy(), velocities[s], _COVARIANCE.copy(), False)
                for s in SIDES
            }
            estimates.append(
                PedestrianEstimate(
                    time_s=time_s,
                    legs=legs,
                    stage=stage,
                    body_position=0.5 * (positions["left"] + positions["right"]),
                    body_velocity=0.5 * (velocities["left"] + velocities["right"]),
                    nis=dict.fromkeys(SIDES, 0.0),
                    person_id=walker.person_id,
                )
            )
        return estimates

    def _stage(
        self,
        time_s: float,
        known: list[GaitEvent],
        positions: dict[str, np.ndarray],
        memory: _Memory,
    ) -> StageState:
        """The stage state from the events known at ``time_s``."""
        strikes = [e for e in known if e.kind == "heel_strike"]
        landing = None
        for strike in strikes:
            if strike.time_s not in memory.reported:
                memory.reported.add(strike.time_s)
                if strike is strikes[-1]:  # older ones were before this walker was seen
                    landing = Landing(strike.time_s, strike.side, positions[strike.side], 1.0)
                    memory.landings.append(landing)
        idle, stride, cycle = _learned(known, memory, self._prior)
        last = known[-1] if known else None
        idling, liftoff, stage = None, None, Stage.DOUBLE_SUPPORT
        if last is not None and last.kind in ("toe_off", "mid_swing"):
            idling = last.side
            liftoff = max(e.time_s for e in known if e.kind == "toe_off" and e.side == last.side)
            right = idling == "right"
            if last.kind == "toe_off":
                stage = Stage.RIGHT_SWING_ACCELERATING if right else Stage.LEFT_SWING_ACCELERATING
            else:
                stage = Stage.RIGHT_SWING_DECELERATING if right else Stage.LEFT_SWING_DECELERATING
        upcoming = Stage.RIGHT_SWING_ACCELERATING
        if strikes and strikes[-1].side == "right":
            upcoming = Stage.LEFT_SWING_ACCELERATING
        if liftoff is not None:
            next_landing = liftoff + idle
        elif memory.last_landing is not None:
            next_landing = memory.last_landing.time_s + cycle / 2
        else:
            next_landing = time_s + cycle / 2
        return StageState(
            idling=idling,
            stage=stage,
            seed_stage=stage if stage else upcoming,
            landing=landing,
            last_landing=memory.last_landing,
            next_landing_s=next_landing,
            idle_time_s=idle,
            stride_m=stride,
            cycle_s=cycle,
            a_ave_mps2=seed_acceleration_magnitude(stride, idle, self.form),
            liftoff_s=liftoff,
        )


def _learned(
    known: list[GaitEvent], memory: _Memory, prior: GaitParameters
) -> tuple[float, float, float]:
    """(T_i, d, T) from the known events; ``prior``'s until there are some."""
    swings = []
    for strike in (e for e in known if e.kind == "heel_strike"):
        offs = [
            e.time_s
            for e in known
            if e.kind == "toe_off" and e.side == strike.side and e.time_s < strike.time_s
        ]
        if offs:
            swings.append(strike.time_s - max(offs))
    cycles = []
    for side in SIDES:
        times = [e.time_s for e in known if e.kind == "heel_strike" and e.side == side]
        cycles += list(np.diff(times))
    idle = float(np.mean(swings[-6:])) if swings else prior.swing_time_s
    cycle = float(np.mean(cycles[-6:])) if cycles else prior.period_s
    strides = []
    for side in SIDES:
        own = [x.position for x in memory.landings if x.side == side]
        strides += [float(np.hypot(*(b - a))) for a, b in pairwise(own)]
    stride = float(np.mean(strides[-6:])) if strides else prior.stride_m
    return idle, stride, cycle
