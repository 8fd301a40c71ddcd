"""``pedlab bench``: how fast pedlab's pieces run, as ratios to a named peer and to real time.

Benchmarks are measured here, never asserted in tests. Most cases time their work with
:func:`time.perf_counter` over repeated calls on one core and report the best of several
rounds (the least disturbed by the rest of the machine), with the peer measured in the same
run; the walker's IK and ground-truth figures are the means over one walk's frames.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from biped.dynamics import CasadiDynamics
from biped.gait import SIDES, GaitParameters
from biped.model import HumanModel
from biped.section import LegSectioner
from biped.swing import (
    SegmentParameters,
    SwingCache,
    SwingSpec,
    build_swing_problem,
    solve_swing,
)
from biped.walk import Walker
from common.kernels import numpy_reference
from robot.laser import Clutter, LaserScanner, LaserSpec, Scan
from robot.model import PowerBot

if TYPE_CHECKING:
    from estimation.tracker import PedestrianEstimate
    from validation.run.simulation import EncounterRecord

__all__ = ["BenchResult", "format_results", "run_benchmarks"]

NUMPY_PEER = "its numpy form"
"""The peer of a compiled hot path: the numpy form it is checked against, timed in the same run
(:func:`common.kernels.numpy_reference`), so each ratio is the speed-up of compiling it."""
SAME_RESULT = "the same result"


@dataclass(frozen=True)
class BenchResult:
    """One benchmark figure.

    Attributes:
        name: What was timed.
        seconds: Best time of one call [s].
        peer: The reference it is compared with (``""`` for none).
        peer_seconds: The peer's best time of one call [s], or ``nan``.
        note: What the ratio means or the budget it is held to.
    """

    name: str
    seconds: float
    peer: str = ""
    peer_seconds: float = float("nan")
    note: str = ""

    @property
    def ratio_to_peer(self) -> float:
        """``seconds / peer_seconds``: above 1 means slower than the peer [-]."""
        return self.seconds / self.peer_seconds


def best_time(call: Callable[[], object], *, repeat: int = 5, number: int | None = None) -> float:
    """Best per-call time [s] of ``call`` over ``repeat`` rounds of ``number`` calls.

    With ``number=None`` the round size is chosen so a round lasts about 0.1 s.
    """
    if number is None:
        start = time.perf_counter()
        call()
        once = max(time.perf_counter() - start, 1e-7)
        number = max(1, int(0.1 / once))
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            call()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def run_benchmarks() -> list[BenchResult]:
    """Run every benchmark and return its figures."""
    results = [
        BenchResult(
            "HumanModel.for_subject (build, 1.75 m)",
            best_time(lambda: HumanModel.for_subject(1.75, 70.0), repeat=3, number=1),
            note="once per subject",
        )
    ]
    human = HumanModel.for_subject(1.75, 70.0)
    _warm_kernels(human)
    model, data = human.model, human.model.createData()
    dynamics = CasadiDynamics(model)
    rng = np.random.default_rng(0)
    q = human.neutral_configuration()
    q[7:] = rng.uniform(model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
    for name, ours, peer_name, peer in (
        (
            "CasADi RNEA, lower body (18 dof)",
            lambda: dynamics.function("rnea")(q, v, a),
            "pinocchio.rnea",
            lambda: pin.rnea(model, data, q, v, a),
        ),
        (
            "CasADi mass matrix, lower body",
            lambda: dynamics.function("mass_matrix")(q),
            "pinocchio.crba",
            lambda: pin.crba(model, data, q),
        ),
        (
            "CasADi ABA, lower body",
            lambda: dynamics.function("forward_dynamics")(q, v, a),
            "pinocchio.aba",
            lambda: pin.aba(model, data, q, v, a),
        ),
    ):
        ours()  # build the compiled function before timing
        results.append(
            BenchResult(
                name,
                best_time(ours),
                peer=peer_name,
                peer_seconds=best_time(peer),
                note="CasADi's virtual machine against pinocchio's C++",
            )
        )
    results.extend(_gait_benchmarks(human))
    results.extend(_laser_benchmarks(human))
    results.extend(_estimator_benchmarks(human))
    results.extend(_crowd_benchmarks(human))
    results.extend(_closed_loop_benchmarks())
    return results


def _warm_kernels(human: HumanModel) -> None:
    """Load every compiled kernel once (numba's import and its on-disk cache: about 1 s)."""
    from estimation.tracker import MultiPersonTracker

    q = human.neutral_configuration()
    sections = LegSectioner(human).sections(q, 0.1)
    scanner = LaserScanner(LaserSpec.preset("sick-lms200-1deg"))
    segments = np.concatenate([sections["left"].segments, sections["right"].segments])
    scan = scanner.scan((2.0, 0.0, np.pi), segments, np.random.default_rng(0))
    tracker = MultiPersonTracker()
    for k in range(3):
        tracker.step(dataclasses.replace(scan, stamp_s=k * scanner.spec.scan_time_s))


def _closed_loop_benchmarks() -> list[BenchResult]:
    """A guidance controller step, and the seed's encounter in closed loop (warm swing cache)."""
    from control import Situation, VoluntaryGuidance
    from robot.base import BaseState
    from validation.run.scenario import scenario
    from validation.run.simulation import run_encounter

    cache = SwingCache()
    run_encounter(scenario(), "guidance", seed=0, cache=cache)  # solves the swings once
    record = _fastest(lambda: run_encounter(scenario(), "guidance", seed=0, cache=cache))
    estimates = [e for e in _estimates(record) if e is not None]
    controller = VoluntaryGuidance()
    goal = record.goal_xy
    index = [0]

    def step() -> None:
        k = index[0] % len(estimates)
        if k == 0:
            controller.reset()
        x, y, yaw = (float(value) for value in record.robot[k, :3])
        robot = BaseState(x, y, yaw, 0.5, 0.0)
        controller.command(Situation(k / 75.0 + index[0] * 1e-9, robot, goal, estimates[k]))
        index[0] += 1

    scan_s = record.scenario.laser_spec().scan_time_s
    per_scan = record.wall_s / len(record.time_s)
    parts = ", ".join(f"{k} {v * 1e3:.2f} ms" for k, v in record.timings.items())
    office = scenario("head-on", scene="office", walkers=3)
    run_encounter(office, "guidance", seed=0, cache=cache)  # the walkers' walks, once
    room = _fastest(lambda: run_encounter(office, "guidance", seed=0, cache=cache))
    room_per_scan = room.wall_s / len(room.time_s)
    room_parts = ", ".join(f"{k} {v * 1e3:.2f} ms" for k, v in room.timings.items())
    with numpy_reference():
        numpy_record = _fastest(lambda: run_encounter(scenario(), "guidance", seed=0, cache=cache))
        numpy_room = _fastest(lambda: run_encounter(office, "guidance", seed=0, cache=cache))
    same = (
        "the same run"
        if np.array_equal(numpy_record.robot, record.robot)
        and np.array_equal(numpy_room.robot, room.robot)
        else "robot paths differ"
    )
    return [
        BenchResult(
            "closed loop, one scan",
            per_scan,
            NUMPY_PEER,
            numpy_record.wall_s / len(numpy_record.time_s),
            same,
        ),
        BenchResult(
            "closed loop in the office, one scan",
            room_per_scan,
            NUMPY_PEER,
            numpy_room.wall_s / len(numpy_room.time_s),
            same,
        ),
        BenchResult(
            "guidance controller, one step",
            best_time(step),
            peer="LMS200 scan (13.3 ms)",
            peer_seconds=scan_s,
            note="goal <= 0.05 ms",
        ),
        BenchResult(
            f"closed loop, one scan ({record.duration_s:.1f} s encounter)",
            per_scan,
            peer="real time (75 Hz)",
            peer_seconds=scan_s,
            note=f"{scan_s / per_scan:.1f}x real time (goal >= 40x); per scan: {parts}",
        ),
        BenchResult(
            f"closed loop in the office with 3 walkers, one scan ({room.duration_s:.1f} s)",
            room_per_scan,
            peer="real time (75 Hz)",
            peer_seconds=scan_s,
            note=f"{scan_s / room_per_scan:.1f}x real time (goal >= 10x); per scan: {room_parts}",
        ),
    ]


def _fastest(run: Callable[[], EncounterRecord], rounds: int = 3) -> EncounterRecord:
    """The fastest of a few runs of the same encounter (the least disturbed by the machine)."""
    return min((run() for _ in range(rounds)), key=lambda record: record.wall_s)


def _estimates(record: EncounterRecord) -> list[PedestrianEstimate | None]:
    """The tracker's estimates over a run's scans, replayed from its recorded ranges."""
    from estimation.tracker import PedestrianTracker

    scanner = LaserScanner(record.scenario.laser_spec())
    tracker = PedestrianTracker()
    out = []
    for k, t in enumerate(record.time_s):
        x, y, yaw = (float(value) for value in record.laser_pose[k])
        scan = scanner.scan_from_ranges((x, y, yaw), record.ranges[k], stamp_s=float(t))
        out.append(tracker.step(scan))
    return out


def _estimator_benchmarks(human: HumanModel) -> list[BenchResult]:
    """The tracker per scan on a scanned walk, and one KF step against filterpy's."""
    import math

    from estimation.kalman import FilterParameters, LegFilter, transition_matrices
    from estimation.tracker import PedestrianTracker
    from robot.base import BaseState
    from robot.survey import scan_walk

    gait = GaitParameters.normal(height_m=human.height_m)
    walk = Walker(human, gait).walk(6)
    spec = LaserSpec.preset("sick-lms200-1deg")
    scans = [
        s.scan
        for s in scan_walk(walk, spec, BaseState(5.0, 0.0, math.pi), np.random.default_rng(0))
    ]

    def track_all() -> None:
        tracker = PedestrianTracker()
        for scan in scans:
            tracker.step(scan)

    from estimation.legs import detect_legs

    detection = best_time(lambda: [detect_legs(scan) for scan in scans], repeat=3) / len(scans)
    with numpy_reference():
        numpy_detection = best_time(lambda: [detect_legs(scan) for scan in scans], repeat=3) / len(
            scans
        )
    per_scan = best_time(track_all, repeat=3, number=1) / len(scans)
    with numpy_reference():
        numpy_per_scan = best_time(track_all, repeat=3, number=1) / len(scans)
    results = [
        BenchResult(
            "estimator, one scan, one person (181 beams)",
            per_scan,
            peer="LMS200 scan (13.3 ms)",
            peer_seconds=spec.scan_time_s,
            note="goal <= 0.1 ms a person",
        ),
        BenchResult("estimator, one scan", per_scan, NUMPY_PEER, numpy_per_scan, SAME_RESULT),
        BenchResult("  leg detection", detection, NUMPY_PEER, numpy_detection, SAME_RESULT),
    ]
    try:
        from filterpy.kalman import KalmanFilter
    except ImportError:  # filterpy is a dev dependency
        return results
    parameters = FilterParameters()
    dt = spec.scan_time_s
    leg = LegFilter(np.array([2.0, 0.0]), 0.0, parameters)
    reference = KalmanFilter(dim_x=4, dim_z=2)
    reference.x, reference.P = leg.x.copy(), leg.P.copy()
    reference.F, _ = transition_matrices(dt)
    reference.H = np.hstack([np.eye(2), np.zeros((2, 2))])
    reference.R, reference.Q = parameters.measurement_covariance, parameters.process_covariance(dt)
    z = np.array([2.0, 0.01])
    clock = {"t": 0.0}

    def ours() -> None:
        clock["t"] += dt
        leg.predict(clock["t"])
        leg.update(z)

    def theirs() -> None:
        reference.predict()
        reference.update(z)

    results.append(
        BenchResult(
            "KF predict + update (4 states)",
            best_time(ours),
            peer="filterpy KalmanFilter",
            peer_seconds=best_time(theirs),
            note="same matrices; the tests check they agree to 1e-12; goal <= 1/5",
        )
    )
    with numpy_reference():
        leg = LegFilter(np.array([2.0, 0.0]), 0.0, parameters)
        numpy_step = best_time(ours)
    results.append(
        BenchResult(
            "KF predict + update", results[-1].seconds, NUMPY_PEER, numpy_step, "the same to 1e-12"
        )
    )
    return results


CROWD_WALKERS = 5
CROWD_CLUTTER = 30


def crowd_scans(
    human: HumanModel, walkers: int, clutter: int, rng: np.random.Generator
) -> list[Scan]:
    """Scans of ``walkers`` copies of one walk crossing the view and ``clutter`` poles.

    The sensor stands at the origin facing +x (LMS200, 1°). Walker k crosses the view at
    1.5 + k m, in alternate directions; the poles (2-3 cm, chair and table legs) stand in the
    view, each at least 0.5 m from every walker's line.
    """
    import math

    gait = GaitParameters.normal(height_m=human.height_m)
    walk = Walker(human, gait, section_height_m=0.1).walk(6)
    sectioner = LegSectioner(human)
    spec = LaserSpec.preset("sick-lms200-1deg")
    scanner = LaserScanner(spec)
    t0, t1 = float(walk.time_s[0]), float(walk.time_s[-1])
    middle = walk.configuration_at(0.5 * (t0 + t1))[:2].copy()
    lines = [1.5 + k for k in range(walkers)]
    poles: list[tuple[float, float, float]] = []
    while len(poles) < clutter:
        x, y = float(rng.uniform(1.0, 7.0)), float(rng.uniform(-3.0, 3.0))
        if all(abs(x - line) >= 0.5 for line in lines):
            poles.append((x, y, float(rng.uniform(0.02, 0.03))))
    obstacles = Clutter(circles=np.array(poles).reshape(-1, 3))
    placements = []  # (rotation, centre) of each walker's copy of the walk
    for k, line in enumerate(lines):
        angle = math.pi / 2 if k % 2 == 0 else -math.pi / 2
        cos, sin = math.cos(angle), math.sin(angle)
        placements.append((np.array([[cos, -sin], [sin, cos]]), np.array([line, 0.0])))
    scans = []
    for i in range(math.floor((t1 - t0) * spec.rate_hz)):
        t = t0 + i * spec.scan_time_s
        segments = [np.zeros((0, 2, 2))]
        if walkers:
            sections = sectioner.sections(walk.configuration_at(t), 0.1)
            for rotation, centre in placements:
                for side in SIDES:
                    outline = sections[side].segments.reshape(-1, 2)
                    placed = (outline - middle) @ rotation.T + centre
                    segments.append(placed.reshape(-1, 2, 2))
        scans.append(
            scanner.scan(
                (0.0, 0.0, 0.0), np.concatenate(segments), rng, stamp_s=t, clutter=obstacles
            )
        )
    return scans


def _crowd_benchmarks(human: HumanModel) -> list[BenchResult]:
    """The multi-person tracker per scan: a crowd in a furnished view against one walker."""
    from estimation.tracker import MultiPersonTracker

    def per_scan(scans: list[Scan]) -> tuple[float, float]:
        tracked = [0]

        def track_all() -> None:
            tracker = MultiPersonTracker()
            tracked[0] = sum(len(tracker.step(scan)) for scan in scans)

        return best_time(track_all, repeat=3, number=1) / len(scans), tracked[0] / len(scans)

    one, one_count = per_scan(crowd_scans(human, 1, 0, np.random.default_rng(0)))
    crowd_scans_ = crowd_scans(human, CROWD_WALKERS, CROWD_CLUTTER, np.random.default_rng(0))
    crowd, crowd_count = per_scan(crowd_scans_)
    return [
        BenchResult(
            f"tracker, one scan: {CROWD_WALKERS} walkers + {CROWD_CLUTTER} poles",
            crowd,
            peer="one walker, no poles",
            peer_seconds=one,
            note=f"persons tracked a scan: {crowd_count:.1f} (one walker: {one_count:.1f})",
        )
    ]


def _laser_benchmarks(human: HumanModel) -> list[BenchResult]:
    """One scan with the sections against trimesh ray casting of the 3-D meshes."""
    import trimesh

    gait = GaitParameters.normal(height_m=human.height_m)
    walk = Walker(human, gait).walk(4)
    q = walk.configuration_at(float(walk.time_s[-1]) / 2)
    ahead = float(q[0]) + 2.0  # the robot 2 m ahead of the pedestrian, facing it
    spec = LaserSpec.preset("sick-lms200-1deg")
    scanner = LaserScanner(spec)
    sectioner = LegSectioner(human)
    robot = PowerBot.load()
    pose = (ahead, 0.0, np.pi)

    def ours() -> np.ndarray:
        sections = sectioner.sections(q, robot.laser_height_m)
        segments = np.concatenate([sections["left"].segments, sections["right"].segments])
        return scanner.true_ranges(pose, segments)[0]

    meshes = human.leg_meshes()

    def peer() -> np.ndarray:
        parts = []
        for link, mesh in meshes.items():
            placed = mesh.copy()
            placed.apply_transform(human.transform_frame_to_world(q, link))
            parts.append(placed)
        legs = trimesh.util.concatenate(parts)
        origins = np.tile([pose[0], pose[1], robot.laser_height_m], (spec.beams, 1))
        directions = np.column_stack([scanner.directions(pose[2]), np.zeros(spec.beams)])
        intersector = trimesh.ray.ray_triangle.RayMeshIntersector(legs)
        locations, rays, _ = intersector.intersects_location(
            origins, directions, multiple_hits=False
        )
        ranges = np.full(spec.beams, np.inf)
        ranges[rays] = np.linalg.norm(locations[:, :2] - origins[rays, :2], axis=1)
        return ranges

    mine, theirs = ours(), peer()
    both = np.isfinite(mine) & np.isfinite(theirs)
    worst = float(np.abs(mine[both] - theirs[both]).max()) if both.any() else float("nan")
    agree = f"{int(both.sum())} common hits agree to {worst * 1e3:.3g} mm"
    scan_s = best_time(ours)
    with numpy_reference():
        numpy_scan_s = best_time(ours)
    sections = sectioner.sections(q, robot.laser_height_m)
    segments = np.concatenate([sections["left"].segments, sections["right"].segments])
    cut_s = best_time(lambda: sectioner.sections(q, robot.laser_height_m))
    cast_s = best_time(lambda: scanner.true_ranges(pose, segments))
    with numpy_reference():
        numpy_cut_s = best_time(lambda: sectioner.sections(q, robot.laser_height_m))
        numpy_cast_s = best_time(lambda: scanner.true_ranges(pose, segments))
    return [
        BenchResult(
            "laser scan with sections (181 beams)",
            scan_s,
            peer="trimesh ray casting",
            peer_seconds=best_time(peer, repeat=3),
            note=f"goal <= 0.1 ms; {agree}",
        ),
        BenchResult("laser scan with sections", scan_s, NUMPY_PEER, numpy_scan_s, SAME_RESULT),
        BenchResult("  the leg cut (FK + sections)", cut_s, NUMPY_PEER, numpy_cut_s, SAME_RESULT),
        BenchResult("  the ray cast", cast_s, NUMPY_PEER, numpy_cast_s, SAME_RESULT),
        BenchResult(
            "laser scan, real time",
            scan_s,
            peer="LMS200 scan (13.3 ms)",
            peer_seconds=spec.scan_time_s,
        ),
    ]


def _gait_benchmarks(human: HumanModel) -> list[BenchResult]:
    """The swing OCP cold and cached, and the walker's placo IK per frame."""
    gait = GaitParameters.normal(height_m=human.height_m)
    segments = SegmentParameters.from_human(human)
    spec = SwingSpec.steady(gait)
    cold = best_time(lambda: solve_swing(build_swing_problem(segments, spec)), repeat=3, number=1)
    cache = SwingCache()
    cache.solve(segments, spec)
    cached = best_time(lambda: cache.solve(segments, spec))
    walker = Walker(human, gait, cache=cache)
    walker.walk(6)
    timings = walker.timings
    frame_s = 1.0 / walker.rate_hz
    return [
        BenchResult(
            "swing OCP, cold (build + IPOPT)", cold, note="goal <= 0.5 s; IPOPT via CasADi"
        ),
        BenchResult("swing OCP, cached", cached, peer="cold solve", peer_seconds=cold),
        BenchResult(
            "placo IK, one frame (4 iterations)",
            timings["ik_s_per_frame"],
            peer="real time (100 Hz)",
            peer_seconds=frame_s,
            note="goal <= 1 ms a frame",
        ),
        BenchResult(
            "ground truth, one frame (FK + sections)",
            timings["ground_truth_s_per_frame"],
            peer="real time (100 Hz)",
            peer_seconds=frame_s,
        ),
    ]


def format_results(results: list[BenchResult]) -> str:
    """A plain-text table of benchmark figures."""
    lines = [f"{'benchmark':<42} {'time':>10} {'peer':<20} {'peer time':>10} {'ratio':>7}  note"]
    for r in results:
        peer_time = "" if not r.peer else _format_seconds(r.peer_seconds)
        ratio = "" if not r.peer else _format_ratio(r.ratio_to_peer)
        lines.append(
            f"{r.name:<42} {_format_seconds(r.seconds):>10} {r.peer:<20} {peer_time:>10} "
            f"{ratio:>7}  {r.note}"
        )
    return "\n".join(lines)


def _format_ratio(ratio: float) -> str:
    """``12.3x`` slower than the peer, or ``1/450`` of its time when much faster."""
    return f"{ratio:.1f}x" if ratio >= 0.1 else f"1/{1.0 / ratio:.0f}"


def _format_seconds(seconds: float) -> str:
    if seconds >= 1.0:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds * 1e6:.1f} us"
