"""The whole body: placo's inverse kinematics for the walk's three targets."""

from __future__ import annotations

import re

import numpy as np
import placo

from biped.model import HumanModel

__all__ = ["WholeBody"]


class WholeBody:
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
