"""The leg detector compiled: :func:`estimation.legs.detect_legs`'s passes in numba.

Segmentation, the surface chains, the width, shape and open-flank gates and the centre, as
the numpy form kept beside it (:func:`estimation.legs.detect_legs_numpy`) computes them and
in the same order (means and sums as numpy sums, :mod:`common.sums`), one cluster at a time.
One step differs in its arithmetic: a chain's straightness takes the smallest singular value
of its centred returns from the 2 × 2 scatter matrix in closed form instead of LAPACK's SVD
(the same value to rounding; it is compared with a threshold).

Imported by :mod:`estimation.legs` only; compiled on first use and cached on disk.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from common.sums import pairwise_sum

__all__ = ["detect"]


@numba.njit(cache=True, nogil=True)
def detect(
    ranges: np.ndarray,
    angles: np.ndarray,
    x0: float,
    y0: float,
    yaw: float,
    range_min: float,
    increment: float,
    jump_m: float,
    jump_footprints: float,
    min_width_m: float,
    max_width_m: float,
    merged_max_m: float,
    radius_low_m: float,
    radius_high_m: float,
    max_range_m: float,
    min_leg_width_m: float,
    max_spacing_beams: float,
    surface_chain: int,
    surface_line_m: float,
    open_flank: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Leg candidates in one scan (:mod:`estimation.legs`).

    Returns:
        ``(points, index, candidates, merged)``: the valid returns in the world frame,
        shape (n, 2) [m]; their beam indices, shape (n,); per candidate, shape (k, 5), its
        centre x, y [m], width [m] and the first and one-past-last row of its returns in
        ``points`` (as floats); and whether each is two merged legs, shape (k,).
    """
    beams = len(ranges)
    valid = np.empty(beams, dtype=np.bool_)
    count = 0
    for b in range(beams):
        r = ranges[b]
        valid[b] = math.isfinite(r) and r >= range_min and r <= max_range_m
        count += valid[b]
    index = np.empty(count, dtype=np.int64)
    points = np.empty((count, 2))
    near_ranges = np.empty(count)
    k = 0
    for b in range(beams):
        if valid[b]:
            angle = angles[b] + yaw
            index[k] = b
            points[k, 0] = x0 + ranges[b] * math.cos(angle)
            points[k, 1] = y0 + ranges[b] * math.sin(angle)
            near_ranges[k] = ranges[b]
            k += 1
    step = abs(increment)
    # Clusters: bounds[c]..bounds[c + 1] in the valid returns.
    bounds = np.empty(count + 1, dtype=np.int64)
    clusters = 0
    if count:
        bounds[0] = 0
        clusters = 1
    for i in range(1, count):
        footprint = 0.5 * (near_ranges[i] + near_ranges[i - 1]) * step
        gap = max(jump_m, jump_footprints * footprint)
        hop = math.hypot(points[i, 0] - points[i - 1, 0], points[i, 1] - points[i - 1, 1])
        if index[i] - index[i - 1] > 2 or hop >= gap:
            bounds[clusters] = i
            clusters += 1
    bounds[clusters] = count
    on_surface = np.zeros(clusters, dtype=np.bool_)
    if surface_chain:
        _surface_chains(bounds, clusters, index, points, surface_chain, surface_line_m, on_surface)
    out = np.empty((clusters, 5))
    merged = np.empty(clusters, dtype=np.bool_)
    found = 0
    for c in range(clusters):
        if on_surface[c]:
            continue
        lo, hi = bounds[c], bounds[c + 1]
        n = hi - lo
        chord = math.hypot(points[hi - 1, 0] - points[lo, 0], points[hi - 1, 1] - points[lo, 1])
        footprint = pairwise_sum(near_ranges, lo, n) / n * step
        width = chord + footprint
        if width > merged_max_m:
            continue
        if n == 1:  # its width is one footprint, which says nothing
            if footprint < 0.5 * min_leg_width_m:
                continue  # a whole leg here would have caught two beams
        elif width < min_width_m:
            continue
        else:
            hops = np.empty(n - 1)
            for i in range(n - 1):
                hops[i] = math.hypot(
                    points[lo + i + 1, 0] - points[lo + i, 0],
                    points[lo + i + 1, 1] - points[lo + i, 1],
                )
            path = pairwise_sum(hops, 0, n - 1)
            if path / float(index[hi - 1] - index[lo]) > max_spacing_beams * footprint:
                continue  # a surface at a grazing angle
        if open_flank and not _open_flank(
            ranges, valid, index[lo], index[hi - 1], lo, hi, near_ranges, jump_m
        ):
            continue  # seen through a gap: a piece of something behind
        mx, my = _mean_point(points, lo, hi)
        bx, by = mx - x0, my - y0
        distance = math.hypot(bx, by)
        radius = min(max(width / 2, radius_low_m), radius_high_m)
        if distance > 0:
            mx, my = mx + radius * bx / distance, my + radius * by / distance
        out[found, 0], out[found, 1], out[found, 2] = mx, my, width
        out[found, 3], out[found, 4] = lo, hi
        merged[found] = width > max_width_m
        found += 1
    return points, index, out[:found], merged[:found]


