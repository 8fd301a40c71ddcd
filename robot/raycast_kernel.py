"""The laser's ray cast compiled: :meth:`robot.laser.LaserScanner.true_ranges` in numba.

The numpy forms it is checked against stay in :mod:`robot.laser` (``compiled=False``) and
:func:`robot.raycast.cast_rays`. Each segment is tested against the beams between its end
points' bearings only, with the closed form of :mod:`robot.raycast` written out in the same
order, so the ranges and hits are the numpy forms', to the bit (the tests check it).

Imported by :mod:`robot.laser` only; compiled on first use and cached on disk.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["cast"]


@numba.njit(cache=True, nogil=True)
def cast(
    origin: np.ndarray,
    yaw: float,
    angles: np.ndarray,
    segments: np.ndarray,
    circles: np.ndarray,
    angle_min: float,
    angle_max: float,
    increment: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nearest hit along each beam: segments (by bearing), then circles.

    Args:
        origin: The sensor (x, y) [m].
        yaw: Its heading [rad].
        angles: The beams' bearings in the sensor frame, shape (B,) [rad].
        segments: Shape (S, 2, 2) [m].
        circles: Shape (C, 3): x, y, r [m].
        angle_min: The first beam's bearing in the sensor frame [rad].
        angle_max: The last beam's [rad].
        increment: The bearing from one beam to the next [rad].

    Returns:
        Ranges [m] (``inf`` where none), hit indices (segments 0..S-1, circles S..S+C-1, -1
        for none), shape (B,) each, and the world-frame unit beam directions, shape (B, 2).
    """
    beams = len(angles)
    directions = np.empty((beams, 2))
    for b in range(beams):
        directions[b, 0] = math.cos(angles[b] + yaw)
        directions[b, 1] = math.sin(angles[b] + yaw)
    ranges = np.full(beams, np.inf)
    hit = np.full(beams, -1, dtype=np.int64)
    ox, oy = origin[0], origin[1]
    # Bearings from the middle of the field of view, in [-π, π): the seam is behind.
    middle = 0.5 * (angle_min + angle_max)
    start = angle_min - middle  # the first beam's bearing
    wrapped = np.zeros(len(segments), dtype=np.bool_)
    for s in range(len(segments)):
        ax, ay = segments[s, 0, 0] - ox, segments[s, 0, 1] - oy
        bx, by = segments[s, 1, 0] - ox, segments[s, 1, 1] - oy
        b0 = _wrap(math.atan2(ay, ax) - yaw - middle)
        b1 = _wrap(math.atan2(by, bx) - yaw - middle)
        low, high = min(b0, b1), max(b0, b1)
        if high - low > math.pi:  # crosses the seam behind: tested against every beam below
            wrapped[s] = True
            continue
        first = max(math.ceil((low - start) / increment - 1e-9), 0)
        last = min(math.floor((high - start) / increment + 1e-9), beams - 1)
        _cast_segment(s, ax, ay, bx - ax, by - ay, directions, first, last, ranges, hit)
    for s in range(len(segments)):
        if not wrapped[s]:
            continue
        ax, ay = segments[s, 0, 0] - ox, segments[s, 0, 1] - oy
        ex = segments[s, 1, 0] - segments[s, 0, 0]  # as the numpy form's dense cast takes it
        ey = segments[s, 1, 1] - segments[s, 0, 1]
        _cast_segment(s, ax, ay, ex, ey, directions, 0, beams - 1, ranges, hit)
    # Circles: t = d·(c - o) ∓ sqrt(r² - (d × (c - o))²), the nearest per beam.
    count = len(segments)
    for b in range(beams):
        dx, dy = directions[b, 0], directions[b, 1]
        nearest = np.inf
        index = -1
        for c in range(len(circles)):
            cx, cy, r = circles[c, 0] - ox, circles[c, 1] - oy, circles[c, 2]
            along = dx * cx + dy * cy
            across = dx * cy - dy * cx
            root = r * r - across * across
            if root < 0.0:
                continue
            s_ = math.sqrt(root)
            t = along + s_ if cx * cx + cy * cy < r * r else along - s_
            if t > 0.0 and t < nearest:
                nearest = t
                index = c
        if nearest < ranges[b]:
            ranges[b] = nearest
            hit[b] = count + index
    return ranges, hit, directions


@numba.njit(cache=True, nogil=True)
def _cast_segment(
    s: int,
    ax: float,
    ay: float,
    ex: float,
    ey: float,
    directions: np.ndarray,
    first: int,
    last: int,
    ranges: np.ndarray,
    hit: np.ndarray,
) -> None:
    """Segment s (from a, along e, relative to the sensor) against beams first..last.

    o + t d = a + u e: t = (a × e) / (d × e), u = (a × d) / (d × e); a hit when t > 0 and
    0 ≤ u ≤ 1, kept when nearer than the beam's nearest so far (the first of equals).
    """
    for b in range(first, last + 1):
        dx, dy = directions[b, 0], directions[b, 1]
        denominator = dx * ey - dy * ex
        t = (ax * ey - ay * ex) / denominator
        u = (ax * dy - ay * dx) / denominator
        if t > 0.0 and u >= 0.0 and u <= 1.0 and math.isfinite(t) and t < ranges[b]:
            ranges[b] = t
            hit[b] = s


@numba.njit(cache=True, nogil=True)
def _wrap(angle: float) -> float:
    """An angle in [-π, π), as ``np.mod(angle + π, 2π) - π``."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
