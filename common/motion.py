"""Two bodies moving at constant velocities: when and where they come closest."""

from __future__ import annotations

import numpy as np

__all__ = ["closest_approach"]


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
