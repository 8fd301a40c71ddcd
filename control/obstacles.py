"""What a scan shows besides the persons: the static obstacles a controller may avoid.

The tracker follows persons; walls and furniture stay in the scan. :func:`obstacle_points`
keeps the scan's returns that no tracked person explains — farther than ``keep_out_m`` from
each of a person's legs — within ``reach_m`` of the sensor, in the world frame. A controller
that uses obstacles (the potential field) repels from them; the seed's guidance does not.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from common.checks import check_in_range
from estimation.person import PedestrianEstimate
from robot.laser import Scan

__all__ = ["KEEP_OUT_M", "REACH_M", "obstacle_points"]

KEEP_OUT_M = 0.25
"""A return this close to a tracked leg is the person's [m]: a leg's radius and the estimate's
error."""
REACH_M = 3.0
"""Returns farther than this from the sensor are nobody's obstacle this scan [m]."""


def obstacle_points(
    scan: Scan,
    persons: Sequence[PedestrianEstimate],
    *,
    keep_out_m: float = KEEP_OUT_M,
    reach_m: float = REACH_M,
) -> np.ndarray:
    """The scan's returns within ``reach_m`` of the sensor that are no person's legs, (m, 2)."""
    check_in_range("keep_out_m", keep_out_m, 0.0, 5.0, "m")
    check_in_range("reach_m", reach_m, 0.0, 100.0, "m", open_low=True)
    ranges = np.asarray(scan.ranges, dtype=float)
    near = np.isfinite(ranges) & (ranges <= reach_m)  # a range is the distance to the sensor
    if not np.any(near):
        return np.zeros((0, 2))
    x, y, yaw = scan.sensor_pose
    angles = scan.angles[near] + yaw
    points = np.column_stack([x + ranges[near] * np.cos(angles), y + ranges[near] * np.sin(angles)])
    legs = [leg.position for person in persons for leg in person.legs.values()]
    if legs and len(points):
        gap = np.hypot(*(points[:, None, :] - np.array(legs)[None]).transpose(2, 0, 1))
        points = points[gap.min(axis=1) > keep_out_m]
    return points
