"""From a plan of steps to a whole-body walk: the swing OCP's paths, then placo's IK.

A :class:`Walker` turns a plan (a list of :class:`Step`) into a
:class:`~biped.trajectory.GaitTrajectory` for a :class:`~biped.model.HumanModel`:

1. **Foot placement.** The feet start side by side, standing. Each step moves the swinging
   foot (the right first, as the seed's Stage 1) to ``length`` ahead of the stance foot along
   the new heading and ``width`` beside it, the walking line shifted by ``lateral_shift`` —
   pedestrians avoid by foot placement. After the last step the walker comes to rest in
   double support, one foot ahead of the other (a stop, without a closing step).
2. **Sagittal paths.** Each swing is the ballistic OCP of :mod:`biped.ballistic` between the
   previous and the new placement (cached by parameters): it fixes the swing foot's path and
   pitch and the hip's path over the stance foot. Double support joins swings: the hip follows
   a cubic Hermite between the states at the two ends, the leading foot rolls flat about its
   heel, the trailing foot rolls about its toe to its toe-off pitch. The hip sways towards the
   stance foot by :attr:`Walker.sway_fraction` of the half width.
3. **Whole body.** placo's ``KinematicsSolver`` tracks, at each sample, both sole frames as
   hard tasks (so the stance foot does not slide) and the trunk frame (position and upright
   orientation) as a soft task, with a small joint regularisation; q is warm-started from
   the previous sample.
4. **Ground truth.** Ankles and the cross-sections at the laser height by pinocchio FK on
   q(t), events (toe-off, mid-swing, heel strike) from the plan's timeline, stages from them.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import placo
from scipy.interpolate import CubicHermiteSpline

from biped.ballistic import (
    SegmentParameters,
    SwingCache,
    SwingSolution,
    SwingSpec,
    plantarflexion_rad,
)
from biped.gait import GaitEvent, GaitParameters, stage_labels
from biped.model import HumanModel
from biped.section import LegSectioner
from biped.trajectory import GaitTrajectory
from common.checks import check_in_range

__all__ = ["LiveWalk", "Step", "Walker", "configuration_to_world"]

Progress = Callable[[str, int, int], None]
"""``progress(what, done, total)``: called as the walker solves swings and samples frames."""


@dataclass(frozen=True)
class Step:
    """One step of a plan.

    Attributes:
        length_m: Heel of the stance foot to heel of the landing foot, along the new heading
            [m], in [0, 2.5].
        width_m: Lateral distance between the two feet's centre lines [m], in [0, 0.5].
        heading_change_rad: Turn of the walking direction at this step [rad], in [-0.8, 0.8].
        lateral_shift_m: Sideways shift of the walking line at this step, positive to the
            left [m], in [-0.5, 0.5].
    """

    length_m: float
    width_m: float = 0.1
    heading_change_rad: float = 0.0
    lateral_shift_m: float = 0.0

    def __post_init__(self) -> None:
        check_in_range("length_m", self.length_m, 0.0, 2.5, "m")
        check_in_range("width_m", self.width_m, 0.0, 0.5, "m")
        check_in_range("heading_change_rad", self.heading_change_rad, -0.8, 0.8, "rad")
        check_in_range("lateral_shift_m", self.lateral_shift_m, -0.5, 0.5, "m")


@dataclass
class _Pose:
    """A foot on the floor: sole position (x, y) [m] and yaw [rad]."""

    xy: np.ndarray
    yaw: float


def _rot_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_y(pitch: float) -> np.ndarray:
    c, s = math.cos(pitch), math.sin(pitch)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _transform(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = position
    return transform


def _smoothstep(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


@dataclass
class _Phase:
    """A piece of the timeline with a function giving the three targets at a time in it."""

    start_s: float
    end_s: float
    targets: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]  # left, right, trunk


@dataclass
class _SwingPlan:
    side: str
    stance_pose: _Pose
    start_pose: _Pose
    target_pose: _Pose
    heading: float
    solution: SwingSolution
    width_m: float = 0.1
    events: list[GaitEvent] = field(default_factory=list)
    spline: CubicHermiteSpline = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # q(t) through the nodes with their velocities; built once, sampled at every frame.
        s = self.solution
        self.spline = CubicHermiteSpline(s.time_s, s.q, s.v, axis=0)

    def state(self, t_local: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles and rates at a time in the swing (clamped to it), cubic Hermite."""
        t = min(max(t_local, 0.0), float(self.solution.time_s[-1]))
        return np.asarray(self.spline(t)), np.asarray(self.spline(t, 1))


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

    Attributes:
        sway_fraction: How far the hip moves towards the stance foot, as a fraction of half
            the step width (≈ 2 cm at a 0.1 m width).
        knee_slack_m: How much lower than a straight stance leg the hip is held [m], so the
            stance knee is not locked at its limit.
        settle_time_s: Time to start from standing and to come to rest [s].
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
    ) -> None:
        check_in_range("rate_hz", rate_hz, 50.0, 1000.0, "Hz")
        check_in_range("ik_iterations", ik_iterations, 1, 20)
        self.human = human
        self.gait = gait
        self.rate_hz = float(rate_hz)
        self.cache = cache if cache is not None else SwingCache()
        self.ik_iterations = ik_iterations
        check_in_range("section_height_m", section_height_m, 0.01, 1.0, "m")
        self.section_height_m = float(section_height_m)
        self.timings: dict[str, float] = {}
        neutral = human.neutral_configuration()
        positions = human.frame_positions(
            neutral, ["trunk", "left_upperleg", "right_upperleg", "left_sole"]
        )
        hip_centre = (positions["left_upperleg"] + positions["right_upperleg"]) / 2
        self._trunk_above_hip = positions["trunk"] - hip_centre
        self.segments = SegmentParameters.from_human(human)
        self._standing_hip_z = float(hip_centre[2]) - self.knee_slack_m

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

    def _swing_spec(self, step_from_m: float, step_to_m: float) -> SwingSpec:
        fraction = 1.0 - self.gait.double_support_fraction
        # Rounded to 1 µm, so that equal steps reached by different sums share a cache entry.
        step_from_m, step_to_m = round(step_from_m, 6), round(step_to_m, 6)
        return SwingSpec(
            step_from_m=max(0.0, step_from_m),
            step_to_m=max(0.0, step_to_m),
            swing_time_s=self.gait.swing_time_s,
            hip_travel_m=max(0.0, (step_from_m + step_to_m) / 2 * fraction),
        )

    def _timeline(
        self,
        steps: list[Step],
        on_landing: Callable[[int, float], Sequence[Step] | None] | None,
        progress: Progress | None,
    ) -> tuple[list[_SwingPlan], list[_Phase], float]:
        placer = _Placer(self, steps[0].width_m)
        swings: list[_SwingPlan] = []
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
        builder = _PhaseBuilder(self, placer.initial)
        phases = [phase for swing in swings for phase in builder.add(swing)]
        phases.append(builder.finish())
        return swings, phases, phases[-1].end_s

    # --- Targets --------------------------------------------------------------------------

    def _hip_in_swing(self, swing: _SwingPlan, t_local: float) -> tuple[np.ndarray, np.ndarray]:
        """Hip centre position and velocity in the world during a swing's single support."""
        segments = self.segments
        q, v = swing.state(t_local)
        leg = segments.leg_length_m
        x_local = leg * math.sin(q[0])
        z = segments.ankle_height_m + leg * math.cos(q[0]) - self.knee_slack_m
        vx_local = leg * math.cos(q[0]) * v[0]
        vz = -leg * math.sin(q[0]) * v[0]
        forward = _forward(swing.heading)
        left_normal = np.array([-forward[1], forward[0]])
        # The walking line lies to the right of a left stance foot, to the left of a right one;
        # the hip stays (1 - sway) of the step's half width from the stance foot towards it
        # (the nominal width: a sideways shift of the landing foot moves the hip only once
        # that foot bears the weight, and the target may still change at toe-off).
        towards_line = -1.0 if swing.side == "right" else 1.0
        offset = towards_line * (1.0 - self.sway_fraction) * swing.width_m / 2
        xy = swing.stance_pose.xy + x_local * forward + offset * left_normal
        velocity = np.concatenate([vx_local * forward, [vz]])
        return np.concatenate([xy, [z]]), velocity

    def _swing_sole(self, swing: _SwingPlan, t_local: float) -> np.ndarray:
        """The swinging sole's transform in the world during single support."""
        solution, segments = swing.solution, self.segments
        q, _ = swing.state(t_local)
        fraction = t_local / solution.spec.swing_time_s
        pitch = float(
            q.sum() + plantarflexion_rad(fraction, solution.spec.toe_off_plantarflexion_rad)
        )
        leg = segments.leg_length_m
        hip = np.array([leg * math.sin(q[0]), segments.ankle_height_m + leg * math.cos(q[0])])
        thigh_angle, shank_angle = q[0] + q[1], q.sum()
        ankle = hip + segments.thigh_length_m * np.array(
            [-math.sin(thigh_angle), -math.cos(thigh_angle)]
        )
        ankle = ankle + segments.shank_length_m * np.array(
            [-math.sin(shank_angle), -math.cos(shank_angle)]
        )
        sole = ankle + segments.ankle_height_m * np.array([-math.sin(pitch), -math.cos(pitch)])
        x_start = float(np.dot(swing.start_pose.xy - swing.stance_pose.xy, _forward(swing.heading)))
        x_end = float(np.dot(swing.target_pose.xy - swing.stance_pose.xy, _forward(swing.heading)))
        progress = 0.0 if abs(x_end - x_start) < 1e-9 else (sole[0] - x_start) / (x_end - x_start)
        progress = min(max(progress, 0.0), 1.0)
        forward = _forward(swing.heading)
        left_normal = np.array([-forward[1], forward[0]])
        lateral_start = float(np.dot(swing.start_pose.xy - swing.stance_pose.xy, left_normal))
        lateral_end = float(np.dot(swing.target_pose.xy - swing.stance_pose.xy, left_normal))
        lateral = lateral_start + (lateral_end - lateral_start) * _smoothstep(progress)
        xy = swing.stance_pose.xy + sole[0] * forward + lateral * left_normal
        yaw = swing.start_pose.yaw + (swing.target_pose.yaw - swing.start_pose.yaw) * progress
        return _transform(_rot_z(yaw) @ _rot_y(pitch), np.array([xy[0], xy[1], sole[1]]))

    def _trunk(self, hip: np.ndarray, yaw: float) -> np.ndarray:
        rotation = _rot_z(yaw)
        return _transform(rotation, hip + rotation @ self._trunk_above_hip)

    def _foot_rolled(self, pose: _Pose, pitch: float, pivot: str) -> np.ndarray:
        """A foot pitched about its heel or toe, that point staying where it is on the floor."""
        segments = self.segments
        rotation = _rot_z(pose.yaw) @ _rot_y(pitch)
        offset = np.array([-segments.heel_m if pivot == "heel" else segments.toe_m, 0.0, 0.0])
        flat = _transform(_rot_z(pose.yaw), np.array([pose.xy[0], pose.xy[1], 0.0]))
        point = flat[:3, :3] @ offset + flat[:3, 3]
        return _transform(rotation, point - rotation @ offset)

    def _single_support(
        self, swing: _SwingPlan, t0: float
    ) -> Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]:
        stance = swing.stance_pose
        stance_transform = _transform(
            _rot_z(stance.yaw), np.array([stance.xy[0], stance.xy[1], 0.0])
        )

        def targets(time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            t_local = min(max(time - t0, 0.0), swing.solution.spec.swing_time_s)
            swinging = self._swing_sole(swing, t_local)
            hip, _ = self._hip_in_swing(swing, t_local)
            trunk = self._trunk(hip, swing.heading)
            if swing.side == "right":
                return stance_transform, swinging, trunk
            return swinging, stance_transform, trunk

        return targets

    # --- Sampling and IK ------------------------------------------------------------------

    def _sample(
        self,
        swings: list[_SwingPlan],
        phases: list[_Phase],
        end_time: float,
        progress: Progress | None,
    ) -> GaitTrajectory:
        human = self.human
        times = np.arange(0.0, end_time + 0.5 / self.rate_hz, 1.0 / self.rate_hz)
        body = _WholeBody(human, self.ik_iterations)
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
        trajectory = _ground_truth(human, times, q, events, self.gait, self.section_height_m)
        self.timings = {
            "ik_s_per_frame": ik_seconds / max(len(times) - 1, 1),
            "ground_truth_s_per_frame": (_time.perf_counter() - started) / len(times),
            "frames": float(len(times)),
        }
        return trajectory


class _Placer:
    """Places the feet step by step: the swing plans of :meth:`Walker.walk`, one at a time."""

    def __init__(self, walker: Walker, width_m: float) -> None:
        self.walker = walker
        half = width_m / 2
        self.feet = {
            "left": _Pose(np.array([0.0, half]), 0.0),
            "right": _Pose(np.array([0.0, -half]), 0.0),
        }
        self.initial = {name: _Pose(pose.xy.copy(), pose.yaw) for name, pose in self.feet.items()}
        self.heading = 0.0
        self.index = 0

    @property
    def next_side(self) -> str:
        """The foot that swings at the next step: the right first, as the seed's Stage 1."""
        return "right" if self.index % 2 == 0 else "left"

    def place(self, step: Step) -> _SwingPlan:
        """The next swing, to ``step``'s placement; its OCP is solved or taken from the cache."""
        side = self.next_side
        other = "left" if side == "right" else "right"
        stance = self.feet[other]
        self.heading += step.heading_change_rad
        forward = _forward(self.heading)
        left_normal = np.array([-forward[1], forward[0]])
        lateral = -step.width_m if side == "right" else step.width_m
        target_xy = (
            stance.xy + step.length_m * forward + (lateral + step.lateral_shift_m) * left_normal
        )
        target = _Pose(target_xy, self.heading)
        start = self.feet[side]
        step_from = float(np.dot(stance.xy - start.xy, forward))
        spec = self.walker._swing_spec(step_from, step.length_m)
        solution = self.walker.cache.solve(self.walker.segments, spec)
        swing = _SwingPlan(
            side,
            _Pose(stance.xy.copy(), stance.yaw),
            start,
            target,
            self.heading,
            solution,
            width_m=step.width_m,
        )
        self.feet[side] = target
        self.index += 1
        return swing


class _PhaseBuilder:
    """The timeline of targets, extended one swing at a time.

    Each swing adds the double support before it (the settle from standing before the first)
    and its single support; :meth:`finish` adds the settle to rest in double support.
    """

    def __init__(self, walker: Walker, initial: dict[str, _Pose]) -> None:
        self.walker = walker
        self.feet = dict(initial)
        centre = (self.feet["left"].xy + self.feet["right"].xy) / 2
        self.hip_state = (np.array([centre[0], centre[1], walker._standing_hip_z]), np.zeros(3))
        self.yaw = 0.0
        self.t = 0.0
        self.previous: _SwingPlan | None = None
        self.previous_pitch: float | None = None  # the leading foot's pitch at its heel strike

    def _standing(
        self,
        hip_to: tuple[np.ndarray, np.ndarray],
        duration: float,
        yaw1: float,
        rolls: dict[str, tuple[str, float, float]],
    ) -> _Phase:
        """Double support from now for ``duration``: the hip on a cubic Hermite, feet rolling."""
        walker, feet, t0, yaw0 = self.walker, dict(self.feet), self.t, self.yaw
        hip_from = self.hip_state
        spline = CubicHermiteSpline(
            [0.0, duration],
            np.vstack([hip_from[0], hip_to[0]]),
            np.vstack([hip_from[1], hip_to[1]]),
        )

        def targets(time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            s = (time - t0) / duration
            result = []
            for name in ("left", "right"):
                if name in rolls:
                    pivot, pitch_from, pitch_to = rolls[name]
                    pitch = pitch_from + (pitch_to - pitch_from) * _smoothstep(s)
                    result.append(walker._foot_rolled(feet[name], pitch, pivot))
                else:
                    pose = feet[name]
                    result.append(
                        _transform(_rot_z(pose.yaw), np.array([pose.xy[0], pose.xy[1], 0.0]))
                    )
            yaw = yaw0 + (yaw1 - yaw0) * _smoothstep(s)
            return result[0], result[1], walker._trunk(spline(time - t0), yaw)

        return _Phase(t0, t0 + duration, targets)

    def add(self, swing: _SwingPlan) -> list[_Phase]:
        """The double support before ``swing`` and its single support; records its events."""
        walker, gait = self.walker, self.walker.gait
        solution = swing.solution
        start_hip = walker._hip_in_swing(swing, 0.0)
        toe_off_pitch = float(solution.q[0].sum() + solution.spec.toe_off_plantarflexion_rad)
        duration = walker.settle_time_s if self.previous is None else gait.double_support_time_s
        rolls = {swing.side: ("toe", 0.0, toe_off_pitch)}
        if self.previous is not None and self.previous_pitch is not None:
            rolls[self.previous.side] = ("heel", self.previous_pitch, 0.0)
        standing = self._standing(start_hip, duration, swing.heading, rolls)
        self.t += duration
        swing.events.append(GaitEvent(self.t, swing.side, "toe_off"))
        single = _Phase(
            self.t, self.t + solution.spec.swing_time_s, walker._single_support(swing, self.t)
        )
        swing.events.append(GaitEvent(self.t + _mid_swing_time(solution), swing.side, "mid_swing"))
        self.t += solution.spec.swing_time_s
        swing.events.append(GaitEvent(self.t, swing.side, "heel_strike"))
        self.feet[swing.side] = swing.target_pose
        self.hip_state = walker._hip_in_swing(swing, solution.spec.swing_time_s)
        self.previous_pitch = float(solution.q[-1].sum())
        self.yaw = swing.heading
        self.previous = swing
        return [standing, single]

    def finish(self) -> _Phase:
        """Come to rest in double support after the last swing (or stand, if none)."""
        walker = self.walker
        centre = (self.feet["left"].xy + self.feet["right"].xy) / 2
        rest = (np.array([centre[0], centre[1], walker._standing_hip_z]), np.zeros(3))
        rolls: dict[str, tuple[str, float, float]] = {}
        if self.previous is not None:
            rolls[self.previous.side] = ("heel", float(self.previous.solution.q[-1].sum()), 0.0)
        phase = self._standing(rest, walker.settle_time_s, self.yaw, rolls)
        self.t += walker.settle_time_s
        self.hip_state = rest
        return phase


class _WholeBody:
    """placo's IK for the three targets, warm-started from the previous solve."""

    def __init__(self, human: HumanModel, iterations: int) -> None:
        # placo needs the kinematics only: without the meshes the model loads 100x faster.
        kinematics = re.sub(
            r"<visual\b.*?</visual>|<collision\b.*?</collision>",
            "",
            human.urdf_string(),
            flags=re.S,
        )
        self.robot = placo.RobotWrapper("", 0, kinematics)
        solver = placo.KinematicsSolver(self.robot)
        solver.mask_fbase(False)
        solver.enable_joint_limits(True)
        self.left = solver.add_frame_task("left_sole", np.eye(4))
        self.left.configure("left_sole", "hard", 1.0, 1.0)
        self.right = solver.add_frame_task("right_sole", np.eye(4))
        self.right.configure("right_sole", "hard", 1.0, 1.0)
        self.trunk = solver.add_frame_task("trunk", np.eye(4))
        self.trunk.configure("trunk", "soft", 1.0, 1.0)
        solver.add_regularization_task(1e-6)
        self.solver = solver
        self.iterations = iterations
        self.robot.state.q = human.neutral_configuration()
        self.robot.update_kinematics()
        self.first = True

    def solve(self, left: np.ndarray, right: np.ndarray, trunk: np.ndarray) -> np.ndarray:
        """The configuration q that puts the soles and the trunk at these world transforms."""
        self.left.T_world_frame = left
        self.right.T_world_frame = right
        self.trunk.T_world_frame = trunk
        # The first solve starts from the neutral pose: let it converge.
        for _ in range(100 if self.first else self.iterations):
            self.solver.solve(True)
            self.robot.update_kinematics()
        self.first = False
        return np.array(self.robot.state.q)


def _forward(heading: float) -> np.ndarray:
    return np.array([math.cos(heading), math.sin(heading)])


def _mid_swing_time(solution: SwingSolution) -> float:
    """When the swing ankle passes the stance ankle (local x crosses 0) [s from toe-off]."""
    x = solution.frame_paths()["swing_ankle"][:, 0]
    crossing = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    if len(crossing) == 0:
        return float(solution.time_s[int(np.argmin(np.abs(x)))])
    k = int(crossing[0])
    fraction = -x[k] / (x[k + 1] - x[k])
    return float(solution.time_s[k] + fraction * (solution.time_s[k + 1] - solution.time_s[k]))


def _ground_truth(
    human: HumanModel,
    times: np.ndarray,
    q: np.ndarray,
    events: list[GaitEvent],
    gait: GaitParameters,
    section_height_m: float = 0.1,
) -> GaitTrajectory:
    model, data = human.model, human.model.createData()
    ankle_ids = {side: human.frame_id(f"{side}_foot_segment") for side in ("left", "right")}
    ankles = {side: np.zeros((len(times), 3)) for side in ankle_ids}
    sectioner = LegSectioner(human)
    centroids = {side: np.full((len(times), 2), np.nan) for side in ankle_ids}
    for k, row in enumerate(q):
        pin.framesForwardKinematics(model, data, row)
        for side, frame in ankle_ids.items():
            ankles[side][k] = data.oMf[frame].translation
        for side, section in sectioner.sections(row, section_height_m).items():
            centroids[side][k] = section.centroid
    velocities = {side: np.gradient(path, times, axis=0) for side, path in ankles.items()}
    stage, seed_stage = stage_labels(times, events)
    return GaitTrajectory(
        time_s=times,
        q=q,
        ankle_m=ankles,
        ankle_velocity_mps=velocities,
        section_centroid_m=centroids,
        section_height_m=section_height_m,
        stage=stage,
        seed_stage=seed_stage,
        events=tuple(events),
        gait=gait,
        height_m=human.height_m,
        mass_kg=human.mass_kg,
    )


def configuration_to_world(q: np.ndarray, xy: np.ndarray, yaw_rad: float) -> np.ndarray:
    """A configuration moved rigidly in the plane: the walker's frame placed at (xy, yaw).

    The free-flyer's position (q[0:3]) is rotated by yaw about z and shifted by xy; its
    quaternion (q[3:7], x y z w as pinocchio stores it) is pre-multiplied by the yaw's. The
    joint angles are unchanged.

    Args:
        q: Configuration of the human, shape ``(nq,)``, in the walker's frame.
        xy: Where the walker's origin is in the world [m], shape ``(2,)``.
        yaw_rad: The walker's x axis direction in the world [rad].
    """
    out = np.array(q, dtype=float)
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    out[0] = c * q[0] - s * q[1] + xy[0]
    out[1] = s * q[0] + c * q[1] + xy[1]
    hz, hw = math.sin(yaw_rad / 2), math.cos(yaw_rad / 2)
    x, y, z, w = q[3], q[4], q[5], q[6]
    out[3] = hw * x - hz * y
    out[4] = hw * y + hz * x
    out[5] = hw * z + hz * w
    out[6] = hw * w - hz * z
    return out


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
        self._placer = _Placer(walker, first.width_m)
        self._builder = _PhaseBuilder(walker, self._placer.initial)
        self._body = _WholeBody(walker.human, walker.ik_iterations)
        self._phases: list[_Phase] = []
        self._phase_index = 0
        self.swings: list[_SwingPlan] = []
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

    def to_world(self, xy: np.ndarray) -> np.ndarray:
        """A point of the walker's frame in the world [m]."""
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        return self.origin_xy + np.array([c * xy[0] - s * xy[1], s * xy[0] + c * xy[1]])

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
        forward = _forward(swing.heading)
        # In place: the placer's and the phase builder's feet are this same pose.
        swing.target_pose.xy += lateral_shift_m * np.array([-forward[1], forward[0]])
        self.steps[-1] = step
        self._steered = True

    def plan(self, step: Step | None, *, time_s: float) -> None:
        """Decide at ``time_s`` the next step (``None``: stop, come to rest and stand).

        The step starts at the last planned landing, however late after it the decision is
        taken (a closed loop decides at its first sample past the landing).

        Raises:
            ValueError: If the last planned foot has not landed yet (a plan changes only at
                landings), or the walk has stopped.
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
            self._append(step)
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
