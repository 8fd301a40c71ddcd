"""The walk's targets: where the soles and the trunk are at each time, from the swing OCPs.

The swing OCP's stance leg is straight (an inverted pendulum about the ankle); a walker's stance
knee is not. :class:`StanceKnee` gives the stance knee a flexion over the cycle — a
loading-response flexion after heel strike (15-20°, peaking at ~12 % of the cycle, the knee
absorbing the body's weight), extending to near straight by midstance (~40 %) — and
:class:`BodyTargets` lowers the hip by what that flexion shortens the hip-ankle distance, at
the OCP's stance-leg lean, so placo's IK bends the knee by it. Values from Perry & Burnfield,
Gait Analysis (2010), ch. 4 and 7: knee at initial contact ~5°, loading-response peak 15-20°,
midstance ~5°, flexing again to ~10° at the other foot's heel strike. :class:`PushOff` sets
what the swing OCP does with the stance foot (its heel rising over the toe in terminal
stance) and where its swing starts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from biped.swing.model import SegmentParameters
from biped.swing.problem import plantarflexion_rad, stance_ankle_motion, stance_heel_rise
from biped.walk.frames import Pose, heading_vector, rot_y, rot_z, smoothstep, transform
from biped.walk.placement import SwingPlan
from common.checks import check_in_range

__all__ = ["BodyTargets", "PushOff", "StanceKnee"]


@dataclass(frozen=True)
class StanceKnee:
    """The stance knee's flexion from heel strike to the other foot's [deg, % of the cycle].

    Attributes:
        heel_strike_deg: At heel strike, in [0, 30].
        loading_deg: The loading-response peak, in [0, 40].
        loading_percent: Where it peaks [% of the cycle], in (0, 30).
        midstance_deg: After midstance, in [0, 30].
        midstance_percent: Where the knee reaches that [% of the cycle], in
            (loading_percent, 49].
        terminal_deg: At the other foot's heel strike (50 %), the knee flexing again
            into pre-swing, in [0, 30] (Schwartz et al. 2008: 11.6° at 50 %).
    """

    heel_strike_deg: float = 5.0
    loading_deg: float = 18.0
    loading_percent: float = 12.0
    midstance_deg: float = 5.0
    midstance_percent: float = 40.0
    terminal_deg: float = 10.0

    def __post_init__(self) -> None:
        check_in_range("heel_strike_deg", self.heel_strike_deg, 0.0, 30.0, "deg")
        check_in_range("loading_deg", self.loading_deg, 0.0, 40.0, "deg")
        check_in_range("loading_percent", self.loading_percent, 0.0, 30.0, "%", open_low=True)
        check_in_range("midstance_deg", self.midstance_deg, 0.0, 30.0, "deg")
        check_in_range(
            "midstance_percent", self.midstance_percent, self.loading_percent, 49.0, "%",
            open_low=True,
        )  # fmt: skip
        check_in_range("terminal_deg", self.terminal_deg, 0.0, 30.0, "deg")

    def flexion_rad(self, percent: float) -> float:
        """The stance knee's flexion at a point of the cycle (smooth between the landmarks)."""
        if percent <= self.loading_percent:
            s = smoothstep(percent / self.loading_percent)
            degrees = self.heel_strike_deg + (self.loading_deg - self.heel_strike_deg) * s
        elif percent <= self.midstance_percent:
            span = self.midstance_percent - self.loading_percent
            s = smoothstep((percent - self.loading_percent) / span)
            degrees = self.loading_deg + (self.midstance_deg - self.loading_deg) * s
        else:
            s = smoothstep((percent - self.midstance_percent) / (50.0 - self.midstance_percent))
            degrees = self.midstance_deg + (self.terminal_deg - self.midstance_deg) * s
        return math.radians(degrees)


