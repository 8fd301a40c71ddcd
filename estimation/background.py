"""The static world: returns that stay put are background, learned online in the fixed frame.

An occupancy map of square cells (:attr:`BackgroundParameters.cell_m`) in the frame the scans'
poses are in. At each scan every known cell gets an observation from the beam nearest its
centre: **hit** when a return of this scan falls in it (or next to it, when the beam is wider
than a cell where it lands: r·Δθ > cell), **free** when that beam passed it by
more than :attr:`BackgroundParameters.range_tolerance_m` (or returned nothing), none when it
is hidden behind something nearer, outside the field of view or beyond range. Each observed
cell's score is an exponential average of its hits,

    s ← s + α (hit − s),    α = 1 − exp(−Δt / τ),

with the time constant τ in seconds, so the map learns at the same pace at 7.5 Hz and at 75 Hz.
A cell is **static** when s ≥ :attr:`BackgroundParameters.threshold`: a cell hit in every scan
gets there after τ ln(1 / (1 − threshold)) (1.4 s by default), a chair leg that flickers in half
the scans stays there, a walking foot (0.6-1 s of stance, then gone) never does. For a still
sensor this is a per-beam background; with tf it follows the robot's motion, because the cells
are in the fixed frame.

A leg candidate is **on background** when at least half of its points fall in static cells or
their eight neighbours; its :meth:`StaticWorldModel.occupied_since` is when the oldest of those
cells began to be hit (its score rose from below 0.05). The tracker starts no person from
background candidates, and a leg keeps one only if it already stood there before that
background began, or the background began where that person's leg then was
(:mod:`estimation.person`): a person who stops, or steps about one spot, becomes background
after a while and is kept, while a track that drifted onto a chair, or was born on it before
the map knew it, loses it.

**Free space.** The map also remembers the last :attr:`BackgroundParameters.free_memory_s` of
scans (one every 50 ms at most) and answers :meth:`StaticWorldModel.seen_free`: whether a
remembered beam passed a point by more than the range tolerance, i.e. whether the point was
empty at some time. Something that moves occupies places that were empty before or after; a
wall or a chair never does, even while the map does not know it yet (the first seconds of a
log). Seen from a driving robot, old scans are only as good as its odometry: a remembered beam
counts only while the heading drift since then, times the point's range, stays within
:attr:`BackgroundParameters.free_drift_m` (on the simulator's office scene at 75 Hz, beams
3 s old "passed through" chair legs and their hopping passed for a walker). A beam that
returned nothing is no evidence here unless :attr:`BackgroundParameters.no_return_is_free` says
so: Hokuyo-class scanners return nothing from a dark surface a few metres away (on the shared
real logs, a wall 6.2 m away dropped out for 0.8 s, and its fragments reappearing one by one
passed for a walking cluster).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from common.checks import check_in_range
from common.kernels import compiled as resolve_compiled
from estimation.legs import LegCandidate
from robot.laser import Scan

__all__ = ["BackgroundParameters", "LogFreeSpace", "StaticWorldModel"]

_OFFSET = 1 << 30  # cell indices within ±2³⁰; (index + offset) << 32 stays inside int64
_MEMORY_STEP_S = 0.05  # the free-space memory keeps at most one scan in this time
_NO_CELLS = np.zeros(0, dtype=np.int64)
_NEIGHBOURS = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)], dtype=np.int64)


@dataclass(frozen=True)
class BackgroundParameters:
    """How the static world is learned.

    Attributes:
        enabled: Learn and use the background (off: every candidate is foreground).
        cell_m: Side of a map cell [m], in [0.01, 0.5].
        time_constant_s: τ of the cells' exponential average [s], in (0, 600].
        threshold: Score from which a cell is static [-], in (0, 1).
        range_tolerance_m: A beam that returns this much beyond a cell saw it free [m], in
            (0, 1].
        max_range_m: Returns and cells farther than this from the sensor are not mapped [m].
        forget_s: A cell whose score fell below 0.01 and that no return hit for this long is
            dropped [s].
        background_fraction: Share of a candidate's points on static cells that makes it
            background [-], in (0, 1].
        free_memory_s: Scans remembered for :meth:`StaticWorldModel.seen_free` [s], in
            [0, 60].
        no_return_is_free: Whether a beam that returned nothing saw the space free (``True``
            suits a sensor that always returns within range, ``False`` one that misses dark
            surfaces).
        no_return_free_within_m: Nearer than this a beam that returned nothing did see the
            space free [m], in [0, 100]: a dark surface drops out far away (the shared logs'
            wall, 6.2 m away), a leg a few metres away never does; so a room open beyond the
            scanner's reach still shows the floor in front of it free.
        free_min_s: While the sensor moves, a point is seen free when the remembered scans
            that saw it so span this long [s], in [0, 60]: a place a walker left stays empty
            scan after scan, while a beam of a driving robot slips past the edge of a thin
            chair leg now and then (a still sensor's beams do not: one scan will do).
        free_lateral_m: A beam shows a point free only if it passed within this of it [m],
            in (0, 1]: a beam that passed a leg's width away says nothing of the leg.
        heading_drift_rad_per_sqrt_m: How the fixed frame's heading drifts with the path the
            sensor drove [rad/√m], in [0, 0.5]: a remembered beam's place, seen from now, is
            uncertain by range × this × √(path driven since). With odometry of 0.6° after a
            metre (the default, good encoders) a scan 3 s old of a robot driving at 0.2 m/s is
            2.3 cm off at 3 m: beams that passed beside a 3 cm chair leg then seem to pass
            through it now.
        free_drift_m: A remembered beam shows a point free only while that uncertainty stays
            within this [m], in (0, 1]: about a chair leg's radius.
    """

    enabled: bool = True
    cell_m: float = 0.05
    time_constant_s: float = 4.0
    threshold: float = 0.3
    range_tolerance_m: float = 0.08
    max_range_m: float = 12.0
    forget_s: float = 20.0
    background_fraction: float = 0.5
    free_memory_s: float = 3.0
    no_return_is_free: bool = False
    no_return_free_within_m: float = 4.0
    free_lateral_m: float = 0.01
    free_min_s: float = 0.4
    heading_drift_rad_per_sqrt_m: float = 0.01
    free_drift_m: float = 0.014

    def __post_init__(self) -> None:
        check_in_range("cell_m", self.cell_m, 0.01, 0.5, "m")
        check_in_range("time_constant_s", self.time_constant_s, 0.0, 600.0, "s", open_low=True)
        check_in_range("threshold", self.threshold, 0.0, 0.999, open_low=True)
        check_in_range("range_tolerance_m", self.range_tolerance_m, 0.0, 1.0, "m", open_low=True)
        check_in_range("max_range_m", self.max_range_m, 0.1, 1000.0, "m")
        check_in_range("forget_s", self.forget_s, 0.0, 3600.0, "s", open_low=True)
        check_in_range("background_fraction", self.background_fraction, 0.0, 1.0, open_low=True)
        check_in_range("free_memory_s", self.free_memory_s, 0.0, 60.0, "s")
        check_in_range("no_return_free_within_m", self.no_return_free_within_m, 0.0, 100.0, "m")
        check_in_range("free_min_s", self.free_min_s, 0.0, 60.0, "s")
        check_in_range("free_lateral_m", self.free_lateral_m, 0.0, 1.0, "m", open_low=True)
        check_in_range(
            "heading_drift_rad_per_sqrt_m", self.heading_drift_rad_per_sqrt_m, 0.0, 0.5, "rad/√m"
        )
        check_in_range("free_drift_m", self.free_drift_m, 0.0, 1.0, "m", open_low=True)


class StaticWorldModel:
    """The background map (see the module docstring).

    Args:
        parameters: How it learns.
    """

    def __init__(self, parameters: BackgroundParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else BackgroundParameters()
        self._keys = np.zeros(0, dtype=np.int64)  # sorted
        self._centres = np.zeros((0, 2))
        self._score = np.zeros(0)
        self._last_hit = np.zeros(0)
        self._since = np.zeros(0)
        self._time_s: float | None = None
        self._scans = 0
        self._memory: deque[
            tuple[float, tuple[float, float, float], float, float, np.ndarray, float]
        ]
        # (stamp, sensor pose, angle_min, angle_increment, ranges, path driven until then)
        self._memory = deque()
        self._memory_version = 0  # counts the memory's changes, for its arrays' cache
        self._memory_cache: tuple[int, tuple[np.ndarray, np.ndarray, np.ndarray] | None] | None = (
            None
        )
        self._path_m = 0.0  # the path the sensor drove since the first scan [m]
        self._last_xy: tuple[float, float] | None = None

    @property
    def cells(self) -> int:
        """Number of cells in the map."""
        return int(self._keys.size)

    def _cell_keys(self, points: np.ndarray, *, around: bool = False) -> np.ndarray:
        """The keys of the points' cells (``around``: and of the eight around each)."""
        index = np.floor(points / self.parameters.cell_m).astype(np.int64) + _OFFSET
        if around:
            index = (index[:, None, :] + _NEIGHBOURS[None, :, :]).reshape(-1, 2)
        return (index[:, 0] << 32) | index[:, 1]

    def static_cells(self) -> np.ndarray:
        """Centres of the static cells, shape (k, 2) [m]."""
        return self._centres[self._score >= self.parameters.threshold].copy()

    def is_static(self, points: np.ndarray) -> np.ndarray:
        """Whether each point lies in a static cell or next to one, shape (n,)."""
        return np.isfinite(self._static_since(points))

    def _static_since(self, points: np.ndarray) -> np.ndarray:
        """Per point, when the oldest static cell at or next to it began (``inf``: none)."""
        return self._since_scored(points, self.parameters.threshold)

    def hit_since(self, points: np.ndarray) -> np.ndarray:
        """Per point, since when the cells at and around it have been hit, shape (n,) [s].

        The oldest time a cell there began to be hit and has not been clear since (its score
        stayed at 0.05 or more): furniture the beams catch now and then, not often enough to
        become static, has been hit for as long as it has been in view; a place a foot stood
        in, for as long as the foot stood there. ``inf`` where no cell is hit.
        """
        return self._since_scored(points, 0.05)

    def _since_scored(self, points: np.ndarray, score: float) -> np.ndarray:
        """Per point, the oldest start of the cells at and around it scoring ``score`` or more.

        ``inf`` where there is none. Compiled (:mod:`estimation.background_kernel`) unless
        :func:`common.kernels.numpy_reference` asks for the numpy form.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if points.shape[0] == 0 or self._keys.size == 0:
            return np.full(points.shape[0], np.inf)
        if resolve_compiled(None):
            from estimation.background_kernel import since_scored

            return since_scored(
                np.ascontiguousarray(points),
                self._keys,
                self._score,
                self._since,
                self.parameters.cell_m,
                _OFFSET,
                score,
            )
        index = np.floor(points / self.parameters.cell_m).astype(np.int64) + _OFFSET
        around = index[:, None, :] + _NEIGHBOURS[None, :, :]
        keys = (around[..., 0] << 32) | around[..., 1]
        where = np.minimum(np.searchsorted(self._keys, keys), self._keys.size - 1)
        scored = (self._keys[where] == keys) & (self._score[where] >= score)
        return np.where(scored, self._since[where], np.inf).min(axis=1)

    def on_background(self, candidates: list[LegCandidate]) -> list[bool]:
        """For each candidate, whether it lies on background (module docstring)."""
        return [np.isfinite(t) for t in self.occupied_since(candidates)]

    def occupied_since(self, candidates: list[LegCandidate]) -> list[float]:
        """For each candidate on background, when its background began [s]; ``inf`` if none."""
        if not self.parameters.enabled or not candidates or self._keys.size == 0:
            return [np.inf] * len(candidates)
        counts = [len(c.points) for c in candidates]
        since = self._static_since(np.concatenate([c.points for c in candidates]))
        if resolve_compiled(None):
            from estimation.background_kernel import occupied_since

            found = occupied_since(
                since, np.array(counts, dtype=np.int64), self.parameters.background_fraction
            )
            return [float(value) for value in found]
        out, start = [], 0
        for n in counts:
            own = since[start : start + n]
            share = float(np.isfinite(own).mean()) if n else 0.0
            out.append(float(own.min()) if share >= self.parameters.background_fraction else np.inf)
            start += n
        return out

    def seen_free(
        self, points: np.ndarray, *, at_least_s: float | None = None, compiled: bool | None = None
    ) -> np.ndarray:
        """Whether remembered beams passed each point by, shape (n,) (module docstring).

        A point counts when the scans that saw it free span at least ``at_least_s`` (default:
        :attr:`BackgroundParameters.free_min_s` while the sensor moves, one scan while it
        stands), counted as scans of the memory's step (50 ms, or the scan period when
        longer). With the map disabled every point counts as seen free (no evidence against
        motion). ``compiled`` counts with :mod:`estimation.background_kernel`; ``False`` with
        the numpy form it is checked against; ``None``: :func:`common.kernels.use_compiled`.
        """
        p = self.parameters
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if not p.enabled:
            return np.ones(points.shape[0], dtype=bool)
        memory = self._memory_arrays() if resolve_compiled(compiled) else None
        if memory is not None:
            from estimation.background_kernel import free_counts

            poses, geometry, ranges = memory
            free = free_counts(
                np.ascontiguousarray(points),
                poses,
                geometry,
                ranges,
                self._path_m,
                p.heading_drift_rad_per_sqrt_m,
                p.free_lateral_m,
                p.free_drift_m,
                p.range_tolerance_m,
                p.no_return_is_free,
                p.no_return_free_within_m,
            )
        else:
            free = self._free_counts_numpy(points)
        if at_least_s is not None:
            wanted = at_least_s
        else:  # a still sensor's beams cannot slip past an edge: one scan is evidence
            wanted = p.free_min_s if self._sensor_moved() else 0.0
        return free >= max(1, round(wanted / self._memory_step()))

    def _memory_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The remembered scans as arrays for the compiled count (``None``: beams differ).

        Built again only when the memory changed since the last call.
        """
        if self._memory_cache is not None and self._memory_cache[0] == self._memory_version:
            return self._memory_cache[1]
        entries = list(self._memory)
        arrays = None
        if entries and len({entry[4].size for entry in entries}) == 1:
            arrays = (
                np.array([entry[1] for entry in entries], dtype=float).reshape(-1, 3),
                np.array([(entry[2], entry[3], entry[5]) for entry in entries], dtype=float),
                np.stack([entry[4] for entry in entries]),
            )
        elif not entries:
            arrays = (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 1)))
        self._memory_cache = (self._memory_version, arrays)
        return arrays

    def _free_counts_numpy(self, points: np.ndarray) -> np.ndarray:
        """Per point, how many remembered scans saw it free, in numpy (the reference)."""
        p = self.parameters
        free = np.zeros(points.shape[0], dtype=np.int64)
        for _, (x0, y0, yaw), angle_min, increment, ranges, path_m in self._memory:
            dx, dy = points[:, 0] - x0, points[:, 1] - y0
            distance = np.hypot(dx, dy)
            bearing = np.remainder(np.arctan2(dy, dx) - yaw - angle_min, 2 * math.pi)
            beam = np.rint(bearing / increment).astype(np.int64)
            # The beam must pass near enough to have hit a leg there: 1° beams 7 m away are
            # 12 cm apart and miss a 6 cm table leg between them; and where the odometry may
            # have drifted since, nearer still.
            drift = p.heading_drift_rad_per_sqrt_m * math.sqrt(max(self._path_m - path_m, 0.0))
            near = (distance * np.abs(bearing - beam * increment) <= p.free_lateral_m) & (
                distance * drift <= p.free_drift_m
            )
            inside = (beam >= 0) & (beam < ranges.size) & near
            measured = ranges[np.where(inside, beam, 0)]
            with np.errstate(invalid="ignore"):
                passed = np.isfinite(measured) & (measured > distance + p.range_tolerance_m)
                if p.no_return_is_free:
                    passed |= np.isposinf(measured)
                else:
                    passed |= np.isposinf(measured) & (distance <= p.no_return_free_within_m)
            free += inside & passed
        return free

    def _sensor_moved(self) -> bool:
        """Whether the sensor moved (1 cm, or 0.1°) over the remembered scans."""
        if len(self._memory) < 2:
            return False
        poses = np.array([entry[1] for entry in self._memory])
        spread = poses.max(axis=0) - poses.min(axis=0)
        return bool(max(spread[0], spread[1]) > 0.01 or spread[2] > math.radians(0.1))

    def _memory_step(self) -> float:
        """The time between remembered scans [s]: 50 ms, or the scan period when longer."""
        times = [entry[0] for entry in self._memory]
        if len(times) < 2:
            return _MEMORY_STEP_S
        return max(_MEMORY_STEP_S, float(np.median(np.diff(times))))

    def update(self, scan: Scan, *, compiled: bool | None = None) -> None:
        """Learn from one scan (its returns and the free space its beams crossed).

        ``compiled`` observes the cells with :mod:`estimation.background_kernel`; ``False``
        with the numpy form it is checked against; ``None``: :func:`common.kernels.use_compiled`.
        """
        p = self.parameters
        if not p.enabled:
            return
        t = float(scan.stamp_s)
        dt = 0.0 if self._time_s is None else min(max(t - self._time_s, 0.0), 1.0)
        self._time_s = t
        if dt <= 0.0:  # the first scan: as if one scan time had passed
            dt = scan.scan_time if 0.0 < scan.scan_time <= 1.0 else 0.1
        alpha = 1.0 - math.exp(-dt / p.time_constant_s)
        ranges = np.asarray(scan.ranges, dtype=float)
        if ranges.size == 0:
            return
        x0, y0, yaw = scan.sensor_pose
        if self._last_xy is not None:
            self._path_m += math.hypot(x0 - self._last_xy[0], y0 - self._last_xy[1])
        self._last_xy = (float(x0), float(y0))
        self._remember(t, scan, ranges)
        angles = scan.angles + yaw
        with np.errstate(invalid="ignore"):
            returned = np.isfinite(ranges) & (ranges >= scan.range_min) & (ranges <= p.max_range_m)
        points = np.column_stack(
            [
                x0 + ranges[returned] * np.cos(angles[returned]),
                y0 + ranges[returned] * np.sin(angles[returned]),
            ]
        )
        # A return whose beam is wider than a cell where it lands (r·Δθ > cell) hits its cell
        # and the eight around it: a thin pole that far away is hit by one beam at its edge,
        # and with the range noise its returns wander between neighbouring cells, no one of
        # which is hit in every scan.
        wide = ranges[returned] * abs(scan.angle_increment) > p.cell_m
        hit_keys = np.unique(
            np.concatenate(
                [self._cell_keys(points[~wide]), self._cell_keys(points[wide], around=True)]
            )
        )
        self._insert(hit_keys)
        if resolve_compiled(compiled):
            from estimation.background_kernel import observe

            hit_index = np.searchsorted(self._keys, hit_keys) if hit_keys.size else _NO_CELLS
            observe(
                self._centres,
                self._score,
                self._since,
                self._last_hit,
                hit_index,
                ranges,
                float(x0),
                float(y0),
                float(yaw),
                float(scan.angle_min),
                float(scan.angle_increment),
                float(scan.range_min),
                p.max_range_m,
                p.range_tolerance_m,
                alpha,
                t,
            )
        else:
            self._observe_numpy(scan, ranges, hit_keys, alpha, t)
        self._scans += 1
        if self._scans % 50 == 0:
            keep = (self._score >= 0.01) | (self._last_hit > t - p.forget_s)
            self._keys, self._centres = self._keys[keep], self._centres[keep]
            self._score, self._last_hit = self._score[keep], self._last_hit[keep]
            self._since = self._since[keep]

    def _observe_numpy(
        self, scan: Scan, ranges: np.ndarray, hit_keys: np.ndarray, alpha: float, t: float
    ) -> None:
        """Every known cell observed through the beam nearest its centre, in numpy.

        The reference of :func:`estimation.background_kernel.observe`.
        """
        p = self.parameters
        x0, y0, yaw = scan.sensor_pose
        dx = self._centres[:, 0] - x0
        dy = self._centres[:, 1] - y0
        distance = np.hypot(dx, dy)
        bearing = np.remainder(np.arctan2(dy, dx) - yaw - scan.angle_min, 2 * math.pi)
        beam = np.rint(bearing / scan.angle_increment).astype(np.int64)
        in_view = (beam >= 0) & (beam < ranges.size) & (distance <= p.max_range_m)
        beam = np.where(in_view, beam, 0)
        measured = ranges[beam]
        with np.errstate(invalid="ignore"):
            no_return = np.isposinf(measured)  # REP-117 "no return"; NaN and -inf tell nothing
            free = (
                in_view
                & (distance > scan.range_min)
                & (
                    no_return
                    | (np.isfinite(measured) & (measured > distance + p.range_tolerance_m))
                )
            )
        hit = np.zeros(self._keys.size, dtype=bool)
        if hit_keys.size:
            hit[np.searchsorted(self._keys, hit_keys)] = True
        observed = hit | free
        self._since[hit & (self._score < 0.05)] = t  # its occupancy begins (again)
        self._score[observed] += alpha * (hit[observed] - self._score[observed])
        self._last_hit[hit] = t

    def _remember(self, time_s: float, scan: Scan, ranges: np.ndarray) -> None:
        """Keep the scan for :meth:`seen_free` (one per 50 ms, the last ``free_memory_s``)."""
        memory = self._memory
        if not memory or time_s - memory[-1][0] >= _MEMORY_STEP_S - 1e-9:
            x0, y0, yaw = (float(v) for v in scan.sensor_pose)
            pose = (x0, y0, yaw)
            increment = float(scan.angle_increment)
            angle_min = float(scan.angle_min)
            memory.append((time_s, pose, angle_min, increment, ranges.copy(), self._path_m))
            self._memory_version += 1
        while memory and memory[0][0] < time_s - self.parameters.free_memory_s - 1e-9:
            memory.popleft()
            self._memory_version += 1

    def _insert(self, keys: np.ndarray) -> None:
        """Add the cells of ``keys`` (sorted, unique) that are not in the map yet."""
        if keys.size == 0:
            return
        if self._keys.size:
            where = np.minimum(np.searchsorted(self._keys, keys), self._keys.size - 1)
            keys = keys[self._keys[where] != keys]
        if keys.size == 0:
            return
        ix = (keys >> 32) - _OFFSET
        iy = (keys & 0xFFFFFFFF) - _OFFSET
        centres = (np.column_stack([ix, iy]).astype(float) + 0.5) * self.parameters.cell_m
        all_keys = np.concatenate([self._keys, keys])
        order = np.argsort(all_keys, kind="stable")
        self._keys = all_keys[order]
        self._centres = np.concatenate([self._centres, centres])[order]
        self._score = np.concatenate([self._score, np.zeros(keys.size)])[order]
        self._last_hit = np.concatenate([self._last_hit, np.full(keys.size, -np.inf)])[order]
        self._since = np.concatenate([self._since, np.full(keys.size, np.inf)])[order]


