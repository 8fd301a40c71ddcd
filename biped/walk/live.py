"""A walk decided one step at a time while it is sampled (the closed loop's pedestrian)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from biped.errors import GaitInfeasible
from biped.gait import GaitEvent
from biped.walk.frames import configuration_to_world, heading_vector
from biped.walk.placement import Step, SwingPlan
from biped.walk.timeline import Phase
from biped.walk.walker import Walker
from common.planar import point_to_world

__all__ = ["LiveWalk"]


class LiveWalk:
    """A walk decided one step at a time while it is sampled forward in time (closed loop).

    A pedestrian can change where its next foot goes only when the previous one lands (the
    seed's §3.3): so the walk is planned up to the next heel strike, and :meth:`plan` — the
    step that follows — may be called only once the sampled time has reached it; the step's
    landing may then still be moved sideways by :meth:`steer` at its toe-off, the end of the
    double support that follows the landing, when force goes into the swing. The start
    is the same as :meth:`Walker.walk`'s (standing, the right foot first); :meth:`plan` with
    ``None`` ends the walk with the settle to rest, after which the walker stands.

    The walk runs in the walker's own frame (x forward at the start, y to the left); the
    configurations returned are placed in the world by ``(origin_xy, heading_rad)``.

    Args:
        walker: The walker (human, gait, cache, IK iterations).
        first: The first step (a half step from standing, usually).
        origin_xy: Where the walker's frame starts in the world [m].
        heading_rad: The walker's initial walking direction in the world [rad].
    """

    def __init__(
        self,
        walker: Walker,
        first: Step,
        *,
        origin_xy: Sequence[float] = (0.0, 0.0),
        heading_rad: float = 0.0,
    ) -> None:
        self.walker = walker
        self.origin_xy = np.array(origin_xy, dtype=float)
        if self.origin_xy.shape != (2,) or not np.all(np.isfinite(self.origin_xy)):
            raise ValueError(f"origin_xy must be two finite numbers, got {origin_xy!r}")
        if not math.isfinite(heading_rad):
            raise ValueError(f"heading_rad must be finite, got {heading_rad!r}")
        self.heading_rad = float(heading_rad)
        self._placer = walker.foot_placer(first.width_m)
        self._builder = walker.phase_builder(self._placer.initial)
        self._body = walker.whole_body()
        self._phases: list[Phase] = []
        self._phase_index = 0
        self.swings: list[SwingPlan] = []
        self.steps: list[Step] = []
        self.stopped = False
        self._steered = False
        self._time = -math.inf
        self._append(first)

    def _append(self, step: Step) -> None:
        swing = self._placer.place(step)
        self.swings.append(swing)
        self.steps.append(step)
        self._phases.extend(self._builder.add(swing))

    @property
    def planned_until_s(self) -> float:
        """The end of the plan [s]: the last planned heel strike (or the rest, once stopped)."""
        return self._builder.t

    def awaiting_step(self, time_s: float) -> bool:
        """At ``time_s`` the last planned foot has landed and the next step is not decided."""
        return not self.stopped and time_s >= self.planned_until_s

    @property
    def events(self) -> list[GaitEvent]:
        """The gait events planned so far (toe-off, mid-swing, heel strike), by time."""
        return sorted((e for s in self.swings for e in s.events), key=lambda e: e.time_s)

    def foot_placements(self) -> list[tuple[str, np.ndarray, float]]:
        """Each planned landing: (side, sole position in the world [m], heel-strike time [s])."""
        out = []
        for swing in self.swings:
            land = next(e.time_s for e in swing.events if e.kind == "heel_strike")
            out.append((swing.side, self.to_world(swing.target_pose.xy), land))
        return out

    def feet_xy(self, time_s: float) -> dict[str, np.ndarray]:
        """Where each foot last stood at ``time_s``: its latest landing, or its start [m]."""
        feet = {side: self.to_world(pose.xy) for side, pose in self._placer.initial.items()}
        for side, xy, land in self.foot_placements():
            if land <= time_s + 1e-9:
                feet[side] = xy
        return feet

    def to_world(self, xy: np.ndarray) -> np.ndarray:
        """A point of the walker's frame in the world [m]."""
        pose = (float(self.origin_xy[0]), float(self.origin_xy[1]), self.heading_rad)
        return np.array(point_to_world(pose, float(xy[0]), float(xy[1])))

    @property
    def walking_heading_rad(self) -> float:
        """The direction of the last planned step in the world [rad]."""
        return self.heading_rad + self._placer.heading

    @property
    def next_toe_off_s(self) -> float:
        """When the last planned swing leaves the floor [s] (its target can change until then)."""
        swing = self.swings[-1]
        return next(e.time_s for e in swing.events if e.kind == "toe_off")

    def can_steer(self, time_s: float) -> bool:
        """At ``time_s`` the last planned swing is at its toe-off and has not been sampled."""
        return (
            not self.stopped
            and not self._steered
            and self._time < self.next_toe_off_s <= time_s < self.planned_until_s
        )

    def steer(self, lateral_shift_m: float, *, time_s: float) -> None:
        """Move the landing of the swing that starts now sideways (+ left) [m], at toe-off.

        Where the foot that leaves the floor will land is decided as it leaves it, when force
        goes into the swing (seed §3.3); its length was fixed at the landing before. The shift
        adds to the step's :attr:`Step.lateral_shift_m`, within its [-0.5, 0.5] m.

        Raises:
            ValueError: If the swing has already started (been sampled), was already steered,
                or the total shift leaves its range.
        """
        if not self.can_steer(time_s):
            raise ValueError(
                f"a swing can be steered only at its toe-off ({self.next_toe_off_s:.3f} s) "
                f"before it is sampled, once; asked at {time_s:.3f} s"
            )
        step = dataclasses.replace(
            self.steps[-1], lateral_shift_m=self.steps[-1].lateral_shift_m + lateral_shift_m
        )  # validates the total
        swing = self.swings[-1]
        forward = heading_vector(swing.heading)
        # In place: the placer's and the phase builder's feet are this same pose.
        swing.target_pose.xy += lateral_shift_m * np.array([-forward[1], forward[0]])
        self.steps[-1] = step
        self._steered = True

    def plan(self, step: Step | None, *, time_s: float, alternatives: Sequence[Step] = ()) -> None:
        """Decide at ``time_s`` the next step (``None``: stop, come to rest and stand).

        The step starts at the last planned landing, however late after it the decision is
        taken (a closed loop decides at its first sample past the landing). Where the step's
        swing has no solution, each of ``alternatives`` is tried in turn (a walker that
        shortens its steps abruptly: the shortest swing after a long one may not exist).

        Raises:
            ValueError: If the last planned foot has not landed yet (a plan changes only at
                landings), or the walk has stopped.
            GaitInfeasible: If neither the step's swing nor any alternative's has a solution.
        """
        if self.stopped:
            raise ValueError("the walk has stopped; no step can follow")
        if time_s < self.planned_until_s or time_s < self._time:
            raise ValueError(
                f"a step can be decided only at a landing: the plan runs to "
                f"{self.planned_until_s:.3f} s, the decision is at {time_s:.3f} s"
            )
        if step is None:
            self._phases.append(self._builder.finish())
            self.stopped = True
        else:
            for k, candidate in enumerate([step, *alternatives]):
                try:
                    self._append(candidate)
                    break
                except GaitInfeasible:
                    if k == len(alternatives):
                        raise
            self._steered = False

    def configuration(self, time_s: float) -> np.ndarray:
        """The whole-body configuration at ``time_s`` in the world (times must not go back).

        Past the plan's end the pose of its end is held (a stopped walker stands; a walker
        awaiting its next step is frozen at the landing until :meth:`plan` is called).
        """
        if time_s < self._time:
            raise ValueError(f"time must not go back: {time_s} s after {self._time} s")
        self._time = float(time_s)
        phases = self._phases
        while self._phase_index < len(phases) - 1 and time_s >= phases[self._phase_index].end_s:
            self._phase_index += 1
        phase = phases[self._phase_index]
        q = self._body.solve(*phase.targets(min(float(time_s), phase.end_s)))
        return configuration_to_world(q, self.origin_xy, self.heading_rad)