@dataclass(frozen=True)
class PushOff:
    """How the stance leg hands the swing over: heel rise, the knee at toe-off, the swing knee.

    The swing OCP alone leaves the stance foot flat and chooses the toe-off knee itself: it
    chose 65° (people: ~40° after the pre-swing flexion of double support, Perry & Burnfield
    2010) with the thigh already ahead of the hip, because the hip, pivoting about a flat
    ankle, was 0.26 m behind the stance ankle at toe-off (people: ~0.13-0.17 m). The
    forefoot rocker moves it: the stance heel rises in terminal stance (19° of foot pitch at
    the other foot's heel strike: the shank ~24° back and the ankle ~5° dorsiflexed at 50 %
    of the cycle, Schwartz et al. 2008), so the hip is further ahead at heel strike and at
    the next toe-off. The heel rise is for a full step; a shorter step scales it by its
    length over the gait's; a swing from less than 45 % of a step behind
    (the first from standing) is the plain OCP: the stance foot flat, its own toe-off knee.

    Attributes:
        heel_rise_deg: Stance foot pitch at heel strike of a full step [deg], in [0, 34].
        heel_rise_from: Fraction of single support where the heel starts to rise, in
            [0.1, 0.9] (terminal stance begins at 31 % of the cycle, Perry & Burnfield).
        toe_off_knee_deg: The knee at toe-off [deg], in [0, 68]: the swing OCP's soft target
            (the swing starts where the stance ends; a short step behind needs more).
        knee_max_deg: The swing knee's largest flexion [deg], in [30, 137]: minimising
            torque, the OCP would fold the knee to 120° to shorten the pendulum (people:
            60-65° at ~72 % of the cycle).
        hip_travel_slack: How much less than speed × swing time the hip may advance in
            single support, in [0, 0.3]; double support makes up the rest (the hip is
            fastest in double support).
    """

    heel_rise_deg: float = 19.0
    heel_rise_from: float = 0.5
    toe_off_knee_deg: float = 40.0
    knee_max_deg: float = 65.0
    hip_travel_slack: float = 0.2

    def __post_init__(self) -> None:
        check_in_range("heel_rise_deg", self.heel_rise_deg, 0.0, 34.0, "deg")
        check_in_range("heel_rise_from", self.heel_rise_from, 0.1, 0.9)
        check_in_range("toe_off_knee_deg", self.toe_off_knee_deg, 0.0, 68.0, "deg")
        check_in_range("knee_max_deg", self.knee_max_deg, 30.0, 137.0, "deg")
        check_in_range("hip_travel_slack", self.hip_travel_slack, 0.0, 0.3)

    def spec_fields(
        self, step_from_m: float, step_to_m: float, step_length_m: float
    ) -> dict[str, float | None]:
        """The :class:`~biped.swing.SwingSpec` fields for a swing between two step lengths."""
        from_fraction = min(max(step_from_m / step_length_m, 0.0), 1.0)
        to_fraction = min(max(step_to_m / step_length_m, 0.0), 1.0)
        if from_fraction < 0.45:
            return {}
        return {
            "heel_rise_rad": math.radians(self.heel_rise_deg) * to_fraction,
            "heel_rise_from": self.heel_rise_from,
            "toe_off_knee_rad": math.radians(self.toe_off_knee_deg),
            "knee_max_rad": math.radians(self.knee_max_deg),
            "hip_travel_slack": self.hip_travel_slack,
        }


