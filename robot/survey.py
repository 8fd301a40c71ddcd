"""Scanning a recorded walk: the robot stands or drives, the laser cuts the walking legs.

:func:`scan_walk` samples a :class:`~biped.trajectory.GaitTrajectory` at the laser's rate,
cuts both legs at the laser's height (read from the PowerBot URDF), and casts the beams from
the laser's pose on the robot, which follows constant (v, ω) from a start pose. Each result
also says how many beams fell on each leg: zero means the leg was hidden (or out of view).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from biped.gait import SIDES
from biped.model import HumanModel
from biped.section import LegSection, LegSectioner
from biped.trajectory import GaitTrajectory
from common.planar import compose
from robot.base import BaseState, DifferentialDrive
from robot.laser import LaserScanner, LaserSpec, Obstacles, Scan
from robot.log import LoggedScan
from robot.model import PowerBot

__all__ = [
    "WalkScan",
    "laser_pose",
    "out_of_plane_fraction",
    "rear_leg_hidden_fraction",
    "scan_walk",
    "sense_legs",
]


@dataclass(frozen=True)
class WalkScan:
    """One scan of a walk.

    Attributes:
        logged: The scan and the robot's base state.
        beams_on: Beams whose nearest hit was each leg, ``{"left": n, "right": n}``.
        stage: The walk's true stage at the scan's time (0 = double support, 1-4).
        rear: The leg whose section centroid is farther from the laser (``"left"`` or
            ``"right"``), or ``None`` when a foot is above the scan plane.
    """

    logged: LoggedScan
    beams_on: dict[str, int]
    stage: int
    rear: str | None

    @property
    def scan(self) -> Scan:
        """The scan."""
        return self.logged.scan


def laser_pose(base: BaseState, robot: PowerBot) -> tuple[float, float, float]:
    """The laser's (x, y, yaw) in the world for a base state."""
    offset = robot.transform_laser_to_base
    mounting = (float(offset[0, 3]), float(offset[1, 3]), math.atan2(offset[1, 0], offset[0, 0]))
    return compose((base.x_m, base.y_m, base.yaw_rad), mounting)


def sense_legs(
    scanner: LaserScanner,
    pose: tuple[float, float, float],
    sections: dict[str, LegSection],
    rng: np.random.Generator,
    stamp_s: float,
    clutter: Obstacles | None = None,
) -> tuple[Scan, dict[str, int]]:
    """The sensing step: the laser's scan of the legs' sections (and clutter) from ``pose``.

    Returns:
        The scan, with the sensor's noise, and per leg the number of beams that fell on it.
    """
    parts = [sections["left"].segments, sections["right"].segments]
    segments = np.concatenate(parts)
    true_ranges, hit = scanner.true_ranges(pose, segments, clutter)
    scan = scanner.scan_from_true_ranges(pose, true_ranges, rng, stamp_s=stamp_s)
    n_left = len(parts[0])
    beams_on = {
        "left": int(np.count_nonzero((hit >= 0) & (hit < n_left))),
        "right": int(np.count_nonzero((hit >= n_left) & (hit < len(segments)))),
    }
    return scan, beams_on


def scan_walk(
    walk: GaitTrajectory,
    spec: LaserSpec,
    start: BaseState,
    rng: np.random.Generator,
    *,
    clutter: Obstacles | None = None,
    robot: PowerBot | None = None,
) -> list[WalkScan]:
    """Scan a walk from a robot that starts at ``start`` and keeps its (v, ω).

    Args:
        walk: The pedestrian's ground truth.
        spec: The scanner; one scan every ``1 / rate`` over the walk's duration.
        start: The base's initial pose and its constant (v, ω).
        rng: Source of the sensor noise.
        clutter: Static obstacles.
        robot: The robot (default: the PowerBot).
    """
    robot = robot if robot is not None else PowerBot.load()
    human = HumanModel.for_subject(walk.height_m, walk.mass_kg)
    sectioner = LegSectioner(human)
    scanner = LaserScanner(spec)
    drive = DifferentialDrive(wheel_separation_m=robot.wheel_separation_m)
    duration = float(walk.time_s[-1] - walk.time_s[0])
    count = math.floor(duration * spec.rate_hz + 1e-9)
    base = start
    results = []
    for k in range(count):
        t = walk.time_s[0] + k * spec.scan_time_s
        if k:
            base = drive.step(base, start.v_mps, start.omega_radps, spec.scan_time_s).state
        sections = sectioner.sections(walk.configuration_at(t), robot.laser_height_m)
        pose = laser_pose(base, robot)
        scan, beams_on = sense_legs(scanner, pose, sections, rng, t, clutter)
        # The latest ground-truth sample at or before the scan.
        sample = int(
            np.clip(np.searchsorted(walk.time_s, t, side="right") - 1, 0, len(walk.stage) - 1)
        )
        if sections["left"].is_empty or sections["right"].is_empty:
            rear = None  # a foot above the scan plane: nothing to hide
        else:
            distance = {
                side: float(np.hypot(*(sections[side].centroid - np.array(pose[:2]))))
                for side in SIDES
            }
            rear = "left" if distance["left"] > distance["right"] else "right"
        results.append(WalkScan(LoggedScan(scan, base), beams_on, int(walk.stage[sample]), rear))
    return results


def rear_leg_hidden_fraction(scans: list[WalkScan]) -> dict[int, float]:
    """Per true stage, the fraction of scans in which no beam falls on the rear leg.

    Only scans with both legs in the scan plane count: a foot lifted above it is not hidden
    (see :func:`out_of_plane_fraction`).
    """
    fractions = {}
    for stage in sorted({s.stage for s in scans}):
        hidden = [s.beams_on[s.rear] == 0 for s in scans if s.stage == stage and s.rear is not None]
        if hidden:
            fractions[stage] = float(np.mean(hidden))
    return fractions


def out_of_plane_fraction(scans: list[WalkScan]) -> dict[int, float]:
    """Per true stage, the fraction of scans in which a foot was above the scan plane."""
    fractions = {}
    for stage in sorted({s.stage for s in scans}):
        chosen = [s for s in scans if s.stage == stage]
        fractions[stage] = sum(1 for s in chosen if s.rear is None) / len(chosen)
    return fractions