@numba.njit(cache=True, nogil=True)
def _open_flank(
    ranges: np.ndarray,
    valid: np.ndarray,
    first: int,
    last: int,
    lo: int,
    hi: int,
    near_ranges: np.ndarray,
    margin_m: float,
) -> bool:
    """Whether a cluster has, on one side, no return or one ``margin_m`` farther than its own."""
    near = np.inf
    for i in range(lo, hi):
        near = min(near, near_ranges[i])
    for start, step in ((first - 1, -1), (last + 1, 1)):
        flank = -1
        for k in (start, start + step):
            if 0 <= k < len(ranges) and valid[k]:
                flank = k
                break
        if flank < 0 or ranges[flank] > near + margin_m:
            return True
    return False


@numba.njit(cache=True, nogil=True)
def _surface_chains(
    bounds: np.ndarray,
    clusters: int,
    index: np.ndarray,
    points: np.ndarray,
    surface_chain: int,
    surface_line_m: float,
    on_surface: np.ndarray,
) -> None:
    """Mark the clusters in chains along a straight surface (:func:`estimation.legs`)."""
    run_first = -1  # the run's clusters are run_first..run_last, consecutive
    run_last = -1
    for c in range(clusters):
        small = bounds[c + 1] - bounds[c] <= 2
        follows = run_first >= 0 and index[bounds[c]] == index[bounds[run_last + 1] - 1] + 1
        if (
            small
            and follows
            and _straight(points, bounds[run_first], bounds[c + 1], surface_line_m)
        ):
            run_last = c
            continue
        if run_first >= 0 and run_last - run_first + 1 >= surface_chain:
            on_surface[run_first : run_last + 1] = True
        run_first, run_last = (c, c) if small else (-1, -1)
    if run_first >= 0 and run_last - run_first + 1 >= surface_chain:
        on_surface[run_first : run_last + 1] = True


@numba.njit(cache=True, nogil=True)
def _straight(points: np.ndarray, lo: int, hi: int, line_m: float) -> bool:
    """Whether returns lo..hi lie on a line: twice their RMS distance from it within line_m.

    The RMS distance is σ_min / √n, σ_min² the smaller eigenvalue of the centred returns'
    scatter matrix.
    """
    n = hi - lo
    if n < 3:
        return True
    mx, my = _mean_point(points, lo, hi)
    sxx = 0.0
    syy = 0.0
    sxy = 0.0
    for i in range(lo, hi):
        dx, dy = points[i, 0] - mx, points[i, 1] - my
        sxx += dx * dx
        syy += dy * dy
        sxy += dx * dy
    half = 0.5 * (sxx + syy)
    smallest = max(half - math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy), 0.0)
    return 2.0 * math.sqrt(smallest) / math.sqrt(n) <= line_m


@numba.njit(cache=True, nogil=True)
def _mean_point(points: np.ndarray, lo: int, hi: int) -> tuple[float, float]:
    """The mean of points lo..hi, summed row after row as numpy's mean over axis 0 sums."""
    mx = 0.0
    my = 0.0
    for i in range(lo, hi):
        mx += points[i, 0]
        my += points[i, 1]
    return mx / (hi - lo), my / (hi - lo)
