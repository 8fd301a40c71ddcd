"""The cadence check on real logs: landings reported against steps counted from the scans.

A real log has no truth of its heel strikes, but it has the steps: while a person walks, the
returns from their legs stretch along the walk as the feet part and shrink as one passes the
other, once per step. This check counts those stretches from the scans alone — the returns
that are rare at their beam (a still sensor's background is what each beam sees most of the
time) near where the tracker has the person — and sets the tracker's landings beside them,
over the seconds the person walks. The tracker tells it where to look, not when a step is:
the count is independent of the landing detector, so a detector that reports one landing per
step scores 1.

For a still sensor only (the shared real logs): the background by beam needs one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from estimation.person import PedestrianEstimate
from robot.laser import Scan
from validation.compare.metrics import landing_score

__all__ = [
    "BIN_M",
    "RULES",
    "CadenceResult",
    "CadenceRow",
    "cadence_of_log",
    "count_steps",
    "foreground_mask",
    "person_extent",
    "real_log_cadence",
    "step_crests",
    "walking_stretches",
]

BIN_M = 0.05
"""Range bins of the background by beam [m]."""
RARE_SHARE = 0.2
"""A return whose bin (±1) holds less than this share of the log's scans at its beam is rare."""
IN_FRONT_M = 0.1
"""...and it is foreground when this far in front of the beam's most common range [m]."""
NEAR_PERSON_M = 0.6
"""Foreground returns this close to the person's body belong to their legs [m]."""
WALKING_MPS = 0.3
"""A person walks while their body moves this fast (averaged over ``SMOOTHING_S``) [m/s]."""
SMOOTHING_S = 0.5
"""The body speed is averaged over this long [s]."""
SHORTEST_WALK_S = 1.5
"""Walking stretches shorter than this are not counted [s]."""
HYSTERESIS_M = 0.1
"""The legs' extent must rise and fall by this much to count a step [m]."""
CREST_WINDOW_S = 0.1
"""A landing within this of a crest is on time [s] (the accuracy report's window)."""
SHORTEST_STEP_S = 0.3
"""Crests of the extent closer than this are one step [s]."""


@dataclass(frozen=True)
class CadenceResult:
    """Landings and steps of one log's walking persons.

    Attributes:
        walking_s: Seconds of tracked walking, from the first step's crest to the last's in
            each walking stretch.
        steps: Steps counted from the scans in them (crest to crest).
        landings: Landings the tracker reported in them, by the time they are dated to.
        on_crest: Of those, the ones dated within ±100 ms of a crest (one landing a crest):
            the crests are the heel strikes to a median 17 ms in the simulator, so this is a
            real log's stand-in for landings on time.
        persons: Persons who walked.
    """

    walking_s: float
    steps: int
    landings: int
    persons: int
    on_crest: int = 0

    @property
    def ratio(self) -> float:
        """Landings per counted step (1 is one landing a step); NaN without steps."""
        return self.landings / self.steps if self.steps else float("nan")

    @property
    def on_time(self) -> float:
        """The share of the landings dated within ±100 ms of a crest; NaN without landings."""
        return self.on_crest / self.landings if self.landings else float("nan")

    @property
    def steps_per_s(self) -> float:
        """The counted cadence [steps/s]; NaN without walking."""
        return self.steps / self.walking_s if self.walking_s else float("nan")


def foreground_mask(ranges: np.ndarray) -> np.ndarray:
    """Per scan and beam, whether a return is rare at its beam and in front of its usual range.

    Args:
        ranges: (scans, beams) ranges [m]; non-finite for no return.
    """
    ranges = np.asarray(ranges, dtype=float)
    finite = np.where(np.isfinite(ranges), ranges, 99.0)
    top = int(100.0 / BIN_M)
    bins = np.minimum((finite / BIN_M).astype(int), top)
    foreground = np.zeros(ranges.shape, dtype=bool)
    for beam in range(ranges.shape[1]):
        counts = np.bincount(bins[:, beam], minlength=top + 2).astype(float)
        near = counts + np.r_[counts[1:], 0.0] + np.r_[0.0, counts[:-1]]
        usual = np.argmax(counts) * BIN_M
        foreground[:, beam] = (near[bins[:, beam]] < RARE_SHARE * len(ranges)) & (
            finite[:, beam] < usual - IN_FRONT_M
        )
    return foreground & np.isfinite(ranges)


