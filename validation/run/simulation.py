"""The closed loop: pedestrian, robot, laser, tracker and controller at the laser's rate.

Each step of :func:`run_encounter`, at the scan times t_k = k / rate:

1. the pedestrian sees the robot (its true pose; it acts on it after its perceptual latency)
   and, if a foot has just landed, decides its next step (the model of the scenario's
   ``pedestrian.model``: :func:`~biped.pedestrian.make_pedestrian`); its whole body is solved
   by placo at t_k; the scenario's other walkers (``walkers - 1``) walk their routes
   (:func:`~validation.run.crowd.encounter_walks`), not reacting;
2. every walker's legs are cut at the laser's height and the scan is cast from the laser's
   pose, with the scene's walls and furniture;
3. the tracker (:class:`~estimation.MultiPersonTracker`) gets the scan — and only the scan;
4. the controller gets every person it tracks (the one nearest the sensor as the
   one-person view), the scan's other returns as static obstacles
   (:func:`~control.obstacles.obstacle_points`), the robot's own state and the goal, and
   commands (v, ω);
5. the separations between the robot's footprint and each walker's leg sections, and the
   scene's items, are measured (a collision is one of them touching the footprint), and the
   base drives (v, ω) within its limits for one scan period.

The run ends at the goal (the robot's turning centre within the controller's goal tolerance),
at a collision (``end`` names what was hit: ``"collision"`` the head-on pedestrian,
``"walker"`` another walker, ``"furniture"`` a wall or a piece of furniture), or at the
scenario's timeout. Everything is recorded in an :class:`EncounterRecord` for metrics,
reports and the replay.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar, cast

import numpy as np

from biped import GaitEvent, HumanModel, LegSection, LegSectioner, SwingCache, Walker
from biped.gait import SIDES
from biped.pedestrian import Pedestrian, PedestrianDecision, RobotSighting, make_pedestrian
from biped.section import sectioner_for
from biped.trajectory import Q_COLUMNS, PlacedWalk
from common.planar import to_frame, to_world
from control import Command, ControlEvent, Controller, Situation, make_controller
from control.obstacles import obstacle_points
from estimation import PedestrianEstimate, TrackerParameters
from estimation.tracker import MultiPersonTracker, nearest_person
from robot import DifferentialDrive, LaserScanner, PowerBot
from robot.base import BaseState
from robot.laser import Scan
from robot.survey import laser_pose
from validation.run.crowd import encounter_walks
from validation.run.scenario import Scenario
from world.scene import Scene

__all__ = [
    "FAR_M",
    "RECORD_SCHEMA_VERSION",
    "EncounterRecord",
    "empty_run_time_s",
    "footprint_separation",
    "load_record",
    "run_encounter",
]

FAR_M = 2.0
"""Beyond this from the footprint's circumcircle, separations are taken from the centroids."""

Progress = Callable[[float, float], None]
"""``progress(simulated_s, timeout_s)``."""


