"""Rigid transforms in the plane: poses (x, y, yaw), rotations, points between frames.

A pose ``(x, y, yaw)`` places a child frame in its parent: the child's origin at (x, y), its x
axis turned by yaw anticlockwise. Every planar transform of the lab goes through here, so that
one rounding holds everywhere (the rotation is applied first, the translation added after).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["Pose", "compose", "invert", "point_to_world", "rotation", "to_frame", "to_world"]

Pose = tuple[float, float, float]
"""(x [m], y [m], yaw [rad]) of a child frame in its parent."""


def rotation(yaw_rad: float) -> np.ndarray:
    """The 2 × 2 rotation by ``yaw_rad`` anticlockwise."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, -s], [s, c]])


def to_world(pose: Pose, points: np.ndarray) -> np.ndarray:
    """Points of the child frame, shape ``(n, 2)``, in the parent frame."""
    x, y, yaw = pose
    return np.asarray(points, dtype=float) @ rotation(yaw).T + np.array([x, y])


def to_frame(pose: Pose, points: np.ndarray) -> np.ndarray:
    """Points of the parent frame, shape ``(n, 2)``, in the child frame."""
    x, y, yaw = pose
    return (np.asarray(points, dtype=float) - np.array([x, y])) @ rotation(yaw)


def point_to_world(pose: Pose, px: float, py: float) -> tuple[float, float]:
    """One point of the child frame in the parent frame, in plain floats."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    return x + (c * px - s * py), y + (s * px + c * py)


def compose(first: Pose, second: Pose) -> Pose:
    """The pose ``first ∘ second``: ``second`` is expressed in ``first``'s child frame."""
    x, y = point_to_world(first, second[0], second[1])
    return x, y, first[2] + second[2]


def invert(pose: Pose) -> Pose:
    """The inverse pose: the parent frame placed in the child frame."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    return -(c * x + s * y), s * x - c * y, -yaw
