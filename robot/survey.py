"""Scanning a recorded walk: the robot stands or drives, the laser cuts the walking legs.

:func:`scan_walk` samples a :class:`~biped.trajectory.GaitTrajectory` at the laser's rate,
cuts both legs at the laser's height (read from the PowerBot URDF), and casts the beams from
the laser's pose on the robot, which follows constant (v, ω) from a start pose. Each result
also says how many beams fell on each leg: zero means the leg was hidden (or out of view).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from biped.gait import SIDES
from biped.model import HumanModel
from biped.section import LegSection, LegSectioner
from biped.trajectory import GaitTrajectory, PlacedWalk
from common.checks import check_in_range
from common.planar import compose
from robot.base import BaseState, DifferentialDrive
from robot.laser import LaserScanner, LaserSpec, Obstacles, Scan
from robot.log import LoggedScan
from robot.model import PowerBot
from world.scene import Scene

__all__ = [
    "BEAM_LABELS",
    "CrowdScan",
    "OdometryNoise",
    "WalkScan",
    "laser_pose",
    "out_of_plane_fraction",
    "rear_leg_hidden_fraction",
    "scan_crowd",
    "scan_walk",
    "sense_labelled",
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
        beam_label: What each beam hit (:data:`BEAM_LABELS`), int8, or ``None``.
    """

    logged: LoggedScan
    beams_on: dict[str, int]
    stage: int
    rear: str | None
    beam_label: np.ndarray | None = None

    @property
    def scan(self) -> Scan:
        """The scan."""
        return self.logged.scan


def laser_pose(base: BaseState, robot: PowerBot) -> tuple[float, float, float]:
    """The laser's (x, y, yaw) in the world for a base state."""
    offset = robot.transform_laser_to_base
    mounting = (float(offset[0, 3]), float(offset[1, 3]), math.atan2(offset[1, 0], offset[0, 0]))
    return compose((base.x_m, base.y_m, base.yaw_rad), mounting)


BEAM_LABELS = {-1: "nothing", 0: "left leg", 1: "right leg", 2: "furniture", 3: "wall"}
"""What a beam hit, by the code :attr:`WalkScan.beam_label` holds: a clutter circle is
furniture and a clutter segment a wall; a scene's items say which they are."""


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
    scan, beams_on, _ = sense_labelled(scanner, pose, sections, rng, stamp_s, clutter)
    return scan, beams_on


def sense_labelled(
    scanner: LaserScanner,
    pose: tuple[float, float, float],
    sections: dict[str, LegSection],
    rng: np.random.Generator,
    stamp_s: float,
    clutter: Obstacles | None = None,
) -> tuple[Scan, dict[str, int], np.ndarray]:
    """:func:`sense_legs`, and what each beam hit (:data:`BEAM_LABELS`, int8)."""
    parts = [sections["left"].segments, sections["right"].segments]
    segments = np.concatenate(parts)
    true_ranges, hit = scanner.true_ranges(pose, segments, clutter)
    scan = scanner.scan_from_true_ranges(pose, true_ranges, rng, stamp_s=stamp_s)
    n_left = len(parts[0])
    beams_on = {
        "left": int(np.count_nonzero((hit >= 0) & (hit < n_left))),
        "right": int(np.count_nonzero((hit >= n_left) & (hit < len(segments)))),
    }
    label = np.full(len(hit), -1, dtype=np.int8)
    label[(hit >= 0) & (hit < n_left)] = 0
    label[(hit >= n_left) & (hit < len(segments))] = 1
    if clutter is not None:
        walls = len(clutter.segments)
        rest = hit - len(segments)
        if isinstance(clutter, Scene):
            item = clutter.owner(
                np.where((rest >= 0) & (rest < walls), rest, -1),
                np.where(rest >= walls, rest - walls, -1),
            )
            kinds = np.array([3 if kind == "wall" else 2 for kind in clutter.kinds], np.int8)
            label[item >= 0] = kinds[item[item >= 0]]
        else:
            label[(rest >= 0) & (rest < walls)] = 3
            label[rest >= walls] = 2
    return scan, beams_on, label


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
        scan, beams_on, label = sense_labelled(scanner, pose, sections, rng, t, clutter)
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
        stage = int(walk.stage[sample])
        results.append(WalkScan(LoggedScan(scan, base), beams_on, stage, rear, label))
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