def footprint_separation(
    footprint_in_robot: np.ndarray, base: BaseState, sections: dict[str, LegSection]
) -> float:
    """Distance from the robot's footprint to the nearest leg section [m]; 0 when they touch.

    The footprint is the chassis rectangle (its corners in the robot's frame); the legs are
    the closed outlines of their sections. A section point inside the rectangle, or a corner
    of the rectangle inside a section (crossing number over the outline's segments), is
    contact. Otherwise the distance is the nearest outline point's to the rectangle (the
    outlines' segments are a few millimetres long, so their end points suffice).
    """
    segments = [s.segments for s in sections.values() if not s.is_empty]
    if not segments:
        return math.inf
    centroids = np.array([s.centroid for s in sections.values() if not s.is_empty])
    reach = float(np.abs(footprint_in_robot).max() * math.sqrt(2))
    nearest = float(np.hypot(*(centroids - np.array([base.x_m, base.y_m])).T).min())
    if nearest > reach + FAR_M:
        # Far away only the proxemic zones' edges matter, and none is this far: the centroids'
        # distance to the footprint's circumcircle is within a leg's radius of the true one.
        return nearest - reach
    points_world = np.concatenate(segments)[:, 0, :]
    pose = (base.x_m, base.y_m, base.yaw_rad)
    local = to_frame(pose, points_world)
    low, high = footprint_in_robot.min(axis=0), footprint_in_robot.max(axis=0)
    outside = np.maximum(np.maximum(low - local, local - high), 0.0)
    distance = float(np.sqrt((outside**2).sum(axis=1)).min())
    if distance == 0.0:
        return 0.0
    corners = to_world(pose, footprint_in_robot)
    all_segments = np.concatenate(segments)
    a, b = all_segments[:, 0, :], all_segments[:, 1, :]
    for corner in corners:
        crosses = (a[:, 1] > corner[1]) != (b[:, 1] > corner[1])
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = a[:, 0] + (corner[1] - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        if np.count_nonzero(crosses & (x_cross > corner[0])) % 2 == 1:
            return 0.0
    return distance


@dataclass
class EncounterRecord:
    """Everything one closed-loop run did, scan by scan (n scans).

    Attributes:
        scenario: The set-up.
        controller: The controller's name.
        seed: The run's seed.
        time_s: Scan times (n,) [s].
        robot: Base state per scan (n, 5): x, y, yaw [m, m, rad], v, ω [m/s, rad/s].
        command: Commanded (v, ω) per scan (n, 2).
        q: The pedestrian's configuration per scan (n, nq) in the world.
        laser_pose: The laser's (x, y, yaw) per scan (n, 3).
        ranges: The scans' ranges (n, beams) [m].
        section_centroid: True leg section centroids (n, 2, 2), left then right [m] (NaN
            when a foot is above the plane).
        estimate_position: Estimated leg positions (n, 2, 2) [m], NaN without a track.
        estimate_hidden: Estimated legs hidden (n, 2).
        estimate_stage: The tracker's stage per scan (n,), -1 without a track.
        estimated_landings: (time [s], side, reported [s]) of each landing the tracker
            detected: when it dates the landing, and the scan at which it reported it.
        separation_m: Footprint to the pedestrian's nearest leg section per scan (n,) [m].
        others_q: The other walkers' configurations per scan (n, walkers - 1, nq).
        others_centroid: Their leg section centroids (n, walkers - 1, 2, 2) [m].
        others_separation_m: Footprint to the nearest of their leg sections (n,) [m] (inf
            without other walkers).
        scene_separation_m: Footprint to the nearest wall or furniture (n,) [m] (inf in an
            empty scene).
        others: The other walkers' subjects and places: per walker a mapping with
            ``route``, ``height_m``, ``mass_kg``, ``pose`` and ``start_s``.
        scene: The scene's walls and furniture.
        mode: The controller's mode per scan (n,), where it has one.
        events: The pedestrian's true gait events.
        decisions: The pedestrian's decisions, one per landing.
        control_events: The controller's events (turn starts, recoveries, ...).
        footprint_m: The robot's footprint corners in its own frame (4, 2) [m].
        goal_xy: The robot's goal [m].
        end: Why the run ended: ``"goal"``, ``"collision"`` (with the pedestrian),
            ``"walker"`` (another walker), ``"furniture"`` (a wall or furniture) or
            ``"timeout"``.
        wall_s: Wall time of the run [s].
        estimator: What estimated the persons: ``"tracker"`` (from the scans) or
            ``"oracle"`` (:mod:`validation.run.oracle`; its delay in the name,
            ``"oracle+0.05s"``).
    """

    scenario: Scenario
    controller: str
    seed: int
    time_s: np.ndarray
    robot: np.ndarray
    command: np.ndarray
    q: np.ndarray
    laser_pose: np.ndarray
    ranges: np.ndarray
    section_centroid: np.ndarray
    estimate_position: np.ndarray
    estimate_hidden: np.ndarray
    estimate_stage: np.ndarray
    estimated_landings: list[tuple[float, str, float]]
    separation_m: np.ndarray
    mode: list[str]
    events: list[GaitEvent]
    decisions: list[PedestrianDecision]
    control_events: list[ControlEvent]
    footprint_m: np.ndarray
    goal_xy: np.ndarray
    end: str
    wall_s: float
    timings: dict[str, float] = field(default_factory=dict)
    estimator: str = "tracker"
    others_q: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))
    others_centroid: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2, 2)))
    others_separation_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    scene_separation_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    others: list[dict[str, object]] = field(default_factory=list)
    scene: Scene = field(default_factory=lambda: Scene("empty"))

    def save(self, folder: str | Path) -> tuple[Path, Path]:
        """Write ``run.parquet`` (one row per scan) and ``run.json`` (the rest) to ``folder``.

        What differs between two equal runs — the wall-clock times — goes to ``timing.json``
        beside them, so that equal runs give equal ``run.parquet`` and ``run.json``. Each file
        is written to a temporary name, then renamed.
        """
        return _save_record(self, Path(folder))

    @property
    def duration_s(self) -> float:
        """Simulated time [s]."""
        return float(self.time_s[-1] - self.time_s[0]) if len(self.time_s) else 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.duration_s / self.wall_s if self.wall_s > 0 else math.inf


