"""The walk's planar geometry: foot poses on the floor and the transforms built from them."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.planar import point_to_world

__all__ = [
    "Pose",
    "configuration_to_world",
    "heading_vector",
    "rot_y",
    "rot_z",
    "smoothstep",
    "transform",
]


@dataclass
class Pose:
    """A foot on the floor: sole position (x, y) [m] and yaw [rad]."""

    xy: np.ndarray
    yaw: float


def rot_z(yaw: float) -> np.ndarray:
    """Rotation by ``yaw`` about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(pitch: float) -> np.ndarray:
    """Rotation by ``pitch`` about y."""
    c, s = math.cos(pitch), math.sin(pitch)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def transform(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    """The 4 × 4 homogeneous transform of a rotation and a position."""
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = position
    return transform


def smoothstep(s: float) -> float:
    """The cubic 3s² − 2s³ on s clamped to [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def heading_vector(heading: float) -> np.ndarray:
    """The unit vector of a heading in the plane."""
    return np.array([math.cos(heading), math.sin(heading)])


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
    out[0], out[1] = point_to_world((float(xy[0]), float(xy[1]), yaw_rad), q[0], q[1])
    hz, hw = math.sin(yaw_rad / 2), math.cos(yaw_rad / 2)
    x, y, z, w = q[3], q[4], q[5], q[6]
    out[3] = hw * x - hz * y
    out[4] = hw * y + hz * x
    out[5] = hw * z + hz * w
    out[6] = hw * w - hz * z
    return out
