"""Leg candidates from one laser scan.

1. **Segmentation**: consecutive valid returns belong to one cluster while the points are
   closer than :attr:`DetectorParameters.jump_m` (their distance is at least their ranges'
   difference), or, far away, than :attr:`DetectorParameters.jump_footprints` beam footprints;
   a beam with no valid return (``inf``, ``-inf``, NaN per REP-117) ends a cluster, except a
   single dropout between two close returns.
2. **Width gate**: a leg cut 0.1 m above the floor is 0.05-0.25 m wide; two legs seen as one
   cluster (while they overlap, passing each other) up to :attr:`DetectorParameters.merged_max_m`;
   anything else (walls, furniture) is not a leg.
3. **Shape gate**: a leg is a convex surface facing the sensor, so its returns lie about one
   beam footprint (r·Δθ) apart; returns spaced on average more than
   :attr:`DetectorParameters.max_spacing_beams` footprints apart are a surface seen at a
   grazing angle (a wall along the beams, whose fragments hop along it from scan to scan). A
   lone return is a leg only where the beams are so far apart that a leg of
   :attr:`DetectorParameters.min_leg_width_m` may catch only one (r·Δθ at least half that
   width); nearer, a whole leg would have caught two.
4. **Open flank**: a leg stands in front of what is behind it, so on one side at least the
   next beam returns nothing or returns farther (:attr:`DetectorParameters.open_flank`); a
   piece of a wall seen between the shadows of nearer furniture legs has nearer returns, or
   more of the wall, on both sides.
5. **Centre**: the laser sees only the front arc of a leg, so the mean of the points lies in
   front of the leg's centre. The centre is moved back along the bearing by the leg's radius,
   estimated as half the width (the chord plus one beam's footprint) and clipped to a leg's
   range. This over-corrects by 1-2 cm for a round leg seen by many beams (the mean of a half
   circle lies (π/4) r in front of it), which partly offsets the chord's underestimate of r.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.checks import check_in_range, check_interval
from common.kernels import compiled as resolve_compiled
from robot.laser import Scan

__all__ = ["DetectorParameters", "LegCandidate", "detect_legs"]


@dataclass(frozen=True)
class DetectorParameters:
    """Segmentation and gates.

    Attributes:
        jump_m: Range jump or point gap that separates clusters [m], in (0, 1].
        jump_footprints: Far away the point gap that separates clusters is this many beam
            footprints (r·Δθ) when that is more than ``jump_m`` [-], in [0, 10]: a wall 5 m
            away seen by 1° beams at 40° returns points 12 cm apart, which would otherwise each
            be a lone leg-sized cluster.
        min_width_m: Narrowest cluster of two returns or more taken for a leg (its chord plus
            one footprint; a leg 0.1 m above the floor is at least 5 cm wide) [m].
        max_width_m: Widest single leg [m].
        merged_max_m: Widest cluster taken as two merged legs [m].
        radius_range_m: (smallest, largest) leg radius for the centre correction [m].
        max_range_m: Returns farther than this are ignored [m].
        min_leg_width_m: Narrowest whole leg at the laser's height, for the lone-return rule
            [m], in [0, 0.5].
        max_spacing_beams: Widest mean spacing of a cluster's returns, in beam footprints
            (r·Δθ) [-], in (0, 100].
        surface_chain: Drop runs of at least this many small clusters (one or two returns
            each) on consecutive beams whose returns lie on one straight line (0: keep them)
            [-]: a flat surface whose returns are farther apart than ``jump_m`` — a wall
            seen by coarse beams far away or obliquely — falls apart into single returns,
            each the size of a distant leg, while two legs are never three in a row on a line.
        surface_line_m: Largest distance of a chain's returns from their line [m].
        open_flank: Keep only clusters with an open flank: on at least one side the next
            beam returns nothing (or lies outside the scan) or returns ``jump_m`` farther.
            A leg stands in front of what is behind it; a piece of a wall seen between the
            shadows of two nearer legs has a nearer return, or more of the wall, on both.
    """

    jump_m: float = 0.1
    jump_footprints: float = 0.0
    min_width_m: float = 0.04
    max_width_m: float = 0.25
    merged_max_m: float = 0.45
    radius_range_m: tuple[float, float] = (0.03, 0.06)
    max_range_m: float = 8.0
    min_leg_width_m: float = 0.05
    max_spacing_beams: float = 4.0
    surface_chain: int = 3
    surface_line_m: float = 0.02
    open_flank: bool = False

    def __post_init__(self) -> None:
        check_in_range("jump_m", self.jump_m, 0.0, 1.0, "m", open_low=True)
        check_in_range("jump_footprints", self.jump_footprints, 0.0, 10.0)
        check_in_range("surface_chain", self.surface_chain, 0, 1000)
        check_in_range("surface_line_m", self.surface_line_m, 0.0, 1.0, "m")
        check_in_range("min_width_m", self.min_width_m, 0.0, 1.0, "m")
        check_in_range("max_width_m", self.max_width_m, self.min_width_m, 1.0, "m")
        check_interval("radius_range_m", self.radius_range_m, 0.0, 0.5, "m", open_low=True)
        check_in_range("max_range_m", self.max_range_m, 0.0, 1000.0, "m", open_low=True)
        check_in_range("merged_max_m", self.merged_max_m, self.max_width_m, 2.0, "m")
        check_in_range("min_leg_width_m", self.min_leg_width_m, 0.0, 0.5, "m")
        check_in_range("max_spacing_beams", self.max_spacing_beams, 0.0, 100.0, open_low=True)


@dataclass(frozen=True)
class LegCandidate:
    """A cluster that may be a leg (or two merged legs).

    Attributes:
        position: Estimated leg centre in the world frame (x, y) [m].
        width_m: Extent of the visible points [m].
        points: The cluster's points in the world frame, shape (n, 2) [m].
        merged: Whether the cluster is too wide for one leg (two legs overlapping).
        first_beam: Index of the first beam of the cluster.
    """

    position: np.ndarray
    width_m: float
    points: np.ndarray
    merged: bool
    first_beam: int


def detect_legs(
    scan: Scan, parameters: DetectorParameters | None = None, *, compiled: bool | None = None
) -> list[LegCandidate]:
    """Leg candidates in one scan, in beam order (see the module docstring).

    ``compiled`` detects with :mod:`estimation.legs_kernel`; ``False`` with the numpy form
    it is checked against (:func:`detect_legs_numpy`); ``None``:
    :func:`common.kernels.use_compiled`.
    """
    p = parameters if parameters is not None else DetectorParameters()
    if not resolve_compiled(compiled):
        return detect_legs_numpy(scan, p)
    ranges = np.asarray(scan.ranges, dtype=float)
    if ranges.size == 0:
        return []
    from estimation.legs_kernel import detect

    x0, y0, yaw = scan.sensor_pose
    points, index, found, merged = detect(
        ranges,
        scan.angles,
        float(x0),
        float(y0),
        float(yaw),
        float(scan.range_min),
        float(scan.angle_increment),
        p.jump_m,
        p.jump_footprints,
        p.min_width_m,
        p.max_width_m,
        p.merged_max_m,
        float(p.radius_range_m[0]),
        float(p.radius_range_m[1]),
        p.max_range_m,
        p.min_leg_width_m,
        p.max_spacing_beams,
        int(p.surface_chain),
        p.surface_line_m,
        bool(p.open_flank),
    )
    candidates = []
    for row, two in zip(found, merged, strict=True):
        lo, hi = int(row[3]), int(row[4])
        candidates.append(
            LegCandidate(
                row[:2].copy(), float(row[2]), points[lo:hi].copy(), bool(two), int(index[lo])
            )
        )
    return candidates


def detect_legs_numpy(scan: Scan, parameters: DetectorParameters) -> list[LegCandidate]:
    """:func:`detect_legs` in numpy: the reference of the compiled detector."""
    p = parameters
    ranges = np.asarray(scan.ranges, dtype=float)
    if ranges.size == 0:
        return []
    valid = np.isfinite(ranges) & (ranges >= scan.range_min) & (ranges <= p.max_range_m)
    angles = scan.angles
    x0, y0, yaw = scan.sensor_pose
    world_angles = angles + yaw
    with np.errstate(invalid="ignore"):
        xs = x0 + ranges * np.cos(world_angles)
        ys = y0 + ranges * np.sin(world_angles)
    index = np.nonzero(valid)[0]
    if index.size == 0:
        return []
    # A cluster ends where the next valid return is more than one beam away, or jumps.
    near = ranges[index]
    footprint = 0.5 * (near[1:] + near[:-1]) * abs(scan.angle_increment)
    gap = np.maximum(p.jump_m, p.jump_footprints * footprint)
    # (The points' distance is at least their ranges' difference: one test for both.)
    apart = (np.diff(index) > 2) | (np.hypot(np.diff(xs[index]), np.diff(ys[index])) >= gap)
    clusters = np.split(index, np.nonzero(apart)[0] + 1)
    on_surface = _surface_chains(clusters, xs, ys, p) if p.surface_chain else set()
    candidates = []
    for number, beams in enumerate(clusters):
        if number in on_surface:
            continue
        points = np.column_stack([xs[beams], ys[beams]])
        # Chord of the visible arc, plus one beam's footprint for the angular quantisation.
        chord = float(np.hypot(*(points[-1] - points[0])))
        footprint = float(np.mean(ranges[beams])) * abs(scan.angle_increment)
        width = chord + footprint
        if width > p.merged_max_m:
            continue
        if len(beams) == 1:  # its width is one footprint, which says nothing
            if footprint < 0.5 * p.min_leg_width_m:
                continue  # a whole leg here would have caught two beams
        elif width < p.min_width_m:
            continue
        else:
            path = float(np.sum(np.hypot(*np.diff(points, axis=0).T)))
            if path / float(beams[-1] - beams[0]) > p.max_spacing_beams * footprint:
                continue  # a surface at a grazing angle
        if p.open_flank and not _open_flank(ranges, valid, beams, p.jump_m):
            continue  # seen through a gap: a piece of something behind
        merged = width > p.max_width_m
        mean = points.mean(axis=0)
        bearing = mean - np.array([x0, y0])
        distance = float(np.hypot(*bearing))
        radius = float(np.clip(width / 2, *p.radius_range_m))
        centre = mean + radius * bearing / distance if distance > 0 else mean
        candidates.append(LegCandidate(centre, width, points, merged, int(beams[0])))
    return candidates


def _open_flank(ranges: np.ndarray, valid: np.ndarray, beams: np.ndarray, margin_m: float) -> bool:
    """Whether a cluster has, on one side, no return or one ``margin_m`` farther than its own.

    The flank is the nearest beam outside the cluster within two beams (a single dropout is
    bridged by the segmentation, so it is no flank).
    """
    near = float(np.min(ranges[beams]))
    for start, step in ((int(beams[0]) - 1, -1), (int(beams[-1]) + 1, 1)):
        flank = [k for k in (start, start + step) if 0 <= k < len(ranges) and valid[k]]
        if not flank or float(ranges[flank[0]]) > near + margin_m:
            return True
    return False


def _surface_chains(
    clusters: list[np.ndarray], xs: np.ndarray, ys: np.ndarray, p: DetectorParameters
) -> set[int]:
    """Indices of the clusters in chains along a straight surface (``surface_chain``).

    A chain grows over small clusters on consecutive beams while its returns stay on a line;
    a cluster off the line (a nearer leg in front of the wall) ends it and starts the next.
    """
    found: set[int] = set()
    run: list[int] = []

    def straight(members: list[int]) -> bool:
        beams = np.concatenate([clusters[k] for k in members])
        points = np.column_stack([xs[beams], ys[beams]])
        if len(points) < 3:
            return True
        # The smallest singular value over √n is the returns' RMS distance from their line.
        spread = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)[-1]
        return 2.0 * float(spread) / math.sqrt(len(points)) <= p.surface_line_m

    for number, beams in enumerate(clusters):
        small = len(beams) <= 2
        follows = bool(run) and int(beams[0]) == int(clusters[run[-1]][-1]) + 1
        if small and follows and straight([*run, number]):
            run.append(number)
            continue
        if len(run) >= p.surface_chain:
            found.update(run)
        run = [number] if small else []
    if len(run) >= p.surface_chain:
        found.update(run)
    return found