class _Recorder:
    """The closed loop's rows, scan by scan, and the record they make at the end."""

    _COLUMNS = (
        "time", "robot", "command", "q", "laser", "ranges", "centroid", "est", "hidden", "stage",
        "separation", "others_q", "others_centroid", "others_separation", "scene_separation",
    )  # fmt: skip

    def __init__(self) -> None:
        self.rows: dict[str, list[np.ndarray]] = {k: [] for k in self._COLUMNS}
        self.modes: list[str] = []
        self.landings: list[tuple[float, str, float]] = []

    def add(
        self,
        t: float,
        base: BaseState,
        command: Command,
        q: np.ndarray,
        pose: tuple[float, float, float],
        scan: Scan,
        sections: dict[str, LegSection],
        estimate: PedestrianEstimate | None,
        separation: float,
        mode: str,
    ) -> None:
        """One scan's row."""
        rows = self.rows
        rows["time"].append(np.array(t))
        rows["robot"].append(
            np.array([base.x_m, base.y_m, base.yaw_rad, base.v_mps, base.omega_radps])
        )
        rows["command"].append(np.array([command.v_mps, command.omega_radps]))
        rows["q"].append(q)
        rows["laser"].append(np.array(pose))
        rows["ranges"].append(scan.ranges)
        rows["centroid"].append(np.array([sections["left"].centroid, sections["right"].centroid]))
        if estimate is None:
            rows["est"].append(np.full((2, 2), np.nan))
            rows["hidden"].append(np.array([True, True]))
            rows["stage"].append(np.array(-1))
        else:
            rows["est"].append(
                np.array([estimate.legs["left"].position, estimate.legs["right"].position])
            )
            rows["hidden"].append(
                np.array([estimate.legs["left"].hidden, estimate.legs["right"].hidden])
            )
            rows["stage"].append(np.array(estimate.stage.stage))
            if estimate.stage.landing is not None:
                landing = estimate.stage.landing
                self.landings.append((landing.time_s, landing.side, t))
        rows["separation"].append(np.array(separation))
        self.modes.append(mode)

    def add_others(
        self,
        q: list[np.ndarray],
        sections: list[dict[str, LegSection]],
        separation: float,
        scene_separation: float,
        nq: int,
    ) -> None:
        """The other walkers' part of one scan's row."""
        rows = self.rows
        rows["others_q"].append(np.array(q).reshape(len(q), nq))
        rows["others_centroid"].append(
            np.array([[s[side].centroid for side in SIDES] for s in sections]).reshape(-1, 2, 2)
        )
        rows["others_separation"].append(np.array(separation))
        rows["scene_separation"].append(np.array(scene_separation))

    def record(
        self,
        scenario: Scenario,
        control: Controller,
        seed: int,
        pedestrian: Pedestrian,
        bot: PowerBot,
        end: str,
        wall_s: float,
        timing: dict[str, float],
        crowd: _Crowd,
    ) -> EncounterRecord:
        """The run's record: the rows as arrays, and what the run's parts logged."""
        rows = self.rows
        last_s = rows["time"][-1]
        return EncounterRecord(
            scenario=scenario,
            controller=control.name,
            seed=seed,
            time_s=np.array(rows["time"], dtype=float),
            robot=np.array(rows["robot"]),
            command=np.array(rows["command"]),
            q=np.array(rows["q"]),
            laser_pose=np.array(rows["laser"]),
            ranges=np.array(rows["ranges"]),
            section_centroid=np.array(rows["centroid"]),
            estimate_position=np.array(rows["est"]),
            estimate_hidden=np.array(rows["hidden"]),
            estimate_stage=np.array(rows["stage"], dtype=int),
            estimated_landings=self.landings,
            separation_m=np.array(rows["separation"], dtype=float),
            mode=self.modes,
            events=[e for e in pedestrian.walk.events if e.time_s <= last_s],
            decisions=list(pedestrian.decisions),
            control_events=list(control.events),
            footprint_m=np.array(bot.footprint_m),
            goal_xy=scenario.goal_xy,
            end=end,
            wall_s=wall_s,
            timings={key: value / len(rows["time"]) for key, value in timing.items()},
            others_q=np.array(rows["others_q"]),
            others_centroid=np.array(rows["others_centroid"]),
            others_separation_m=np.array(rows["others_separation"], dtype=float),
            scene_separation_m=np.array(rows["scene_separation"], dtype=float),
            others=crowd.describe(),
            scene=crowd.scene,
        )