@dataclass(frozen=True)
class OdometryNoise:
    """How a robot's odometry errs: random walks in the distance and the heading it reads.

    Over a path of length D the errors' σ grow as √D (each stretch of floor adds its own slip),
    so they do not depend on the rate the odometry is read at: per step of length Δd the
    distance read errs by ``distance_m_per_sqrt_m`` √Δd and the heading by
    ``heading_rad_per_sqrt_m`` √Δd, plus ``turn_rad_per_sqrt_rad`` √|Δθ| when turning. The
    defaults (1 cm and 0.6° after a metre) are a differential drive with good encoders.

    Attributes:
        distance_m_per_sqrt_m: [m/√m], in [0, 0.5].
        heading_rad_per_sqrt_m: [rad/√m], in [0, 0.5].
        turn_rad_per_sqrt_rad: [rad/√rad], in [0, 0.5].
    """

    distance_m_per_sqrt_m: float = 0.01
    heading_rad_per_sqrt_m: float = 0.01
    turn_rad_per_sqrt_rad: float = 0.02

    def __post_init__(self) -> None:
        check_in_range("distance_m_per_sqrt_m", self.distance_m_per_sqrt_m, 0.0, 0.5)
        check_in_range("heading_rad_per_sqrt_m", self.heading_rad_per_sqrt_m, 0.0, 0.5)
        check_in_range("turn_rad_per_sqrt_rad", self.turn_rad_per_sqrt_rad, 0.0, 0.5)

    def read(
        self, v_mps: float, omega_radps: float, dt_s: float, rng: np.random.Generator
    ) -> tuple[float, float]:
        """The (v, ω) the odometry reports over a step of ``dt_s`` (two normal draws)."""
        step = abs(v_mps) * dt_s
        turn = abs(omega_radps) * dt_s
        distance = step + self.distance_m_per_sqrt_m * math.sqrt(step) * rng.normal()
        heading_sigma = self.heading_rad_per_sqrt_m * math.sqrt(step)
        heading_sigma += self.turn_rad_per_sqrt_rad * math.sqrt(turn)
        heading = omega_radps * dt_s + heading_sigma * rng.normal()
        return math.copysign(distance, v_mps) / dt_s, heading / dt_s


@dataclass(frozen=True)
class CrowdScan:
    """One scan of several walkers in a scene, with the ground truth of every beam.

    Attributes:
        logged: The scan and the base as the robot knows them: with odometry noise, its
            ``sensor_pose`` and ``base`` drift from the truth (the tf a real robot logs).
        true_base: Where the base really was.
        centres: Each walker's centre (midpoint of the ankles) in the world, shape (P, 2) [m],
            also while it is not in the scene (see :func:`scan_crowd`).
        present: Whether each walker is in the scene at this scan, shape (P,).
        beams_on: Beams whose nearest hit was each walker's left and right leg, shape (P, 2).
        beam_person: Per beam, the walker it hit (-1: none).
        beam_side: Per beam, the leg it hit (0 left, 1 right, -1: none).
        beam_item: Per beam, the scene item it hit (-1: none; see :attr:`world.Scene.kinds`).
    """

    logged: LoggedScan
    true_base: BaseState
    centres: np.ndarray
    present: np.ndarray
    beams_on: np.ndarray
    beam_person: np.ndarray
    beam_side: np.ndarray
    beam_item: np.ndarray

    @property
    def scan(self) -> Scan:
        """The scan."""
        return self.logged.scan


