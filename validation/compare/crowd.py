"""Many walkers tracked at once, scored as multi-object tracking (CLEAR MOT, ``motmetrics``).

Each scan's truth is the walkers *in view*: walking (from their first toe-off to their last
heel strike, :attr:`biped.trajectory.PlacedWalk.walking_s`), within the scanner's field of
view and range, and seen — a beam on one of their legs within the last :data:`SEEN_WITHIN_S`,
so that a walker hidden for a moment still counts but one the scanner never saw does not. A
tracked person matches a walker when its centre (the mean of its legs) is within ``match_m``
of the walker's (the midpoint of the ankles), by the Hungarian assignment :mod:`motmetrics`
makes per scan; a person tracked within ``match_m`` of a walker that is there but not in view
(standing before its first step or after its last, hidden) is neither. Reported: MOTA, MOTP
(mean matched distance [m]), ID switches (also per 1000 scans), fragmentations, misses, false
positives, and the *false persons*: ids that never matched a walker, and among them those that
stood within :data:`ON_FURNITURE_M` of a scene item (furniture or wall) for most of their rows.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import asdict, dataclass

import numpy as np

from biped.swing import SwingCache
from biped.trajectory import PlacedWalk
from common.checks import check_in_range
from estimation.person import PedestrianEstimate
from estimation.tracker import MultiPersonTracker, TrackerParameters
from robot.laser import LaserSpec
from robot.survey import CrowdScan, OdometryNoise
from validation.run.crowd import crowd_walks, scan_crowd_in
from world.scene import Scene

__all__ = [
    "CONDITIONS",
    "ON_FURNITURE_M",
    "SEEN_WITHIN_S",
    "CrowdRun",
    "CrowdScore",
    "pool_scores",
    "run_crowd",
    "score_crowd",
    "track_crowd",
]

SEEN_WITHIN_S = 1.0
"""A walker counts as in view this long after a beam last fell on one of its legs [s]."""

ON_FURNITURE_M = 0.3
"""A false person this close to a scene item stands on it [m]."""


def track_crowd(
    scans: list[CrowdScan],
    parameters: TrackerParameters | None = None,
    *,
    retrodict: bool = True,
) -> list[list[PedestrianEstimate]]:
    """Every scan through the multi-person tracker; the persons tracked at each scan.

    With ``retrodict`` a person confirmed at a scan is also reported at the earlier scans of
    its walking evidence (:attr:`~estimation.tracker.MultiPersonTracker.retrodicted`): an
    offline score of the walkers in view, who are counted from their first toe-off.
    (``pedlab track`` writes the backward extension instead, :mod:`estimation.backward`,
    which also carries a person back through a stand before it walked.)
    """
    tracker = MultiPersonTracker(parameters)
    out: list[list[PedestrianEstimate]] = []
    by_time = {}
    for k, crowd_scan in enumerate(scans):
        out.append(list(tracker.step(crowd_scan.scan)))
        by_time[round(crowd_scan.scan.stamp_s, 9)] = k
        if retrodict:
            for past in tracker.retrodicted:
                index = by_time.get(round(past.time_s, 9))
                if index is not None and all(e.person_id != past.person_id for e in out[index]):
                    out[index].append(past)
    return out


@dataclass(frozen=True)
class CrowdScore:
    """The multi-object figures of one crowd run (module docstring).

    Attributes:
        scans: Scans scored.
        truths: Walker-scans in view (the denominator of MOTA).
        mota: 1 - (misses + false positives + ID switches) / truths.
        motp_m: Mean distance of the matches [m].
        misses: Walker-scans in view with no tracked person matched.
        false_positives: Tracked person-scans matched to no walker.
        id_switches: Times a walker's matched id changed.
        id_switches_per_1000_scans: The same per 1000 scans.
        fragmentations: Times a walker's track was interrupted and resumed.
        false_persons: Ids never matched to a walker.
        false_persons_on_furniture: Among them, those standing on a scene item.
        walkers: Walkers in the run.
    """

    scans: int
    truths: int
    mota: float
    motp_m: float
    misses: int
    false_positives: int
    id_switches: int
    id_switches_per_1000_scans: float
    fragmentations: int
    false_persons: int
    false_persons_on_furniture: int
    walkers: int

    def as_dict(self) -> dict[str, float | int]:
        """The figures by name."""
        return asdict(self)


def _in_view(
    scans: list[CrowdScan], spec: LaserSpec, walking: list[tuple[float, float]]
) -> np.ndarray:
    """Per scan and walker: in view (module docstring)."""
    seen_at = np.full(len(walking), -math.inf)
    out = np.zeros((len(scans), len(walking)), dtype=bool)
    for k, crowd_scan in enumerate(scans):
        t = crowd_scan.scan.stamp_s
        x, y, yaw = crowd_scan.scan.sensor_pose
        seen_at[crowd_scan.beams_on.sum(axis=1) > 0] = t
        for person, centre in enumerate(crowd_scan.centres):
            relative = centre - (x, y)
            bearing = math.remainder(math.atan2(relative[1], relative[0]) - yaw, 2 * math.pi)
            out[k, person] = (
                bool(crowd_scan.present[person])
                and walking[person][0] <= t <= walking[person][1]
                and spec.angle_min_rad <= bearing <= spec.angle_max_rad
                and float(np.hypot(*relative)) <= spec.range_max_m
                and t - seen_at[person] <= SEEN_WITHIN_S
            )
    return out


def score_crowd(
    scans: list[CrowdScan],
    estimates: list[list[PedestrianEstimate]],
    spec: LaserSpec,
    walking: list[tuple[float, float]],
    *,
    scene: Scene | None = None,
    match_m: float = 0.5,
) -> CrowdScore:
    """Score the tracked persons against the walkers (module docstring).

    Args:
        scans: The scans with their truth.
        estimates: The persons tracked at each scan (:func:`track_crowd`).
        spec: The scanner (its field of view and range define "in view").
        walking: Each walker's (start, end) of walking, world time [s].
        scene: The scene, to tell false persons on furniture.
        match_m: Largest distance of a match [m].
    """
    import motmetrics as mm

    check_in_range("match_m", match_m, 0.0, 5.0, "m", open_low=True)
    if len(estimates) != len(scans):
        raise ValueError(f"{len(estimates)} estimate lists for {len(scans)} scans")
    in_view = _in_view(scans, spec, walking)
    accumulator = mm.MOTAccumulator(auto_id=True)
    rows_of: dict[int, list[np.ndarray]] = defaultdict(list)
    for k, (crowd_scan, persons) in enumerate(zip(scans, estimates, strict=True)):
        truth_ids = np.nonzero(in_view[k])[0]
        truth = crowd_scan.centres[truth_ids].reshape(-1, 2)
        # Walkers there but not in view (standing, hidden, out of the field of view) are
        # "don't care" regions: a person tracked on them is neither a match nor a false one.
        ignored = crowd_scan.centres[crowd_scan.present & ~in_view[k]].reshape(-1, 2)
        persons = [
            e for e in persons
            if not len(ignored) or np.hypot(*(ignored - e.body_position).T).min() > match_m
        ]  # fmt: skip
        ids = [e.person_id for e in persons]
        positions = np.array([e.body_position for e in persons]).reshape(-1, 2)
        for i, position in zip(ids, positions, strict=True):
            rows_of[i].append(position)
        distance = np.hypot(*(truth[:, None, :] - positions[None, :, :]).transpose(2, 0, 1))
        distance = np.where(distance <= match_m, distance, np.nan).reshape(len(truth), len(ids))
        accumulator.update(truth_ids.tolist(), ids, distance)
    events = accumulator.mot_events
    matched_ids = {int(h) for h in events[events.Type.isin(["MATCH", "SWITCH"])].HId}
    metrics = mm.metrics.create().compute(
        accumulator,
        metrics=["mota", "motp", "num_misses", "num_false_positives", "num_switches",
                 "num_fragmentations", "num_objects"],
        name="crowd",
    )  # fmt: skip
    row = metrics.loc["crowd"]
    false_ids = [i for i in rows_of if i not in matched_ids]
    on_furniture = 0
    if scene is not None and scene.items:
        for i in false_ids:
            clearance = scene.distance(np.array(rows_of[i]))
            on_furniture += int(np.mean(clearance <= ON_FURNITURE_M) > 0.5)
    switches = int(row["num_switches"])
    return CrowdScore(
        scans=len(scans),
        truths=int(row["num_objects"]),
        mota=float(row["mota"]),
        motp_m=float(row["motp"]),
        misses=int(row["num_misses"]),
        false_positives=int(row["num_false_positives"]),
        id_switches=switches,
        id_switches_per_1000_scans=1000.0 * switches / len(scans) if scans else math.nan,
        fragmentations=int(row["num_fragmentations"]),
        false_persons=len(false_ids),
        false_persons_on_furniture=on_furniture,
        walkers=len(walking),
    )


CONDITIONS: dict[str, tuple[float, OdometryNoise | None]] = {
    "robot still": (0.0, None),
    "robot driving, odometry noise": (0.2, OdometryNoise()),
}
"""The robot in a crowd run: standing, or driving straight at 0.2 m/s (after the lead-in) with
the default odometry noise, so that the tracker's fixed frame drifts as a real robot's does."""


@dataclass(frozen=True)
class CrowdRun:
    """One crowd run: its walkers, scans, tracked persons and score."""

    walks: list[PlacedWalk]
    scans: list[CrowdScan]
    estimates: list[list[PedestrianEstimate]]
    score: CrowdScore


def run_crowd(
    scene_name: str,
    walkers: int,
    spec_name: str,
    condition: str,
    seed: int,
    *,
    cache: SwingCache | None = None,
    parameters: TrackerParameters | None = None,
) -> CrowdRun:
    """Walkers drawn with ``seed`` in a scene, scanned under a condition, tracked, scored.

    The same seed gives the same walkers under every spec and condition.
    """
    if condition not in CONDITIONS:
        raise ValueError(f"condition must be one of {', '.join(CONDITIONS)}, got {condition!r}")
    scene = Scene.preset(scene_name)
    rng = np.random.default_rng(seed)
    walks = crowd_walks(scene_name, walkers, rng, cache=cache)
    spec = LaserSpec.preset(spec_name)
    speed, odometry = CONDITIONS[condition]
    scans = scan_crowd_in(scene, walks, spec, rng, robot_speed_mps=speed, odometry=odometry)
    estimates = track_crowd(scans, parameters)
    walking = [placed.walking_s for placed in walks]
    score = score_crowd(scans, estimates, spec, walking, scene=scene)
    return CrowdRun(walks, scans, estimates, score)


def pool_scores(scores: list[CrowdScore]) -> dict[str, float | int]:
    """Several runs' figures as one: counts summed, MOTA and MOTP over the pooled counts."""
    if not scores:
        raise ValueError("pool_scores needs at least one score")
    total = {name: sum(getattr(s, name) for s in scores) for name in (
        "scans", "truths", "misses", "false_positives", "id_switches", "fragmentations",
        "false_persons", "false_persons_on_furniture", "walkers",
    )}  # fmt: skip
    matches = [s.truths - s.misses for s in scores]
    errors = total["misses"] + total["false_positives"] + total["id_switches"]
    motp = sum(s.motp_m * m for s, m in zip(scores, matches, strict=True) if m)
    return {
        "runs": len(scores),
        **total,
        "mota": 1.0 - errors / total["truths"] if total["truths"] else math.nan,
        "motp_m": motp / sum(matches) if sum(matches) else math.nan,
        "id_switches_per_1000_scans": 1000.0 * total["id_switches"] / total["scans"],
    }