_SECTIONS: dict[tuple[int, float, float], tuple[np.ndarray, dict[str, LegSection]]] = {}
"""The other walkers' configurations and sections by (walk, time, height): their walks are
kept for the process (:func:`~validation.run.crowd.encounter_walks`), so their ids are
stable."""
_SECTIONS_KEPT = 100_000
"""At most this many (≈ 40 walks of 15 s at 75 Hz; an entry pickles to ~7 kB); then they are
dropped."""


@dataclass
class _Crowd:
    """The scene and the walkers beside the pedestrian, with their leg cutters."""

    scene: Scene
    walks: list[PlacedWalk]
    routes: list[str]
    sectioners: list[LegSectioner]

    @classmethod
    def build(
        cls, scenario: Scenario, cache: SwingCache | None, rng: np.random.Generator
    ) -> _Crowd:
        from validation.run.crowd import ENCOUNTER_ROUTES

        walks = encounter_walks(scenario.scene, scenario.walkers, rng, cache=cache)
        routes = ENCOUNTER_ROUTES.get(scenario.scene, ENCOUNTER_ROUTES["empty"])
        sectioners = [subject(w.walk.height_m, w.walk.mass_kg)[1] for w in walks]
        return cls(scenario.scene_model(), walks, [r.name for r in routes], sectioners)

    def at(self, t: float, height_m: float) -> tuple[list[np.ndarray], list[dict[str, LegSection]]]:
        """Each walker's configuration and leg sections at ``t``.

        They do not depend on the robot, so they are kept for the next run with the same
        walkers (:data:`_SECTIONS`: an evaluation runs every controller on the same ones).
        """
        qs, sections = [], []
        for placed, cut in zip(self.walks, self.sectioners, strict=True):
            key = (id(placed), t, height_m)
            if key not in _SECTIONS:
                if len(_SECTIONS) >= _SECTIONS_KEPT:
                    _SECTIONS.clear()
                q = placed.configuration_at(t)
                _SECTIONS[key] = (q, cut.sections(q, height_m))
            q, cut_sections = _SECTIONS[key]
            qs.append(q)
            sections.append(cut_sections)
        return qs, sections

    def describe(self) -> list[dict[str, object]]:
        """Each walker's route, subject and place (for the record)."""
        return [
            {
                "route": route,
                "height_m": placed.walk.height_m,
                "mass_kg": placed.walk.mass_kg,
                "pose": list(placed.pose),
                "start_s": placed.start_s,
            }
            for route, placed in zip(self.routes, self.walks, strict=False)
        ]


def _pedestrian(
    scenario: Scenario, bot: PowerBot, cache: SwingCache | None, rng: np.random.Generator
) -> tuple[Pedestrian, LegSectioner]:
    """The scenario's pedestrian, and the cutter of its legs at the laser's height."""
    human, sectioner = subject(scenario.height_m, scenario.mass_kg)
    walker = Walker(
        human, scenario.gait(), cache=cache, rate_hz=100.0, section_height_m=bot.laser_height_m
    )
    start_xy, heading = scenario.pedestrian_start
    pedestrian = make_pedestrian(
        walker, scenario.pedestrian, rng, origin_xy=tuple(start_xy), heading_rad=heading
    )
    return pedestrian, sectioner


@functools.lru_cache(maxsize=8)
def subject(height_m: float, mass_kg: float) -> tuple[HumanModel, LegSectioner]:
    """A subject's model and the cutter of its legs, built once per process.

    An evaluation runs every controller on each trial's walker: the model (0.1 s) and the
    cutter's tables (0.1 s) do not change during a run, and what they keep between calls is
    scratch that every call overwrites first, so a run gives the same bytes with a warm cache.
    """
    human = HumanModel.for_subject(height_m, mass_kg)
    return human, sectioner_for(human)


