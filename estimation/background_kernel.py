"""The background map's observation of every known cell, compiled (:mod:`estimation.background`).

At each scan every cell of the map is observed through the beam nearest its centre: hit, free,
or not at all. The numpy form does it as a dozen passes over the whole map; here it is one loop
over the cells, with the same arithmetic in the same order (the bearing's remainder as numpy's,
the beam rounded half to even), so the scores are the numpy form's to the bit.

Imported by :mod:`estimation.background` only; compiled on first use and cached on disk.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["observe"]


@numba.njit(cache=True, nogil=True)
def observe(
    centres: np.ndarray,
    score: np.ndarray,
    since: np.ndarray,
    last_hit: np.ndarray,
    hit_index: np.ndarray,
    ranges: np.ndarray,
    x0: float,
    y0: float,
    yaw: float,
    angle_min: float,
    increment: float,
    range_min: float,
    max_range_m: float,
    range_tolerance_m: float,
    alpha: float,
    time_s: float,
) -> None:
    """Update each cell's score from one scan, in place.

    Args:
        centres: The cells' centres, shape (n, 2) [m].
        score: Their scores (updated).
        since: When each cell's occupancy began [s] (updated where a hit starts it again).
        last_hit: When each was last hit [s] (updated).
        hit_index: The cells a return of this scan hit, shape (k,).
        ranges: The scan's ranges [m].
        x0: The sensor's x in the map's frame [m].
        y0: Its y [m].
        yaw: Its heading [rad].
        angle_min: The first beam's bearing [rad].
        increment: The bearing from one beam to the next [rad].
        range_min: The scanner's shortest range [m].
        max_range_m: Cells farther than this are not observed [m].
        range_tolerance_m: A beam that returns this much beyond a cell saw it free [m].
        alpha: The exponential average's weight of this scan.
        time_s: The scan's time [s].
    """
    n = len(score)
    hit = np.zeros(n, dtype=np.bool_)
    for k in hit_index:
        hit[k] = True
    beams = len(ranges)
    two_pi = 2 * math.pi
    for i in range(n):
        dx = centres[i, 0] - x0
        dy = centres[i, 1] - y0
        distance = math.hypot(dx, dy)
        bearing = (math.atan2(dy, dx) - yaw - angle_min) % two_pi
        beam = np.int64(np.rint(bearing / increment))
        in_view = beam >= 0 and beam < beams and distance <= max_range_m
        free = False
        if in_view and distance > range_min:
            measured = ranges[beam]
            no_return = measured == np.inf  # REP-117 "no return"; NaN and -inf tell nothing
            free = no_return or (
                math.isfinite(measured) and measured > distance + range_tolerance_m
            )
        if hit[i]:
            if score[i] < 0.05:
                since[i] = time_s  # its occupancy begins (again)
            score[i] += alpha * (1.0 - score[i])
            last_hit[i] = time_s
        elif free:
            score[i] += alpha * (0.0 - score[i])


@numba.njit(cache=True, nogil=True)
def free_counts(
    points: np.ndarray,
    poses: np.ndarray,
    geometry: np.ndarray,
    ranges: np.ndarray,
    path_now_m: float,
    heading_drift: float,
    free_lateral_m: float,
    free_drift_m: float,
    range_tolerance_m: float,
    no_return_is_free: bool,
    no_return_free_within_m: float,
) -> np.ndarray:
    """Per point, how many remembered scans saw it free (``seen_free``'s count).

    Args:
        points: The points asked about, shape (n, 2) [m].
        poses: Each remembered scan's sensor pose, shape (m, 3): x, y [m], yaw [rad].
        geometry: Each one's first bearing, bearing increment [rad] and the path the sensor
            had driven by then [m], shape (m, 3).
        ranges: Their ranges, shape (m, beams) [m].
        path_now_m: The path driven by now [m].
        heading_drift: The fixed frame's heading drift per √m driven [rad/√m].
        free_lateral_m: A beam shows a point free only if it passed within this of it [m].
        free_drift_m: ... and while range × the drift since stays within this [m].
        range_tolerance_m: A beam that returns this much beyond a point saw it free [m].
        no_return_is_free: Whether a beam that returned nothing saw the space free.
        no_return_free_within_m: Nearer than this it did in any case [m].
    """
    n = len(points)
    beams = ranges.shape[1]
    free = np.zeros(n, dtype=np.int64)
    two_pi = 2 * math.pi
    for e in range(len(poses)):
        x0, y0, yaw = poses[e, 0], poses[e, 1], poses[e, 2]
        angle_min, increment, path_m = geometry[e, 0], geometry[e, 1], geometry[e, 2]
        drift = heading_drift * math.sqrt(max(path_now_m - path_m, 0.0))
        for i in range(n):
            dx, dy = points[i, 0] - x0, points[i, 1] - y0
            distance = math.hypot(dx, dy)
            bearing = (math.atan2(dy, dx) - yaw - angle_min) % two_pi
            beam = np.int64(np.rint(bearing / increment))
            near = (distance * abs(bearing - beam * increment) <= free_lateral_m) and (
                distance * drift <= free_drift_m
            )
            if not (beam >= 0 and beam < beams and near):
                continue
            measured = ranges[e, beam]
            passed = math.isfinite(measured) and measured > distance + range_tolerance_m
            if measured == np.inf and (no_return_is_free or distance <= no_return_free_within_m):
                passed = True
            if passed:
                free[i] += 1
    return free


@numba.njit(cache=True, nogil=True)
def since_scored(
    points: np.ndarray,
    keys: np.ndarray,
    score: np.ndarray,
    since: np.ndarray,
    cell_m: float,
    offset: int,
    least: float,
) -> np.ndarray:
    """Per point, the oldest start of the cells at and around it scoring ``least`` or more.

    Args:
        points: Shape (n, 2) [m].
        keys: The map's cell keys, sorted.
        score: Their scores.
        since: When each one's occupancy began [s].
        cell_m: The cells' side [m].
        offset: Added to a cell's indices before they are packed into its key.
        least: The score a cell needs.

    Returns:
        Shape (n,) [s], ``inf`` where there is none.
    """
    out = np.full(len(points), np.inf)
    cells = len(keys)
    if cells == 0:
        return out
    for i in range(len(points)):
        ix = np.int64(math.floor(points[i, 0] / cell_m)) + offset
        iy = np.int64(math.floor(points[i, 1] / cell_m)) + offset
        for di in range(-1, 2):
            for dj in range(-1, 2):
                key = ((ix + di) << 32) | (iy + dj)
                where = min(int(np.searchsorted(keys, key)), cells - 1)
                if keys[where] == key and score[where] >= least and since[where] < out[i]:
                    out[i] = since[where]
    return out


@numba.njit(cache=True, nogil=True)
def occupied_since(
    since_per_point: np.ndarray, counts: np.ndarray, background_fraction: float
) -> np.ndarray:
    """Per candidate, when its background began (``inf``: it is not on background).

    Args:
        since_per_point: :func:`since_scored` of the candidates' points, one after the other.
        counts: Each candidate's number of points.
        background_fraction: The share of its points on static cells that makes it
            background.
    """
    out = np.full(len(counts), np.inf)
    start = 0
    for c in range(len(counts)):
        n = counts[c]
        if n:
            finite = 0
            least = np.inf
            for i in range(start, start + n):
                if math.isfinite(since_per_point[i]):
                    finite += 1
                least = min(least, since_per_point[i])
            if finite / n >= background_fraction:
                out[c] = least
        start += n
    return out