def person_extent(points: np.ndarray, body: np.ndarray, direction: np.ndarray) -> float:
    """The extent along ``direction`` of the foreground ``points`` near ``body`` [m] (NaN: none)."""
    if len(points) == 0:
        return float("nan")
    near = points[np.hypot(*(points - body).T) <= NEAR_PERSON_M]
    if len(near) < 2:
        return float("nan")
    along = near @ direction
    return float(along.max() - along.min())


def step_crests(times: np.ndarray, extent: np.ndarray) -> np.ndarray:
    """When the legs' extent crests (the feet apart, about each heel strike) [s].

    A crest rises and falls by ``HYSTERESIS_M``; of two less than ``SHORTEST_STEP_S`` apart
    the higher is kept (a cadence under 3.3 steps/s; the extent jitters as a leg's returns
    come and go).
    NaNs (no legs seen) are skipped.
    """
    seen = np.isfinite(extent)
    values, at = np.asarray(extent, dtype=float)[seen], np.asarray(times, dtype=float)[seen]
    crests: list[float] = []
    heights: list[float] = []
    if len(values) == 0:
        return np.zeros(0)
    rising, high, low, high_at = True, values[0], values[0], at[0]
    for x, t in zip(values[1:], at[1:], strict=True):
        if rising:
            if x > high:
                high, high_at = x, t
            if x <= high - HYSTERESIS_M:  # a crest passed: the feet were apart, now closing
                if not crests or high_at - crests[-1] >= SHORTEST_STEP_S:
                    crests.append(float(high_at))
                    heights.append(float(high))
                elif high > heights[-1]:  # one step's crest: the higher
                    crests[-1], heights[-1] = float(high_at), float(high)
                rising, low = False, x
        else:
            low = min(low, x)
            if x >= low + HYSTERESIS_M:
                rising, high, high_at = True, x, t
    return np.array(crests)


def count_steps(times: np.ndarray, extent: np.ndarray) -> int:
    """Steps between the first and the last crest of the extent (:func:`step_crests`)."""
    return max(0, len(step_crests(times, extent)) - 1)