def run_encounter(
    scenario: Scenario,
    controller: Controller | str = "guidance",
    *,
    seed: int = 0,
    cache: SwingCache | None = None,
    tracker_parameters: TrackerParameters | None = None,
    progress: Progress | None = None,
    estimator: str = "tracker",
    oracle_delay_s: float = 0.0,
) -> EncounterRecord:
    """Run one encounter in closed loop (see the module's docstring).

    Args:
        scenario: The set-up.
        controller: A controller, or a name from :data:`control.CONTROLLERS`.
        seed: Seeds the pedestrian's choices and the sensor noise (two independent streams).
        cache: Swing solutions (shared between runs: most swings repeat).
        tracker_parameters: The tracker's parameters (default: the seed's filter).
        progress: Reports the simulated time now and then.
        estimator: ``"tracker"`` (the scans, as a robot has them) or ``"oracle"`` (the true
            legs, stages and landings, from past events only: :mod:`validation.run.oracle`).
        oracle_delay_s: How late the oracle learns of each gait event [s].

    Raises:
        ValueError: For an unknown estimator, or a delay out of [0, 1] s.
    """
    from validation.run.oracle import ESTIMATORS, OracleEstimator, WalkerTruth

    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    oracle = OracleEstimator(oracle_delay_s) if estimator == "oracle" else None
    started = _time.perf_counter()
    control = make_controller(controller) if isinstance(controller, str) else controller
    control.reset()
    # A third stream for the other walkers leaves the first two as they were without them.
    streams = np.random.SeedSequence(seed).spawn(3)
    pedestrian_rng, sensor_rng, crowd_rng = (np.random.default_rng(s) for s in streams)
    bot = PowerBot.load()
    pedestrian, sectioner = _pedestrian(scenario, bot, cache, pedestrian_rng)
    crowd = _Crowd.build(scenario, cache, crowd_rng)
    clutter = crowd.scene if crowd.scene.items else None
    spec = scenario.laser_spec()
    scanner = LaserScanner(spec)
    tracker = MultiPersonTracker(tracker_parameters)
    crowd_events = [
        tuple(GaitEvent(e.time_s + placed.start_s, e.side, e.kind) for e in placed.walk.events)
        for placed in crowd.walks
    ]
    drive = DifferentialDrive(control.cruise.limits, wheel_separation_m=bot.wheel_separation_m)
    goal = scenario.goal_xy
    base = BaseState()
    dt = spec.scan_time_s
    steps = math.floor(scenario.timeout_s / dt) + 1
    recorder = _Recorder()
    end = "timeout"
    timing = {"pedestrian": 0.0, "laser": 0.0, "tracker": 0.0, "controller": 0.0}
    for k in range(steps):
        t = k * dt
        clock = _time.perf_counter()
        velocity = np.array([math.cos(base.yaw_rad), math.sin(base.yaw_rad)]) * base.v_mps
        xy = np.array([base.x_m, base.y_m])
        pedestrian.see(RobotSighting(t, xy, velocity, base.omega_radps))
        q = pedestrian.configuration(t)
        sections = sectioner.sections(q, bot.laser_height_m)
        others_q, others = crowd.at(t, bot.laser_height_m)
        timing["pedestrian"] += _time.perf_counter() - clock
        clock = _time.perf_counter()
        pose = laser_pose(base, bot)
        legs = [sections[side].segments for side in SIDES]
        legs += [cut[side].segments for cut in others for side in SIDES]
        true_ranges, _ = scanner.true_ranges(pose, np.concatenate(legs), clutter)
        scan = scanner.scan_from_true_ranges(pose, true_ranges, sensor_rng, stamp_s=t)
        timing["laser"] += _time.perf_counter() - clock
        clock = _time.perf_counter()
        if oracle is None:
            estimates = tracker.step(scan)
        else:
            truths = [WalkerTruth(1, sections, tuple(pedestrian.walk.events))]
            truths += [
                WalkerTruth(2 + i, cut, events)
                for i, (cut, events) in enumerate(zip(others, crowd_events, strict=True))
            ]
            estimates = oracle.step(t, truths)
        timing["tracker"] += _time.perf_counter() - clock
        clock = _time.perf_counter()
        nearest = nearest_person(estimates, scan.sensor_pose[:2])
        obstacles = obstacle_points(scan, estimates)
        situation = Situation(t, base, goal, nearest, tuple(estimates), obstacles)
        command = control.command(situation)
        timing["controller"] += _time.perf_counter() - clock
        separation = footprint_separation(bot.footprint_m, base, sections)
        others_separation = min(
            (footprint_separation(bot.footprint_m, base, cut) for cut in others), default=math.inf
        )
        scene_separation = (
            crowd.scene.polygon_clearance(
                to_world((base.x_m, base.y_m, base.yaw_rad), bot.footprint_m)
            )
            if clutter is not None
            else math.inf
        )
        estimate = nearest if not crowd.walks else _estimate_of(estimates, sections)
        recorder.add(
            t, base, command, q, pose, scan, sections, estimate, separation, str(control.mode)
        )
        recorder.add_others(others_q, others, others_separation, scene_separation, len(q))
        if progress is not None and k % 75 == 0:
            progress(t, scenario.timeout_s)
        if separation == 0.0 or others_separation == 0.0 or scene_separation == 0.0:
            end = (
                "collision" if separation == 0.0 else "walker" if others_separation == 0.0
                else "furniture"
            )  # fmt: skip
            break
        if control.cruise.goal_reached(situation):
            end = "goal"
            break
        base = drive.step(base, command.v_mps, command.omega_radps, dt).state
    wall = _time.perf_counter() - started
    record = recorder.record(scenario, control, seed, pedestrian, bot, end, wall, timing, crowd)
    if oracle is None:
        return record
    name = "oracle" if oracle_delay_s == 0.0 else f"oracle+{oracle_delay_s:g}s"
    return dataclasses.replace(record, estimator=name)


