"""From a plan of steps to a whole-body walk: the swing OCP's paths, then placo's IK.

A :class:`Walker` turns a plan (a list of :class:`Step`) into a
:class:`~biped.trajectory.GaitTrajectory` for a :class:`~biped.model.HumanModel`:

1. **Foot placement.** The feet start side by side, standing. Each step moves the swinging
   foot (the right first, as the seed's Stage 1) to ``length`` ahead of the stance foot along
   the new heading and ``width`` beside it, the walking line shifted by ``lateral_shift`` —
   pedestrians avoid by foot placement. After the last step the walker comes to rest in
   double support, one foot ahead of the other (a stop, without a closing step).
2. **Sagittal paths.** Each swing is the ballistic OCP of :mod:`biped.swing` between the
   previous and the new placement (cached by parameters): it fixes the swing foot's path and
   pitch and the hip's path over the stance foot. Double support joins swings: the hip follows
   a cubic Hermite between the states at the two ends, the leading foot rolls flat about its
   heel, the trailing foot carries on rolling about its toe from where its heel rise left it
   (:attr:`Walker.push_off`: the stance heel rises in terminal stance, the next swing starts
   from a 40° knee) to its toe-off pitch. The hip sways towards the
   stance foot by :attr:`Walker.sway_fraction` of the half width. The stance knee is not the
   OCP's straight leg: the hip is lowered by what :attr:`Walker.stance_knee` (a loading-response
   flexion of 18° at 12 % of the cycle, near straight by midstance) shortens the leg, from
   heel strike through double support and single support.
3. **Whole body.** placo's ``KinematicsSolver`` tracks, at each sample, both sole frames as
   hard tasks (so the stance foot does not slide) and the trunk frame (position and upright
   orientation) as a soft task, with a small joint regularisation; q is warm-started from
   the previous sample.
4. **Ground truth.** Ankles and the cross-sections at the laser height by pinocchio FK on
   q(t), events (toe-off, mid-swing, heel strike) from the plan's timeline, stages from them.
"""

from __future__ import annotations

import dataclasses
import time as _time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from biped.errors import GaitInfeasible
from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.swing import SegmentParameters, SwingCache, SwingSolution, SwingSpec
from biped.trajectory import GaitTrajectory, ground_truth
from biped.walk.frames import Pose
from biped.walk.placement import FootPlacer, Step, SwingPlan
from biped.walk.targets import BodyTargets, PushOff, StanceKnee
from biped.walk.timeline import Phase, PhaseBuilder
from biped.walk.whole_body import WholeBody
from common.checks import check_in_range

__all__ = ["Progress", "Walker"]

Progress = Callable[[str, int, int], None]
"""``progress(what, done, total)``: called as the walker solves swings and samples frames."""


_STANCE_KNEE = StanceKnee()
_PUSH_OFF = PushOff()


