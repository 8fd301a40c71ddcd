"""The initiation's scan-to-scan matching compiled (:class:`estimation.initiation.PersonInitiator`).

In a furnished room tens of hypotheses follow clutter, and each is matched against every pair
of this scan's candidates, oldest hypothesis first: a nearest neighbour within the walker's
gate, each leg within a foot's reach, no jump across the travel. The numpy form does a dozen
array operations per hypothesis; here the greedy pass runs as one loop, with the same
arithmetic (hypot as numpy's), so it chooses the same pairs.

Imported by :mod:`estimation.initiation` only; compiled on first use and cached on disk.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["match"]


@numba.njit(cache=True, nogil=True)
def match(
    mids: np.ndarray,
    first: np.ndarray,
    second: np.ndarray,
    singles: np.ndarray,
    tracks: np.ndarray,
    track_single: np.ndarray,
    elapsed: np.ndarray,
    max_speed_mps: float,
    jump_slack_m: float,
    max_leg_speed_mps: float,
    min_travel_m: float,
    max_lateral_jump_m: float,
) -> np.ndarray:
    """For each hypothesis in turn, the pair it takes (``-1``: none), greedily.

    Args:
        mids: Each pair's midpoint, shape (P, 2) [m].
        first: Its first candidate, shape (P, 2) [m].
        second: Its second (the first again for a single cluster), shape (P, 2) [m].
        singles: Whether each pair is a single cluster, shape (P,).
        tracks: Per hypothesis, in the order they choose: its last midpoint, its first
            midpoint and its last pair's two legs, shape (H, 8) [m].
        track_single: Whether each hypothesis follows a single cluster, shape (H,).
        elapsed: The time since each was last matched, shape (H,) [s].
        max_speed_mps: A walker's top speed [m/s].
        jump_slack_m: The gates' slack [m].
        max_leg_speed_mps: A foot's top speed [m/s].
        min_travel_m: The travel a person needs; from half of it the travel has a direction.
        max_lateral_jump_m: The largest jump across the travel [m].
    """
    pairs = len(mids)
    chosen = np.full(len(tracks), -1, dtype=np.int64)
    used = np.zeros(pairs, dtype=np.bool_)
    for h in range(len(tracks)):
        if pairs == 0:
            break
        lx, ly, fx, fy = tracks[h, 0], tracks[h, 1], tracks[h, 2], tracks[h, 3]
        ax, ay, bx, by = tracks[h, 4], tracks[h, 5], tracks[h, 6], tracks[h, 7]
        gate = max_speed_mps * elapsed[h] + jump_slack_m
        reach = max_leg_speed_mps * elapsed[h] + jump_slack_m
        tx, ty = lx - fx, ly - fy
        length = math.hypot(tx, ty)
        directed = length >= min_travel_m / 2
        best = np.inf
        best_k = 0
        for k in range(pairs):
            jx, jy = mids[k, 0] - lx, mids[k, 1] - ly
            distance = math.hypot(jx, jy)
            if used[k] or singles[k] != track_single[h]:
                distance = np.inf
            elif not track_single[h]:
                straight = max(
                    math.hypot(first[k, 0] - ax, first[k, 1] - ay),
                    math.hypot(second[k, 0] - bx, second[k, 1] - by),
                )
                crossed = max(
                    math.hypot(first[k, 0] - bx, first[k, 1] - by),
                    math.hypot(second[k, 0] - ax, second[k, 1] - ay),
                )
                if min(straight, crossed) > reach:
                    distance = np.inf
            if directed and abs(tx * jy - ty * jx) / length > max_lateral_jump_m:
                distance = np.inf
            if distance < best:
                best = distance
                best_k = k
        if best <= gate:
            used[best_k] = True
            chosen[h] = best_k
    return chosen