_EMPTY_RUNS: dict[tuple[str, str], float] = {}


def empty_run_time_s(scenario: Scenario, controller: str) -> float:
    """When the robot reaches its goal with no one about [s] (NaN: it does not in time).

    The run of :func:`run_encounter` without the walkers: the same robot, goal, scene, laser
    (noise-free) and tracker, the controller named; a walker's cost to the robot is its time
    to goal over this one. Kept per process by scenario and controller (it depends on
    neither the walker nor the seed).
    """
    spec = dataclasses.replace(scenario.laser_spec(), noise_sigma_m=0.0)
    goal = tuple(float(v) for v in scenario.goal_xy)
    key = (repr((goal, scenario.scene, spec, scenario.timeout_s)), controller)
    if key in _EMPTY_RUNS:
        return _EMPTY_RUNS[key]
    control = make_controller(controller)
    control.reset()
    bot = PowerBot.load()
    scene = scenario.scene_model()
    clutter = scene if scene.items else None
    scanner = LaserScanner(spec)
    tracker = MultiPersonTracker()
    drive = DifferentialDrive(control.cruise.limits, wheel_separation_m=bot.wheel_separation_m)
    base, dt, reached = BaseState(), spec.scan_time_s, math.nan
    no_legs = np.zeros((0, 2, 2))
    quiet = np.random.default_rng(0)  # noise-free: never drawn from
    for k in range(math.floor(scenario.timeout_s / dt) + 1):
        t = k * dt
        pose = laser_pose(base, bot)
        true_ranges, _ = scanner.true_ranges(pose, no_legs, clutter)
        scan = scanner.scan_from_true_ranges(pose, true_ranges, quiet, stamp_s=t)
        estimates = tracker.step(scan)
        nearest = nearest_person(estimates, scan.sensor_pose[:2])
        situation = Situation(
            t, base, scenario.goal_xy, nearest, tuple(estimates), obstacle_points(scan, estimates)
        )
        command = control.command(situation)
        if control.cruise.goal_reached(situation):
            reached = t
            break
        base = drive.step(base, command.v_mps, command.omega_radps, dt).state
    _EMPTY_RUNS[key] = reached
    return reached


ESTIMATE_OF_M = 1.0
"""With other walkers about, the record's estimate is the track nearest the pedestrian's
true legs, if it is this close [m]."""


def _estimate_of(
    estimates: list[PedestrianEstimate], sections: dict[str, LegSection]
) -> PedestrianEstimate | None:
    """The tracker's person nearest the pedestrian's legs (for the record, not the controller)."""
    centroids = [s.centroid for s in sections.values() if not s.is_empty]
    if not estimates or not centroids:
        return None
    truth = np.mean(centroids, axis=0)
    best = min(estimates, key=lambda e: (float(np.hypot(*(e.body_position - truth))), e.person_id))
    return best if float(np.hypot(*(best.body_position - truth))) <= ESTIMATE_OF_M else None


_Event = TypeVar("_Event", GaitEvent, PedestrianDecision, ControlEvent)

