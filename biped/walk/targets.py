"""The walk's targets: where the soles and the trunk are at each time, from the swing OCPs."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from biped.swing.model import SegmentParameters
from biped.swing.problem import plantarflexion_rad
from biped.walk.frames import Pose, heading_vector, rot_y, rot_z, smoothstep, transform
from biped.walk.placement import SwingPlan

__all__ = ["BodyTargets"]


class BodyTargets:
    """The sole and trunk transforms a walk asks placo for, from its swings' solutions.

    Args:
        segments: The legs' lengths and the foot's geometry.
        trunk_above_hip: The trunk frame's offset from the hip centre when standing [m].
        standing_hip_z: The hip centre's height when standing [m].
        sway_fraction: How far the hip moves towards the stance foot, as a fraction of half
            the step width.
        knee_slack_m: How much lower than a straight stance leg the hip is held [m].
    """

    def __init__(
        self,
        segments: SegmentParameters,
        trunk_above_hip: np.ndarray,
        standing_hip_z: float,
        sway_fraction: float,
        knee_slack_m: float,
    ) -> None:
        self.segments = segments
        self.trunk_above_hip = trunk_above_hip
        self.standing_hip_z = standing_hip_z
        self.sway_fraction = sway_fraction
        self.knee_slack_m = knee_slack_m

    def hip_in_swing(self, swing: SwingPlan, t_local: float) -> tuple[np.ndarray, np.ndarray]:
        """Hip centre position and velocity in the world during a swing's single support."""
        segments = self.segments
        q, v = swing.state(t_local)
        leg = segments.leg_length_m
        x_local = leg * math.sin(q[0])
        z = segments.ankle_height_m + leg * math.cos(q[0]) - self.knee_slack_m
        vx_local = leg * math.cos(q[0]) * v[0]
        vz = -leg * math.sin(q[0]) * v[0]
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
        """The three targets (left sole, right sole, trunk) through a swing starting at t0."""
        stance = swing.stance_pose
        stance_transform = transform(rot_z(stance.yaw), np.array([stance.xy[0], stance.xy[1], 0.0]))

        def targets(time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            t_local = min(max(time - t0, 0.0), swing.solution.spec.swing_time_s)
            swinging = self.swing_sole(swing, t_local)
            hip, _ = self.hip_in_swing(swing, t_local)
            trunk = self.trunk(hip, swing.heading)
            if swing.side == "right":
                return stance_transform, swinging, trunk
            return swinging, stance_transform, trunk

        return targets
