"""Leg candidates from one laser scan.

1. **Segmentation**: consecutive valid returns belong to one cluster while the range changes
   by less than :attr:`DetectorParameters.jump_m` and the points are closer than it; a beam
   with no valid return (``inf``, ``-inf``, NaN per REP-117) ends a cluster, except a single
   dropout between two close returns.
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
4. **Centre**: the laser sees only the front arc of a leg, so the mean of the points lies in
   front of the leg's centre. The centre is moved back along the bearing by the leg's radius,
   estimated as half the width (the chord plus one beam's footprint) and clipped to a leg's
   range. This over-corrects by 1-2 cm for a round leg seen by many beams (the mean of a half
   circle lies (π/4) r in front of it), which partly offsets the chord's underestimate of r.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.checks import check_in_range, check_interval
from robot.laser import Scan

__all__ = ["DetectorParameters", "LegCandidate", "detect_legs"]


@dataclass(frozen=True)
class DetectorParameters:
    """Segmentation and gates.

    Attributes:
        jump_m: Range jump or point gap that separates clusters [m], in (0, 1].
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
    """

    jump_m: float = 0.1
    min_width_m: float = 0.04
    max_width_m: float = 0.25
    merged_max_m: float = 0.45
    radius_range_m: tuple[float, float] = (0.03, 0.06)
    max_range_m: float = 8.0
    min_leg_width_m: float = 0.05
    max_spacing_beams: float = 4.0

    def __post_init__(self) -> None:
        check_in_range("jump_m", self.jump_m, 0.0, 1.0, "m", open_low=True)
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


def detect_legs(scan: Scan, parameters: DetectorParameters | None = None) -> list[LegCandidate]:
    """Leg candidates in one scan, in beam order (see the module docstring)."""
    p = parameters if parameters is not None else DetectorParameters()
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
    apart = (
        (np.diff(index) > 2)
        | (np.abs(np.diff(ranges[index])) >= p.jump_m)
        | (np.hypot(np.diff(xs[index]), np.diff(ys[index])) >= p.jump_m)
    )
    clusters = np.split(index, np.nonzero(apart)[0] + 1)
    candidates = []
    for beams in clusters:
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
        merged = width > p.max_width_m
        mean = points.mean(axis=0)
        bearing = mean - np.array([x0, y0])
        distance = float(np.hypot(*bearing))
        radius = float(np.clip(width / 2, *p.radius_range_m))
        centre = mean + radius * bearing / distance if distance > 0 else mean
        candidates.append(LegCandidate(centre, width, points, merged, int(beams[0])))
    return candidates
