"""Two bodies moving at constant velocities: when and where they come closest."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["closest_approach", "minimal_predicted_distance"]


def closest_approach(
    relative_xy: np.ndarray, relative_velocity: np.ndarray, horizon_s: float
) -> tuple[float, np.ndarray]:
    """Time and relative position of the closest approach at constant velocities.

    t* = −(r·ṙ)/|ṙ|², clamped to [0, horizon] (0 when |ṙ|² < 1e-12: they do not move apart);
    the relative position there is r + ṙ t*.

    Args:
        relative_xy: Position of the other relative to oneself [m].
        relative_velocity: Its velocity relative to oneself [m/s].
        horizon_s: Longest look-ahead [s].
    """
    speed2 = float(relative_velocity @ relative_velocity)
    t = 0.0 if speed2 < 1e-12 else -float(relative_xy @ relative_velocity) / speed2
    t = min(max(t, 0.0), horizon_s)
    return t, relative_xy + relative_velocity * t


def minimal_predicted_distance(
    relative_xy: np.ndarray, relative_velocity: np.ndarray, horizon_s: float = math.inf
) -> tuple[np.ndarray, np.ndarray]:
    """The minimal predicted distance (MPD, Olivier et al. 2012) and its time, for many.

    MPD = |r + ṙ t*| with t* = −(r·ṙ)/|ṙ|² clamped to [0, horizon] (0 when |ṙ|² < 1e-12):
    the distance at the closest approach if both keep their velocities.

    Args:
        relative_xy: The other's position relative to oneself, shape (..., 2) [m].
        relative_velocity: Its velocity relative to oneself, shape (..., 2) [m/s]; the two
            broadcast against each other.
        horizon_s: The longest look-ahead [s].

    Returns:
        The MPD [m] and t* [s], each of the broadcast shape without its last axis.
    """
    r = np.asarray(relative_xy, dtype=float)
    w = np.asarray(relative_velocity, dtype=float)
    speed2 = np.sum(w * w, axis=-1)
    moving = speed2 >= 1e-12
    t = np.where(moving, -np.sum(w * r, axis=-1) / np.where(moving, speed2, 1.0), 0.0)
    t = np.clip(t, 0.0, horizon_s)
    at = r + w * t[..., None]
    return np.hypot(at[..., 0], at[..., 1]), t