class LogFreeSpace:
    """Where a whole log's beams saw empty space: the offline question "was this ever free?".

    :meth:`StaticWorldModel.seen_free` remembers a few seconds; a log read whole can ask every
    scan. A place a person stood in at a log's start and left is seen free once the beams pass
    it for the wall behind, scan after scan; a chair's leg never is, however long it was in the
    map, and the edge of a table or a chair the beams graze is seen free now and then. A point
    is seen free at a scan when the beam nearest its bearing passed within
    :attr:`BackgroundParameters.free_lateral_m` of it and returned more than
    :attr:`BackgroundParameters.range_tolerance_m` beyond it (or nothing, as
    :attr:`BackgroundParameters.no_return_is_free` and ``no_return_free_within_m`` say); it
    was **vacated** when that held in every scan for a while on end (:meth:`summary`). Seen
    from a driving robot, scans far apart along its path disagree by its odometry's drift: asked
    about a scan (``at``), only the scans whose path differs from its by so little that the
    drift, range × :attr:`BackgroundParameters.heading_drift_rad_per_sqrt_m` × √(path), stays
    within :attr:`BackgroundParameters.free_drift_m` count (for a still sensor, all of them).

    Args:
        scans: The log's scans, in time order.
        parameters: The map's tolerances.
    """

    def __init__(self, scans: list[Scan], parameters: BackgroundParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else BackgroundParameters()
        beams = max((len(s.ranges) for s in scans), default=0)
        self._ranges = np.full((len(scans), beams), np.nan)
        for k, scan in enumerate(scans):
            self._ranges[k, : len(scan.ranges)] = scan.ranges
        self._beams = np.array([len(s.ranges) for s in scans], dtype=np.int64)
        self._poses = np.array([s.sensor_pose for s in scans], dtype=float).reshape(-1, 3)
        self._angle_min = np.array([s.angle_min for s in scans], dtype=float)
        self._increment = np.array([s.angle_increment for s in scans], dtype=float)
        self._range_min = np.array([s.range_min for s in scans], dtype=float)
        self._stamps = np.array([s.stamp_s for s in scans], dtype=float)
        steps = np.hypot(*np.diff(self._poses[:, :2], axis=0).T) if len(scans) > 1 else []
        self._path = np.concatenate([[0.0], np.cumsum(steps)])[: len(scans)]

    def free_at(self, points: np.ndarray, at: int | None = None) -> np.ndarray:
        """Whether each scan saw each of an (n, 2) array of points free, shape (scans, n).

        ``at``: as seen from that scan's place on the path (class docstring); the scans too far
        along the path from it say nothing.
        """
        return self._observed(points, at)[0]

    def summary(
        self, points: np.ndarray, at: int | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per point, from one pass over the log: three arrays of shape (n,).

        The longest time it was seen free on end [s] (``-inf``: never); the share of the scans
        that saw it, free or hit, that hit it (a hit: a return within
        :attr:`BackgroundParameters.range_tolerance_m` of its range on the beam nearest its
        bearing; 0 where no scan saw it); how long the scans hit it in all [s] (its hits times
        the log's median scan period). ``at`` as in :meth:`free_at`.
        """
        free, hit = self._observed(points, at)
        n = free.shape[1]
        seen = (free | hit).sum(axis=0)
        share = hit.sum(axis=0) / np.maximum(seen, 1)
        period = float(np.median(np.diff(self._stamps))) if self._stamps.size > 1 else 0.0
        longest = np.full(n, -np.inf)
        if free.shape[0] and n:
            edges = np.diff(np.pad(free.astype(np.int8), ((1, 1), (0, 0))), axis=0)
            start_point, start_scan = np.nonzero(edges.T == 1)  # a run begins at this scan
            _, end_scan = np.nonzero(edges.T == -1)  # ... and its last scan is the one before
            spans = self._stamps[end_scan - 1] - self._stamps[start_scan]
            np.maximum.at(longest, start_point, spans)
        return longest, np.asarray(share), np.asarray(hit.sum(axis=0) * period)

    def _observed(self, points: np.ndarray, at: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(free, hit) per scan and point, each of shape (scans, n)."""
        p = self.parameters
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        shape = (self._stamps.size, points.shape[0])
        if not p.enabled:
            return np.ones(shape, dtype=bool), np.zeros(shape, dtype=bool)
        dx = points[None, :, 0] - self._poses[:, 0, None]
        dy = points[None, :, 1] - self._poses[:, 1, None]
        distance = np.hypot(dx, dy)
        bearing = np.remainder(
            np.arctan2(dy, dx) - self._poses[:, 2, None] - self._angle_min[:, None], 2 * math.pi
        )
        increment = self._increment[:, None]
        beam = np.rint(bearing / increment).astype(np.int64)
        in_view = (beam >= 0) & (beam < self._beams[:, None])
        beam = np.where(in_view, beam, 0)
        measured = np.take_along_axis(self._ranges, beam, axis=1)
        lateral = distance * np.abs(bearing - beam * increment)
        in_view &= distance > self._range_min[:, None]
        with np.errstate(invalid="ignore"):
            returned = np.isfinite(measured) & (measured >= self._range_min[:, None])
            beyond = returned & (measured > distance + p.range_tolerance_m)
            nothing = np.isposinf(measured) & (
                p.no_return_is_free or (distance < p.no_return_free_within_m)
            )
            hit = in_view & returned & (np.abs(measured - distance) <= p.range_tolerance_m)
        free = in_view & (lateral <= p.free_lateral_m) & (beyond | nothing)
        if at is not None and p.heading_drift_rad_per_sqrt_m > 0.0:
            reach = np.maximum(np.hypot(*(points - self._poses[at, :2]).T), 0.1)
            limit = (p.free_drift_m / (p.heading_drift_rad_per_sqrt_m * reach)) ** 2
            near = np.abs(self._path - self._path[at])[:, None] <= limit[None, :]
            free, hit = free & near, hit & near
        return np.asarray(free), np.asarray(hit)