class Walker:
    """Walks a :class:`HumanModel` through a plan of steps.

    Args:
        human: The pedestrian.
        gait: Period, double support and default step width; the step lengths come from the
            plan.
        rate_hz: Sampling rate of the output [Hz], in [50, 1000]; default 100.
        cache: Where swing solutions are kept; a new in-memory cache by default.
        ik_iterations: placo solver iterations per sample, in [1, 20].
        section_height_m: Height of the legs' cross-sections in the ground truth [m], in
            [0.01, 1]: the laser's, which :class:`robot.PowerBot` reads from its URDF (0.1 m,
            the seed's); ``biped`` cannot import ``robot``, so callers pass it.
        stance_knee: The stance knee's flexion (see the attribute); ``None``: straight.
        swing_quantum_m: The step lengths a swing OCP is solved for are rounded to this [m],
            in [1e-6, 0.01] (1 µm: equal steps reached by different sums share a cache entry;
            a walker that turns at will, whose swings start at any distance, takes 5 mm: the
            swing then starts up to half of it from its foot, and its OCPs repeat).
        push_off: The stance heel rise and the toe-off knee (see the attribute); ``None``:
            the plain ballistic swing, the stance foot flat until toe-off.

    Attributes:
        sway_fraction: How far the hip moves towards the stance foot, as a fraction of half
            the step width (≈ 2 cm at a 0.1 m width).
        knee_slack_m: How much lower than a straight stance leg the hip is held [m], so the
            stance knee is not locked at its limit.
        settle_time_s: Time to start from standing and to come to rest [s].
        push_off: The heel rise of terminal stance and the knee at toe-off
            (:class:`~biped.walk.targets.PushOff`; ``None``: the OCP's flat stance foot and
            its own toe-off knee).
        stance_knee: The stance knee's flexion through loading response and midstance
            (:class:`~biped.walk.targets.StanceKnee`; ``None``: the OCP's straight stance leg),
            as given when the walker was made (:attr:`targets` holds it).
        targets: Where the soles and the trunk go (:class:`~biped.walk.targets.BodyTargets`).
        timings: Wall times of the last :meth:`walk`: ``ik_s_per_frame`` (placo, after the
            first frame), ``ground_truth_s_per_frame`` (FK and sections), ``frames``.
    """

    sway_fraction = 0.4
    knee_slack_m = 0.002
    settle_time_s = 0.4

    def __init__(
        self,
        human: HumanModel,
        gait: GaitParameters,
        *,
        rate_hz: float = 100.0,
        cache: SwingCache | None = None,
        ik_iterations: int = 4,
        section_height_m: float = 0.1,
        stance_knee: StanceKnee | None = _STANCE_KNEE,
        push_off: PushOff | None = _PUSH_OFF,
        swing_quantum_m: float = 1e-6,
    ) -> None:
        check_in_range("rate_hz", rate_hz, 50.0, 1000.0, "Hz")
        check_in_range("swing_quantum_m", swing_quantum_m, 1e-6, 0.01, "m")
        self.swing_quantum_m = float(swing_quantum_m)
        check_in_range("ik_iterations", ik_iterations, 1, 20)
        self.human = human
        self.gait = gait
        self.rate_hz = float(rate_hz)
        self.cache = cache if cache is not None else SwingCache()
        self.ik_iterations = ik_iterations
        check_in_range("section_height_m", section_height_m, 0.01, 1.0, "m")
        self.section_height_m = float(section_height_m)
        self.timings: dict[str, float] = {}
        self.stance_knee = stance_knee
        self.push_off = push_off
        neutral = human.neutral_configuration()
        positions = human.frame_positions(
            neutral, ["trunk", "left_upperleg", "right_upperleg", "left_sole"]
        )
        hip_centre = (positions["left_upperleg"] + positions["right_upperleg"]) / 2
        self.segments = SegmentParameters.from_human(human)
        self.targets = BodyTargets(
            self.segments,
            positions["trunk"] - hip_centre,
            float(hip_centre[2]) - self.knee_slack_m,
            self.sway_fraction,
            self.knee_slack_m,
            self.stance_knee,
            gait.double_support_time_s,
        )

    # --- Plans --------------------------------------------------------------------------

    def straight_plan(self, steps: int) -> list[Step]:
        """``steps`` steps straight ahead: a half step to start, full steps, a half step last.

        Args:
            steps: Number of steps, in [2, 200].
        """
        if not (2 <= steps <= 200):
            raise ValueError(f"steps must be in [2, 200], got {steps!r}")
        length, width = self.gait.step_length_m, self.gait.step_width_m
        lengths = [length / 2] + [length] * (steps - 2) + [length / 2]
        return [Step(length_m=value, width_m=width) for value in lengths]

    # --- Walking ------------------------------------------------------------------------

    def walk(
        self,
        plan: Sequence[Step] | int = 10,
        *,
        on_landing: Callable[[int, float], Sequence[Step] | None] | None = None,
        progress: Progress | None = None,
    ) -> GaitTrajectory:
        """Walk a plan from standing to standing.

        Args:
            plan: The steps, or a number of steps for :meth:`straight_plan`.
            on_landing: Called as ``on_landing(step_index, time_s)`` at each heel strike; a
                returned list replaces the steps not yet taken (how a pedestrian changes its
                mind, only at landings); ``None`` keeps the plan.
            progress: Reports swings solved and samples computed.

        Raises:
            GaitInfeasible: If a step's swing has no solution.
        """
        steps = list(self.straight_plan(plan) if isinstance(plan, int) else plan)
        if not steps:
            raise ValueError("plan must have at least one step")
        swings, phases, end_time = self._timeline(steps, on_landing, progress)
        return self._sample(swings, phases, end_time, progress)

    def solve_swing(self, step_from_m: float, step_to_m: float) -> SwingSolution:
        """The swing OCP between two step lengths [m], solved or taken from the cache.

        With :attr:`push_off`'s toe-off knee the swing starts where the stance ended; where no
        such swing exists (an odd pair of steps: short and slow, or the first after a half
        step) it is the plain OCP's: the stance foot flat, the toe-off knee its own choice.
        """
        spec = self._swing_spec(step_from_m, step_to_m)
        try:
            return self.cache.solve(self.segments, spec)
        except GaitInfeasible:
            if spec.toe_off_knee_rad is None:
                raise
            plain = dataclasses.replace(
                spec, heel_rise_rad=0.0, toe_off_knee_rad=None, knee_max_rad=2.4,
                hip_travel_slack=0.0,
            )  # fmt: skip
            return self.cache.solve(self.segments, plain)

    def foot_placer(self, width_m: float) -> FootPlacer:
        """A new placement of the feet from standing ``width_m`` apart."""
        return FootPlacer(self.solve_swing, width_m)

    def phase_builder(self, initial: dict[str, Pose]) -> PhaseBuilder:
        """A new timeline from standing on the ``initial`` feet."""
        return PhaseBuilder(self.targets, self.gait, self.settle_time_s, initial)

    def whole_body(self) -> WholeBody:
        """A new IK solver for this walker's human."""
        return WholeBody(self.human, self.ik_iterations)

    def _swing_spec(self, step_from_m: float, step_to_m: float) -> SwingSpec:
        fraction = 1.0 - self.gait.double_support_fraction
        # Rounded to 1 µm, so that equal steps reached by different sums share a cache entry
        # (or to the coarser quantum asked).
        quantum = self.swing_quantum_m
        if quantum > 1e-6:
            step_from_m = round(step_from_m / quantum) * quantum
            step_to_m = round(step_to_m / quantum) * quantum
        step_from_m, step_to_m = round(step_from_m, 6), round(step_to_m, 6)
        extra: dict[str, Any] = (
            {}
            if self.push_off is None
            else self.push_off.spec_fields(step_from_m, step_to_m, self.gait.step_length_m)
        )
        return SwingSpec(
            step_from_m=max(0.0, step_from_m),
            step_to_m=max(0.0, step_to_m),
            swing_time_s=self.gait.swing_time_s,
            hip_travel_m=max(0.0, (step_from_m + step_to_m) / 2 * fraction),
            **extra,
        )

    def _timeline(
        self,
        steps: list[Step],
        on_landing: Callable[[int, float], Sequence[Step] | None] | None,
        progress: Progress | None,
    ) -> tuple[list[SwingPlan], list[Phase], float]:
        placer = self.foot_placer(steps[0].width_m)
        swings: list[SwingPlan] = []
        pending = list(steps)
        while pending:
            step = pending.pop(0)
            if progress is not None:
                progress("swing", placer.index, len(pending) + placer.index + 1)
            swings.append(placer.place(step))
            if on_landing is not None:
                index = placer.index
                t_land = (
                    self.settle_time_s
                    + index * self.gait.swing_time_s
                    + (index - 1) * self.gait.double_support_time_s
                )
                replacement = on_landing(index - 1, t_land)
                if replacement is not None:
                    pending = list(replacement)
        builder = self.phase_builder(placer.initial)
        phases = [phase for swing in swings for phase in builder.add(swing)]
        phases.append(builder.finish())
        return swings, phases, phases[-1].end_s

    # --- Sampling and IK ------------------------------------------------------------------

    def _sample(
        self,
        swings: list[SwingPlan],
        phases: list[Phase],
        end_time: float,
        progress: Progress | None,
    ) -> GaitTrajectory:
        human = self.human
        times = np.arange(0.0, end_time + 0.5 / self.rate_hz, 1.0 / self.rate_hz)
        body = self.whole_body()
        q_rows = []
        phase_index = 0
        ik_seconds = 0.0
        for k, time in enumerate(times):
            while phase_index < len(phases) - 1 and time >= phases[phase_index].end_s:
                phase_index += 1
            started = _time.perf_counter()
            q_rows.append(body.solve(*phases[phase_index].targets(float(time))))
            if k:
                ik_seconds += _time.perf_counter() - started
            if progress is not None and (k % 50 == 0 or k == len(times) - 1):
                progress("frame", k + 1, len(times))
        q = np.array(q_rows)
        events = sorted((e for s in swings for e in s.events), key=lambda e: e.time_s)
        started = _time.perf_counter()
        trajectory = ground_truth(human, times, q, events, self.gait, self.section_height_m)
        self.timings = {
            "ik_s_per_frame": ik_seconds / max(len(times) - 1, 1),
            "ground_truth_s_per_frame": (_time.perf_counter() - started) / len(times),
            "frames": float(len(times)),
        }
        return trajectory
