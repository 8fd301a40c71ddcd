"""Foot placement: a plan of steps, and where each swing starts and lands."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from biped.gait import GaitEvent, other
from biped.swing import SwingSolution
from biped.walk.frames import Pose, heading_vector
from common.checks import check_in_range

__all__ = ["FootPlacer", "Step", "SwingPlan"]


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
class SwingPlan:
    """One swing: which foot, from where to where, its OCP solution and its gait events."""

    side: str
    stance_pose: Pose
    start_pose: Pose
    target_pose: Pose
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


class FootPlacer:
    """Places the feet step by step: the swing plans of a walk, one at a time.

    Args:
        solve: The swing between two step lengths, ``solve(step_from_m, step_to_m)``
            (:meth:`~biped.walk.walker.Walker.solve_swing`: solved or from the cache).
        width_m: The feet's lateral distance when standing at the start [m].
    """

    def __init__(self, solve: Callable[[float, float], SwingSolution], width_m: float) -> None:
        self.solve = solve
        half = width_m / 2
        self.feet = {
            "left": Pose(np.array([0.0, half]), 0.0),
            "right": Pose(np.array([0.0, -half]), 0.0),
        }
        self.initial = {name: Pose(pose.xy.copy(), pose.yaw) for name, pose in self.feet.items()}
        self.heading = 0.0
        self.index = 0

    @property
    def next_side(self) -> str:
        """The foot that swings at the next step: the right first, as the seed's Stage 1."""
        return "right" if self.index % 2 == 0 else "left"

    def place(self, step: Step) -> SwingPlan:
        """The next swing, to ``step``'s placement; its OCP is solved or taken from the cache.

        Raises:
            GaitInfeasible: If the swing has no solution; the placement is then as it was.
        """
        side = self.next_side
        stance = self.feet[other(side)]
        heading = self.heading + step.heading_change_rad  # kept once the swing is solved
        forward = heading_vector(heading)
        left_normal = np.array([-forward[1], forward[0]])
        lateral = -step.width_m if side == "right" else step.width_m
        target_xy = (
            stance.xy + step.length_m * forward + (lateral + step.lateral_shift_m) * left_normal
        )
        target = Pose(target_xy, heading)
        start = self.feet[side]
        step_from = float(np.dot(stance.xy - start.xy, forward))
        solution = self.solve(step_from, step.length_m)
        self.heading = heading
        swing = SwingPlan(
            side,
            Pose(stance.xy.copy(), stance.yaw),
            start,
            target,
            self.heading,
            solution,
            width_m=step.width_m,
        )
        self.feet[side] = target
        self.index += 1
        return swing