def scan_crowd(
    walks: Sequence[PlacedWalk],
    spec: LaserSpec,
    start: BaseState,
    rng: np.random.Generator,
    *,
    scene: Scene | None = None,
    odometry: OdometryNoise | None = None,
    robot: PowerBot | None = None,
    depart_s: float = 0.0,
) -> list[CrowdScan]:
    """Scan several walkers in a scene from a robot that keeps its (v, ω) from ``start``.

    Scans run from time 0 (or the first walker's start, if earlier) to the last walker's end; a
    walker is in the scene from its start on (it steps in, walks, and stands where it
    stopped), so the scans before the first start show the scene alone. The generator is
    drawn from in the same order whatever is seen: per scan, the odometry's two errors (when
    it is noisy), then the laser's noise and dropouts.

    Args:
        walks: The walkers, each placed in the world and in time.
        spec: The scanner.
        start: The base's initial pose and its constant (v, ω).
        rng: Source of the sensor and odometry noise.
        scene: Walls and furniture (none: an empty floor).
        odometry: The odometry's errors (none: the robot knows where it is).
        robot: The robot (default: the PowerBot).
        depart_s: The robot stands still until this time, then keeps ``start``'s (v, ω) [s].
    """
    if not walks:
        raise ValueError("scan_crowd needs at least one walk")
    robot = robot if robot is not None else PowerBot.load()
    sectioners: dict[tuple[float, float], LegSectioner] = {}
    for placed in walks:
        key = (placed.walk.height_m, placed.walk.mass_kg)
        if key not in sectioners:
            sectioners[key] = LegSectioner(HumanModel.for_subject(*key))
    scanner = LaserScanner(spec)
    drive = DifferentialDrive(wheel_separation_m=robot.wheel_separation_m)
    first = min(0.0, min(p.start_s for p in walks))
    count = math.floor((max(p.end_s for p in walks) - first) * spec.rate_hz + 1e-9)
    standing = BaseState(start.x_m, start.y_m, start.yaw_rad)  # until it departs
    base = believed = standing if depart_s > first else start
    results = []
    for k in range(count):
        t = first + k * spec.scan_time_s
        if k:
            moving = t > depart_s + 1e-9
            v, omega = (start.v_mps, start.omega_radps) if moving else (0.0, 0.0)
            base = drive.step(base, v, omega, spec.scan_time_s).state
            if odometry is not None:
                v, omega = odometry.read(v, omega, spec.scan_time_s, rng)
            believed = drive.step(believed, v, omega, spec.scan_time_s).state
        legs, owner = _crowd_outlines(walks, t, sectioners, robot.laser_height_m)
        true_ranges, hit = scanner.true_ranges(laser_pose(base, robot), legs, scene)
        measured = scanner.measure(true_ranges, rng)
        scan = scanner.scan_from_ranges(laser_pose(believed, robot), measured, stamp_s=t)
        beam_person, beam_side, item, beams_on = _beam_truth(hit, owner, scene, len(walks))
        centres = np.array([placed.centre_at(t) for placed in walks])
        present = np.array([placed.start_s <= t for placed in walks])
        logged = LoggedScan(scan, believed)
        truth = (beams_on, beam_person, beam_side, item)
        results.append(CrowdScan(logged, base, centres, present, *truth))
    return results


def _crowd_outlines(
    walks: Sequence[PlacedWalk],
    t: float,
    sectioners: dict[tuple[float, float], LegSectioner],
    height_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Every present walker's leg outlines at ``t``, and each segment's (walker, side)."""
    parts, owners = [], []
    for index, placed in enumerate(walks):
        if t < placed.start_s:
            continue  # not there yet
        sectioner = sectioners[(placed.walk.height_m, placed.walk.mass_kg)]
        sections = sectioner.sections(placed.configuration_at(t), height_m)
        for side_index, side in enumerate(SIDES):
            parts.append(sections[side].segments)
            owners.append(np.full((len(sections[side].segments), 2), (index, side_index)))
    legs = np.concatenate([np.zeros((0, 2, 2)), *parts])
    owner = np.concatenate([np.zeros((0, 2), dtype=np.int64), *owners]).reshape(-1, 2)
    return legs, owner


def _beam_truth(
    hit: np.ndarray, owner: np.ndarray, scene: Scene | None, walkers: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per beam the walker, side and scene item hit (-1: none), and the beams on each leg.

    ``hit`` indexes the legs' segments first, then the scene's segments, then its circles.
    """
    legs = len(owner)
    on_leg = (hit >= 0) & (hit < legs)
    hit_owner = owner[np.clip(hit, 0, legs - 1)] if legs else np.zeros((len(hit), 2))
    beam_person = np.where(on_leg, hit_owner[:, 0], -1).astype(np.int64)
    beam_side = np.where(on_leg, hit_owner[:, 1], -1).astype(np.int64)
    item = np.full(len(hit), -1, dtype=np.int64)
    if scene is not None:
        segments = len(scene.segments)
        scene_hit = hit - legs
        on_segment = (scene_hit >= 0) & (scene_hit < segments)
        item = scene.owner(
            np.where(on_segment, scene_hit, -1),
            np.where(scene_hit >= segments, scene_hit - segments, -1),
        )
    beams_on = np.zeros((walkers, 2), dtype=np.int64)
    np.add.at(beams_on, (beam_person[on_leg], beam_side[on_leg]), 1)
    return beam_person, beam_side, item, beams_on