def walking_stretches(times: np.ndarray, body: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [start, stop) where the body walks for ``SHORTEST_WALK_S`` at least.

    The speed is the body's displacement over ``SMOOTHING_S`` around each row.
    """
    times = np.asarray(times, dtype=float)
    n = len(times)
    if n < 2:
        return []
    speed = np.zeros(n)
    for k in range(n):
        lo = int(np.searchsorted(times, times[k] - SMOOTHING_S / 2))
        hi = int(np.searchsorted(times, times[k] + SMOOTHING_S / 2, side="right")) - 1
        if hi > lo:
            speed[k] = float(np.hypot(*(body[hi] - body[lo]))) / (times[hi] - times[lo])
    walking = speed > WALKING_MPS
    stretches = []
    k = 0
    while k < n:
        if not walking[k]:
            k += 1
            continue
        start = k
        while k < n and walking[k] and (k == start or times[k] - times[k - 1] < 0.5):
            k += 1
        if times[k - 1] - times[start] >= SHORTEST_WALK_S:
            stretches.append((start, k))
    return stretches


def cadence_of_log(scans: list[Scan], estimates: list[list[PedestrianEstimate]]) -> CadenceResult:
    """Landings against counted steps over a log's walking persons.

    Args:
        scans: The log's scans (a still sensor).
        estimates: The tracker's estimates at each scan (the persons seen).
    """
    ranges = np.array([s.ranges for s in scans], dtype=float)
    foreground = foreground_mask(ranges)
    rows: dict[int, list[tuple[int, PedestrianEstimate]]] = {}
    for k, at_scan in enumerate(estimates):
        for estimate in at_scan:
            rows.setdefault(estimate.person_id, []).append((k, estimate))
    walking_s, steps, landings, persons, on_crest = 0.0, 0, 0, 0, 0
    for person_rows in rows.values():
        times = np.array([e.time_s for _, e in person_rows])
        body = np.array([e.body_position for _, e in person_rows])
        stretches = walking_stretches(times, body)
        if stretches:
            persons += 1
        for start, stop in stretches:
            extents = []
            for k, estimate in person_rows[start:stop]:
                points = _world_points(scans[k], foreground[k])
                speed = float(np.hypot(*estimate.body_velocity))
                direction = estimate.body_velocity / speed if speed > 0.0 else np.array([1.0, 0.0])
                extents.append(person_extent(points, estimate.body_position, direction))
            crests = step_crests(times[start:stop], np.array(extents))
            if len(crests) < 2:
                continue
            # From the first crest to the last: one step between each two, and the landings
            # dated in between.
            walking_s += float(crests[-1] - crests[0])
            steps += len(crests) - 1
            dated = [
                (e.stage.landing.time_s, "leg")
                for _, e in person_rows[start:stop]
                if e.stage.landing is not None
                and crests[0] - CREST_WINDOW_S <= e.stage.landing.time_s < crests[-1]
            ]
            inside = [d for d in dated if d[0] >= crests[0]]
            landings += len(inside)
            # Every crest but the last ends a counted step; a landing dated just before the
            # first crest may be that crest's.
            score = landing_score(dated, [(float(c), "leg") for c in crests[:-1]], CREST_WINDOW_S)
            on_crest += len(score.matches)
    return CadenceResult(walking_s, steps, landings, persons, on_crest)


def _world_points(scan: Scan, beams: np.ndarray) -> np.ndarray:
    """The returns of the chosen beams as world points, shape (k, 2) [m]."""
    x, y, yaw = scan.sensor_pose
    ranges = scan.ranges.astype(float)[beams]
    angles = scan.angles[beams] + yaw
    return np.column_stack([x + ranges * np.cos(angles), y + ranges * np.sin(angles)])


RULES = ("speed", "footprint", "change")
"""The landing rules the report checks (:class:`~estimation.stage.LandingRule` values)."""


@dataclass(frozen=True)
class CadenceRow:
    """One landing rule's cadence check on one real log (:func:`real_log_cadence`)."""

    log: str
    topic: str
    rule: str
    result: CadenceResult

    def as_dict(self) -> dict[str, object]:
        """The row for ``metrics.json``."""
        r = self.result
        return {
            "log": self.log,
            "topic": self.topic,
            "rule": self.rule,
            "walking_s": r.walking_s,
            "persons": r.persons,
            "steps": r.steps,
            "steps_per_s": r.steps_per_s,
            "landings": r.landings,
            "landings_per_step": r.ratio,
            "on_crest": r.on_crest,
            "on_time": r.on_time,
        }


def real_log_cadence(
    logs: list[tuple[str, str | None]], rules: tuple[str, ...] = RULES
) -> list[CadenceRow]:
    """The cadence check of every landing rule on each (path, topic) log.

    Raises:
        robot.recording.LogError: If a log cannot be read (before any tracking).
    """
    from estimation.stage import LandingRule, StageParameters
    from estimation.tracker import MultiPersonTracker, TrackerParameters
    from robot.recording import read_log

    read = [(path, topic, read_log(path, topic=topic)) for path, topic in logs]
    rows = []
    for path, topic, log in read:
        for rule in rules:
            parameters = TrackerParameters(stage=StageParameters(landing_rule=LandingRule(rule)))
            tracker = MultiPersonTracker(parameters)
            estimates = [[e for e in tracker.step(scan) if e.seen] for scan in log.scans]
            result = cadence_of_log(log.scans, estimates)
            rows.append(CadenceRow(Path(path).name, topic or "", rule, result))
    return rows
