"""The walk's timeline: double and single supports, one after another, with their targets."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from biped.gait import SIDES, GaitEvent, GaitParameters, other
from biped.swing import SwingSolution
from biped.swing.problem import stance_heel_rise
from biped.walk.frames import Pose, rot_z, smoothstep, transform
from biped.walk.placement import SwingPlan
from biped.walk.targets import BodyTargets

__all__ = ["Phase", "PhaseBuilder", "Roll", "mid_swing_time"]


@dataclass(frozen=True)
class Roll:
    """A foot pitching about its heel or toe through a double support.

    Attributes:
        pivot: ``"heel"`` or ``"toe"``, the point that stays on the floor.
        pitch_from: Its pitch at the start [rad] (+: toe down).
        pitch_to: At the end [rad].
        rate_from: Its pitch rate at the start [rad/s]: where a heel rise leaves it.
        rate_to: At the end [rad/s]: the swing's foot at toe-off.
    """

    pivot: str
    pitch_from: float
    pitch_to: float
    rate_from: float = 0.0
    rate_to: float = 0.0

    def pitch(self, s: float, duration_s: float) -> float:
        """The pitch a fraction ``s`` through a double support of ``duration_s`` [rad].

        A cubic Hermite between the ends' pitches and rates (a smoothstep when both rates
        are zero).
        """
        s = min(max(s, 0.0), 1.0)
        h00, h01 = 2 * s**3 - 3 * s**2 + 1, -2 * s**3 + 3 * s**2
        h10, h11 = s**3 - 2 * s**2 + s, s**3 - s**2
        return (
            h00 * self.pitch_from
            + h01 * self.pitch_to
            + duration_s * (h10 * self.rate_from + h11 * self.rate_to)
        )


@dataclass
class Phase:
    """A piece of the timeline with a function giving the three targets at a time in it."""

    start_s: float
    end_s: float
    targets: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]  # left, right, trunk


class PhaseBuilder:
    """The timeline of targets, extended one swing at a time.

    Each swing adds the double support before it (the settle from standing before the first)
    and its single support; :meth:`finish` adds the settle to rest in double support.
    """

    def __init__(
        self,
        targets: BodyTargets,
        gait: GaitParameters,
        settle_time_s: float,
        initial: dict[str, Pose],
    ) -> None:
        self.targets = targets
        self.gait = gait
        self.settle_time_s = settle_time_s
        self.feet = dict(initial)
        centre = (self.feet["left"].xy + self.feet["right"].xy) / 2
        self.hip_state = (np.array([centre[0], centre[1], targets.standing_hip_z]), np.zeros(3))
        self.yaw = 0.0
        self.t = 0.0
        self.previous: SwingPlan | None = None
        self.previous_pitch: float | None = None  # the leading foot's pitch at its heel strike

    def _standing(
        self,
        hip_to: tuple[np.ndarray, np.ndarray],
        duration: float,
        yaw1: float,
        rolls: dict[str, Roll],
        leading: str | None = None,
    ) -> Phase:
        """Double support from now for ``duration``: the hip on a cubic Hermite, feet rolling.

        With ``leading`` (the foot that has just landed) the hip is held no higher than that
        leg reaches with the stance knee's loading-response flexion
        (:meth:`~biped.walk.targets.BodyTargets.hip_over_leading`).
        """
        body, feet, t0, yaw0 = self.targets, dict(self.feet), self.t, self.yaw
        hip_from = self.hip_state
        spline = CubicHermiteSpline(
            [0.0, duration],
            np.vstack([hip_from[0], hip_to[0]]),
            np.vstack([hip_from[1], hip_to[1]]),
        )

        def targets(time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            s = (time - t0) / duration
            result = []
            for name in SIDES:
                if name in rolls:
                    roll = rolls[name]
                    result.append(body.foot_rolled(feet[name], roll.pitch(s, duration), roll.pivot))
                else:
                    pose = feet[name]
                    result.append(
                        transform(rot_z(pose.yaw), np.array([pose.xy[0], pose.xy[1], 0.0]))
                    )
            yaw = yaw0 + (yaw1 - yaw0) * smoothstep(s)
            hip = spline(time - t0)
            if leading is not None:
                sole = result[SIDES.index(leading)]
                percent = 100.0 * (time - t0) / self.gait.period_s
                hip = body.hip_over_leading(hip, sole, yaw, percent)
            return result[0], result[1], body.trunk(hip, yaw)

        return Phase(t0, t0 + duration, targets)

    def add(self, swing: SwingPlan) -> list[Phase]:
        """The double support before ``swing`` and its single support; records its events."""
        targets, gait = self.targets, self.gait
        solution = swing.solution
        start_hip = targets.hip_in_swing(swing, 0.0)
        toe_off_pitch = float(solution.q[0].sum() + solution.spec.toe_off_plantarflexion_rad)
        toe_off_rate = float(solution.v[0].sum())  # the plantarflexion starts at rest
        duration = self.settle_time_s if self.previous is None else gait.double_support_time_s
        # The trailing foot carries on rolling over its toe from where its heel rise left it.
        rolls = {swing.side: Roll("toe", 0.0, toe_off_pitch, 0.0, toe_off_rate)}
        leading = None
        if self.previous is not None and self.previous_pitch is not None:
            rise, rate, _ = stance_heel_rise(
                self.previous.solution.spec.swing_time_s, self.previous.solution.spec
            )
            if self.previous.side == other(swing.side):
                rolls[swing.side] = Roll(
                    "toe", float(rise), toe_off_pitch, float(rate), toe_off_rate
                )
            rolls[self.previous.side] = Roll("heel", self.previous_pitch, 0.0)
            leading = self.previous.side
        standing = self._standing(start_hip, duration, swing.heading, rolls, leading)
        self.t += duration
        swing.events.append(GaitEvent(self.t, swing.side, "toe_off"))
        single = Phase(
            self.t, self.t + solution.spec.swing_time_s, targets.single_support(swing, self.t)
        )
        swing.events.append(GaitEvent(self.t + mid_swing_time(solution), swing.side, "mid_swing"))
        self.t += solution.spec.swing_time_s
        swing.events.append(GaitEvent(self.t, swing.side, "heel_strike"))
        self.feet[swing.side] = swing.target_pose
        self.hip_state = targets.hip_in_swing(swing, solution.spec.swing_time_s)
        self.previous_pitch = float(solution.q[-1].sum())
        self.yaw = swing.heading
        self.previous = swing
        return [standing, single]

    def finish(self) -> Phase:
        """Come to rest in double support after the last swing (or stand, if none)."""
        centre = (self.feet["left"].xy + self.feet["right"].xy) / 2
        rest = (np.array([centre[0], centre[1], self.targets.standing_hip_z]), np.zeros(3))
        rolls: dict[str, Roll] = {}
        if self.previous is not None:
            spec = self.previous.solution.spec
            rolls[self.previous.side] = Roll("heel", float(self.previous.solution.q[-1].sum()), 0.0)
            rise = float(stance_heel_rise(spec.swing_time_s, spec)[0])
            rolls[other(self.previous.side)] = Roll("toe", rise, 0.0)
        phase = self._standing(rest, self.settle_time_s, self.yaw, rolls)
        self.t += self.settle_time_s
        self.hip_state = rest
        return phase


def mid_swing_time(solution: SwingSolution) -> float:
    """When the swing ankle passes the stance ankle (local x crosses 0) [s from toe-off]."""
    x = solution.frame_paths()["swing_ankle"][:, 0]
    crossing = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    if len(crossing) == 0:
        return float(solution.time_s[int(np.argmin(np.abs(x)))])
    k = int(crossing[0])
    fraction = -x[k] / (x[k + 1] - x[k])
    return float(solution.time_s[k] + fraction * (solution.time_s[k + 1] - solution.time_s[k]))