RECORD_SCHEMA_VERSION = 5
"""Version of the files :meth:`EncounterRecord.save` writes (5: every array's entries are
named columns — ``q_*`` as in a gait file, ``section_<side>_<axis>_m``, ``walker_<k>_*`` for
the other walkers —, the Parquet file carries its provenance, and the JSON files are strict,
``null`` for NaN; 4: the wall-clock times moved
to timing.json, the time column is ``t_s``)."""

_COLUMNS = {
    "robot": ("robot_x_m", "robot_y_m", "robot_yaw_rad", "robot_v_mps", "robot_omega_radps"),
    "command": ("command_v_mps", "command_omega_radps"),
    "laser_pose": ("laser_x_m", "laser_y_m", "laser_yaw_rad"),
    "q": Q_COLUMNS,
    "section_centroid": tuple(f"section_{s}_{a}_m" for s in SIDES for a in "xy"),
    "estimate_position": tuple(f"estimate_{s}_{a}_m" for s in SIDES for a in "xy"),
    "estimate_hidden": tuple(f"estimate_{s}_hidden" for s in SIDES),
}
"""Arrays stored one column per entry (in C order of the entry's shape), the unit in each
name."""

_SCALARS = (
    ("time_s", "t_s"),  # every pedlab table names its time column t_s
    ("estimate_stage", "estimate_stage"),
    ("separation_m", "separation_m"),
    ("others_separation_m", "others_separation_m"),
    ("scene_separation_m", "scene_separation_m"),
)


def _others_columns(walkers: int) -> dict[str, tuple[str, ...]]:
    """The other walkers' columns, ``walker_2_*`` on (walker 1 is the pedestrian)."""
    q = tuple(f"walker_{k + 2}_{name}" for k in range(walkers) for name in Q_COLUMNS)
    legs = _COLUMNS["section_centroid"]
    sections = tuple(f"walker_{k + 2}_{name}" for k in range(walkers) for name in legs)
    return {"others_q": q, "others_centroid": sections}


def _save_record(record: EncounterRecord, folder: Path) -> tuple[Path, Path]:
    import dataclasses
    import io
    import json

    import pyarrow as pa
    import pyarrow.parquet as pq

    from common.files import pedlab_version, strict_json, write_atomic

    n = len(record.time_s)
    columns: dict[str, object] = {}
    for attribute, name in _SCALARS:
        columns[name] = pa.array(np.asarray(getattr(record, attribute)))
    beams = pa.field(
        "ranges_m",
        pa.list_(pa.float32()),
        metadata={"entries": "beam k at angle_min_rad + k * angle_increment_rad (run.json)"},
    )
    columns["ranges_m"] = pa.array(list(np.asarray(record.ranges, dtype=np.float32)), beams.type)
    named = {**_COLUMNS, **_others_columns(len(record.others))}
    for attribute, names in named.items():
        values = np.asarray(getattr(record, attribute)).reshape(n, len(names))
        for index, name in enumerate(names):
            columns[name] = pa.array(values[:, index])
    columns["mode"] = pa.array(record.mode, type=pa.string())
    spec = record.scenario.laser_spec()
    provenance = {
        "kind": "encounter run",
        "schema_version": RECORD_SCHEMA_VERSION,
        "pedlab_version": pedlab_version(),
        "frame": "world",
        "laser": dataclasses.asdict(spec),
        "controller": record.controller,
        "seed": record.seed,
    }
    table = pa.table(columns).replace_schema_metadata(
        {"pedlab": json.dumps(provenance, sort_keys=True)}
    )
    table = table.cast(table.schema.set(table.schema.get_field_index("ranges_m"), beams))
    buffer = io.BytesIO()
    pq.write_table(table, buffer)
    meta = {
        "schema_version": RECORD_SCHEMA_VERSION,
        "pedlab_version": pedlab_version(),
        "scenario": record.scenario.to_dict(),
        "controller": record.controller,
        "estimator": record.estimator,
        "seed": record.seed,
        "end": record.end,
        "goal_xy": record.goal_xy.tolist(),
        "footprint_m": record.footprint_m.tolist(),
        "laser": provenance["laser"],
        "estimated_landings": [list(landing) for landing in record.estimated_landings],
        "events": [dataclasses.asdict(e) for e in record.events],
        "decisions": [dataclasses.asdict(d) for d in record.decisions],
        "control_events": [dataclasses.asdict(e) for e in record.control_events],
        "others": record.others,
        "scene": record.scene.to_toml(),
    }
    folder.mkdir(parents=True, exist_ok=True)
    run = write_atomic(folder / "run.parquet", buffer.getvalue())
    info = write_atomic(folder / "run.json", strict_json(meta))
    clock = {"wall_s": record.wall_s, "timings": record.timings}
    write_atomic(folder / "timing.json", strict_json(clock))
    return run, info