class BodyTargets:
    """The sole and trunk transforms a walk asks placo for, from its swings' solutions.

    Args:
        segments: The legs' lengths and the foot's geometry.
        trunk_above_hip: The trunk frame's offset from the hip centre when standing [m].
        standing_hip_z: The hip centre's height when standing [m].
        sway_fraction: How far the hip moves towards the stance foot, as a fraction of half
            the step width.
        knee_slack_m: How much lower than a straight stance leg the hip is held [m].
        stance_knee: The stance knee's flexion (``None``: straight, the OCP's stance leg).
        double_support_s: One double support's duration [s]: a swing's single support
            starts this long after its stance leg's heel strike.
    """

    def __init__(
        self,
        segments: SegmentParameters,
        trunk_above_hip: np.ndarray,
        standing_hip_z: float,
        sway_fraction: float,
        knee_slack_m: float,
        stance_knee: StanceKnee | None = None,
        double_support_s: float = 0.0,
    ) -> None:
        self.segments = segments
        self.trunk_above_hip = trunk_above_hip
        self.standing_hip_z = standing_hip_z
        self.sway_fraction = sway_fraction
        self.knee_slack_m = knee_slack_m
        self.stance_knee = stance_knee
        self.double_support_s = double_support_s

    def hip_over_leading(
        self, hip: np.ndarray, sole: np.ndarray, yaw: float, percent: float
    ) -> np.ndarray:
        """In double support, the hip lowered onto the leading leg's flexed knee.

        ``hip`` is the double support's interpolated hip centre, ``sole`` the leading sole's
        transform, ``percent`` the time since that foot's heel strike [% of the cycle]: the
        hip's height becomes what the leading leg reaches with the stance knee's flexion
        there, at its forward distance from the leading ankle. (The interpolated hip dips in
        the middle of double support, between the end of one inverted-pendulum arc going down
        and the start of the next going up, and bent the leading knee 27° at 4 % of the cycle.)
        """
        if self.stance_knee is None:
            return hip
        segments = self.segments
        ankle = sole[:3, 3] + sole[:3, :3] @ np.array([0.0, 0.0, segments.ankle_height_m])
        forward = heading_vector(yaw)
        ahead = float((hip[:2] - ankle[:2]) @ forward)
        reach = self._reach(self.stance_knee.flexion_rad(percent))
        z = float(ankle[2]) + math.sqrt(max(reach**2 - ahead**2, 0.0)) - self.knee_slack_m
        return np.array([hip[0], hip[1], z])

    def _reach(self, knee_rad: float) -> float:
        """Hip joint to ankle joint with the knee flexed by ``knee_rad`` [m]."""
        thigh, shank = self.segments.thigh_length_m, self.segments.shank_length_m
        return math.sqrt(thigh**2 + shank**2 + 2.0 * thigh * shank * math.cos(knee_rad))

    def _hip_height(self, swing: SwingPlan, t_local: float, lean: float) -> float:
        """The hip's height over the (rising) stance ankle at a lean, the knee flexed [m]."""
        segments = self.segments
        leg = segments.leg_length_m
        rise = float(stance_ankle_motion(t_local, swing.solution.spec, segments)[0][1])
        if self.stance_knee is None:
            return segments.ankle_height_m + rise + leg * math.cos(lean) - self.knee_slack_m
        period = 2.0 * (swing.solution.spec.swing_time_s + self.double_support_s)
        percent = 100.0 * (self.double_support_s + t_local) / period
        reach = self._reach(self.stance_knee.flexion_rad(percent))
        x = leg * math.sin(lean)
        return segments.ankle_height_m + rise + math.sqrt(reach**2 - x**2) - self.knee_slack_m

    def hip_in_swing(self, swing: SwingPlan, t_local: float) -> tuple[np.ndarray, np.ndarray]:
        """Hip centre position and velocity in the world during a swing's single support."""
        segments = self.segments
        q, v = swing.state(t_local)
        leg = segments.leg_length_m
        rise, rise_velocity, _ = stance_ankle_motion(t_local, swing.solution.spec, segments)
        x_local = float(rise[0]) + leg * math.sin(q[0])
        z = self._hip_height(swing, t_local, float(q[0]))
        vx_local = float(rise_velocity[0]) + leg * math.cos(q[0]) * v[0]
        if self.stance_knee is None:
            vz = float(rise_velocity[1]) - leg * math.sin(q[0]) * v[0]
        else:  # a central difference inside the swing
            h, end = 1e-4, swing.solution.spec.swing_time_s
            a, b = max(t_local - h, 0.0), min(t_local + h, end)
            za = self._hip_height(swing, a, float(swing.state(a)[0][0]))
            zb = self._hip_height(swing, b, float(swing.state(b)[0][0]))
            vz = (zb - za) / (b - a)
        forward = heading_vector(swing.heading)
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

    def swing_sole(self, swing: SwingPlan, t_local: float) -> np.ndarray:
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
        ankle = ankle + stance_ankle_motion(t_local, solution.spec, segments)[0]
        sole = ankle + segments.ankle_height_m * np.array([-math.sin(pitch), -math.cos(pitch)])
        forward = heading_vector(swing.heading)
        x_start = float(np.dot(swing.start_pose.xy - swing.stance_pose.xy, forward))
        x_end = float(np.dot(swing.target_pose.xy - swing.stance_pose.xy, forward))
        progress = 0.0 if abs(x_end - x_start) < 1e-9 else (sole[0] - x_start) / (x_end - x_start)
        progress = min(max(progress, 0.0), 1.0)
        left_normal = np.array([-forward[1], forward[0]])
        lateral_start = float(np.dot(swing.start_pose.xy - swing.stance_pose.xy, left_normal))
        lateral_end = float(np.dot(swing.target_pose.xy - swing.stance_pose.xy, left_normal))
        lateral = lateral_start + (lateral_end - lateral_start) * smoothstep(progress)
        xy = swing.stance_pose.xy + sole[0] * forward + lateral * left_normal
        yaw = swing.start_pose.yaw + (swing.target_pose.yaw - swing.start_pose.yaw) * progress
        return transform(rot_z(yaw) @ rot_y(pitch), np.array([xy[0], xy[1], sole[1]]))

    def trunk(self, hip: np.ndarray, yaw: float) -> np.ndarray:
        """The trunk frame's transform over a hip centre, upright, facing ``yaw``."""
        rotation = rot_z(yaw)
        return transform(rotation, hip + rotation @ self.trunk_above_hip)

    def foot_rolled(self, pose: Pose, pitch: float, pivot: str) -> np.ndarray:
        """A foot pitched about its heel or toe, that point staying where it is on the floor."""
        segments = self.segments
        rotation = rot_z(pose.yaw) @ rot_y(pitch)
        offset = np.array([-segments.heel_m if pivot == "heel" else segments.toe_m, 0.0, 0.0])
        flat = transform(rot_z(pose.yaw), np.array([pose.xy[0], pose.xy[1], 0.0]))
        point = flat[:3, :3] @ offset + flat[:3, 3]
        return transform(rotation, point - rotation @ offset)

    def single_support(
        self, swing: SwingPlan, t0: float
    ) -> Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """The three targets (left sole, right sole, trunk) through a swing starting at t0.

        The stance foot is flat until its heel rises in terminal stance, rolling over its toe
        (:func:`~biped.swing.problem.stance_heel_rise`).
        """
        stance = swing.stance_pose

        def targets(time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            t_local = min(max(time - t0, 0.0), swing.solution.spec.swing_time_s)
            heel_rise = float(stance_heel_rise(t_local, swing.solution.spec)[0])
            stance_transform = self.foot_rolled(stance, heel_rise, "toe")
            swinging = self.swing_sole(swing, t_local)
            hip, _ = self.hip_in_swing(swing, t_local)
            trunk = self.trunk(hip, swing.heading)
            if swing.side == "right":
                return stance_transform, swinging, trunk
            return swinging, stance_transform, trunk

        return targets