def _number(value: object) -> float:
    """A float of a strict JSON file, where ``null`` stood for NaN or an infinity."""
    return math.nan if value is None else float(cast(float, value))


def _from_json(kind: type[_Event], values: dict[str, Any]) -> _Event:
    """A record's event from its strict JSON: a ``null`` float field is NaN again."""
    import dataclasses

    floats = {f.name for f in dataclasses.fields(kind) if f.type in ("float", float)}
    read: dict[str, Any] = {k: _number(v) if k in floats else v for k, v in values.items()}
    return kind(**read)


def load_record(folder: str | Path) -> EncounterRecord:
    """Read a run written by :meth:`EncounterRecord.save`.

    Raises:
        FileNotFoundError: If ``folder`` has no ``run.json`` / ``run.parquet``.
        ValueError: If the files are of another schema version.
    """
    import json

    import pyarrow.parquet as pq

    folder = Path(folder)
    clock: dict[str, Any] = {"wall_s": math.nan, "timings": {}}
    if (folder / "timing.json").is_file():  # the wall clock, absent in a copied record
        with contextlib.suppress(json.JSONDecodeError):
            clock = json.loads((folder / "timing.json").read_text())
    try:
        meta = json.loads((folder / "run.json").read_text())
    except json.JSONDecodeError as err:
        raise ValueError(
            f"{folder / 'run.json'} is not JSON ({err}): re-run the encounter"
        ) from err
    if not isinstance(meta, dict) or meta.get("schema_version") != RECORD_SCHEMA_VERSION:
        raise ValueError(
            f"{folder / 'run.json'} has schema version "
            f"{meta.get('schema_version') if isinstance(meta, dict) else None!r}; "
            f"this pedlab reads version {RECORD_SCHEMA_VERSION}: re-run the encounter"
        )
    try:
        table = pq.read_table(folder / "run.parquet")
        n = table.num_rows
        arrays: dict[str, np.ndarray] = {}
        for attribute, name in _SCALARS:
            arrays[attribute] = table.column(name).to_numpy()
        beams = table.column("ranges_m").to_pylist()
        arrays["ranges"] = np.array(beams, dtype=np.float32).reshape(n, -1)
        walkers = len(meta["others"])
        shapes = {
            "section_centroid": (2, 2), "estimate_position": (2, 2), "estimate_hidden": (2,),
            "others_q": (walkers, len(Q_COLUMNS)), "others_centroid": (walkers, 2, 2),
        }  # fmt: skip
        for attribute, names in {**_COLUMNS, **_others_columns(walkers)}.items():
            stacked = [table.column(name).to_numpy() for name in names]
            entries = np.column_stack(stacked) if stacked else np.zeros((n, 0))
            arrays[attribute] = entries.reshape((n, *shapes.get(attribute, (len(names),))))
        return EncounterRecord(
            scenario=Scenario.from_dict(meta["scenario"]),
            controller=meta["controller"],
            estimator=str(meta.get("estimator", "tracker")),
            seed=int(meta["seed"]),
            estimated_landings=[
                (float(t), str(side), float(reported))
                for t, side, reported in meta["estimated_landings"]
            ],
            mode=[str(m) for m in table.column("mode").to_pylist()],
            events=[_from_json(GaitEvent, e) for e in meta["events"]],
            decisions=[_from_json(PedestrianDecision, d) for d in meta["decisions"]],
            control_events=[_from_json(ControlEvent, e) for e in meta["control_events"]],
            footprint_m=np.array(meta["footprint_m"]),
            goal_xy=np.array(meta["goal_xy"]),
            end=str(meta["end"]),
            wall_s=_number(clock.get("wall_s")),
            timings={k: _number(v) for k, v in dict(clock.get("timings", {})).items()},
            others=list(meta["others"]),
            scene=Scene.from_text(meta["scene"], folder / "run.json"),
            **arrays,
        )
    except (KeyError, TypeError, ValueError) as err:
        raise ValueError(
            f"{folder} does not hold a complete encounter record ({err!r}): re-run the encounter"
        ) from err
