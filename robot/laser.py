"""The laser: scanner presets, ray casting in the scan plane, and the sensor's imperfections.

The scan plane cuts the legs into closed outlines (:mod:`biped.section`) and the clutter into
circles (poles, table legs) and segments (walls). Each beam returns the nearest hit along it,
so a leg in front hides the one behind it — the seed's premise (the closed forms are
:mod:`robot.raycast`'s). A beam meeting a surface beyond the spec's grazing limit returns
nothing. Then the sensor: Gaussian noise σ, a bias, quantisation of the range, dropout with a given
probability, and the range limits, all drawn from a passed ``numpy.random.Generator``. Values
follow REP-117: ``+inf`` when nothing is within range, ``-inf`` closer than ``range_min``, NaN for
a beam that dropped out.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from common.kernels import compiled as resolve_compiled
from robot.errors import UnknownPreset
from robot.raycast import Clutter, Obstacles, cast_rays, incidence_cosine

__all__ = [
    "LOGS_LIKE",
    "PRESETS",
    "Clutter",
    "LaserScanner",
    "LaserSpec",
    "Obstacles",
    "Scan",
    "UnknownPreset",
    "cast_rays",
    "incidence_cosine",
]


@dataclass(frozen=True)
class LaserSpec:
    """A 2-D scanner.

    Attributes:
        name: Label.
        angle_min_rad: First beam's angle, anticlockwise from the sensor's x axis [rad].
        angle_max_rad: Last beam's angle [rad].
        angle_increment_rad: Between beams [rad], > 0.
        rate_hz: Scans per second [Hz], > 0.
        range_min_m: Nearest valid range [m], ≥ 0.
        range_max_m: Farthest valid range [m], > range_min.
        noise_sigma_m: Standard deviation of the range noise [m], ≥ 0.
        bias_m: Systematic range error [m].
        quantisation_m: Range resolution [m] (0: none), ≥ 0.
        dropout_probability: Chance a beam returns nothing [-], in [0, 1).
        grazing_limit_rad: A beam that meets a surface more obliquely than this (the angle
            between the beam and the surface's normal) returns nothing, as a wall seen along
            its length returns too little light [rad], in (0, π/2]; π/2: every hit returns.
    """

    name: str
    angle_min_rad: float
    angle_max_rad: float
    angle_increment_rad: float
    rate_hz: float
    range_min_m: float
    range_max_m: float
    noise_sigma_m: float = 0.005
    bias_m: float = 0.0
    quantisation_m: float = 0.001
    dropout_probability: float = 0.0
    grazing_limit_rad: float = math.pi / 2

    def __post_init__(self) -> None:
        checks = (
            ("angle_min_rad", abs(self.angle_min_rad) <= 2 * math.pi, "in [-2π, 2π]"),
            ("angle_increment_rad", self.angle_increment_rad > 0.0, "> 0"),
            ("rate_hz", self.rate_hz > 0.0 and math.isfinite(self.rate_hz), "> 0 and finite"),
            ("range_min_m", self.range_min_m >= 0.0, ">= 0"),
            (
                "range_max_m",
                self.range_max_m > self.range_min_m and math.isfinite(self.range_max_m),
                "> range_min_m and finite",
            ),
            ("noise_sigma_m", 0.0 <= self.noise_sigma_m <= 1.0, "in [0, 1] m"),
            ("quantisation_m", 0.0 <= self.quantisation_m <= 1.0, "in [0, 1] m"),
            ("bias_m", abs(self.bias_m) <= 1.0, "in [-1, 1] m"),
            ("dropout_probability", 0.0 <= self.dropout_probability < 1.0, "in [0, 1)"),
            (
                "grazing_limit_rad",
                0.0 < self.grazing_limit_rad <= math.pi / 2,
                "in (0, π/2] rad",
            ),
            (
                "angle_max_rad",
                0.0
                <= self.angle_max_rad - self.angle_min_rad
                <= 2 * math.pi - self.angle_increment_rad + 1e-9,
                "angle_min_rad + [0, 2π - angle_increment_rad] (at most 360°, no beam twice)",
            ),
        )
        for field_name, ok, valid in checks:
            if not ok:
                raise ValueError(f"{field_name} must be {valid}, got {getattr(self, field_name)!r}")
        if self.beams < 1:
            raise ValueError(f"the spec has {self.beams} beams; it needs at least 1")

    @property
    def beams(self) -> int:
        """Number of beams per scan."""
        return round((self.angle_max_rad - self.angle_min_rad) / self.angle_increment_rad) + 1

    @property
    def scan_time_s(self) -> float:
        """Time between scans [s]."""
        return 1.0 / self.rate_hz

    @property
    def time_increment_s(self) -> float:
        """Time between beams [s]: the mirror turns once per scan."""
        return self.scan_time_s * self.angle_increment_rad / (2 * math.pi)

    @property
    def angles_rad(self) -> np.ndarray:
        """Beam angles in the sensor frame [rad], shape (beams,)."""
        return self.angle_min_rad + self.angle_increment_rad * np.arange(self.beams)

    @classmethod
    def preset(cls, name: str, **changes: float) -> LaserSpec:
        """A preset by name (see :data:`PRESETS`), with numeric fields changed by keyword.

        Raises:
            UnknownPreset: If there is no such preset (the error lists them).
            ValueError: If a change is not a field or is out of its range.
        """
        if name not in PRESETS:
            raise UnknownPreset(name, PRESETS)
        fields = {f.name for f in dataclasses.fields(cls)} - {"name"}
        unknown = sorted(set(changes) - fields)
        if unknown:
            raise ValueError(f"unknown laser spec fields {unknown}; fields: {sorted(fields)}")
        values = {f: getattr(PRESETS[name], f) for f in fields} | changes
        return cls(name=name, **values)


_DEG = math.pi / 180.0
_LOG_STEP = 2 * math.pi / 1024
_GRAZING = 75 * _DEG
"""Beyond this incidence the logs' walls return nothing: walls seen along their length show
as lines that fade out, never as the fragments a perfect reflector would give."""
PRESETS: dict[str, LaserSpec] = {
    # SICK LMS200 in mm mode: 180°, 8 m, systematic ±15 mm, statistical σ ≈ 5 mm.
    "sick-lms200-1deg": LaserSpec(
        "sick-lms200-1deg", -90 * _DEG, 90 * _DEG, 1 * _DEG, 75.0, 0.0, 8.0
    ),
    "sick-lms200-0.5deg": LaserSpec(
        "sick-lms200-0.5deg", -90 * _DEG, 90 * _DEG, 0.5 * _DEG, 37.5, 0.0, 8.0
    ),
    "sick-lms200-0.25deg": LaserSpec(
        "sick-lms200-0.25deg", -50 * _DEG, 50 * _DEG, 0.25 * _DEG, 18.75, 0.0, 8.0
    ),
    # Hokuyo UTM-30LX: 270°, 0.25°, 40 Hz, 0.1-30 m, σ ≈ 10 mm within 10 m.
    "hokuyo-utm-30lx": LaserSpec(
        "hokuyo-utm-30lx", -135 * _DEG, 135 * _DEG, 0.25 * _DEG, 40.0, 0.1, 30.0, noise_sigma_m=0.01
    ),
    # The shared real logs' scanners: beams of 360°/1024 (0.352°), ranges in 1 mm steps; σ is
    # the median spread of the logs' still beams; no return beyond 75° of incidence. Hokuyo
    # URG-04LX as in the 10 Hz log: 512 beams over 180°, 0.02-5.6 m, σ 7 mm.
    "hokuyo-urg-04lx": LaserSpec(
        "hokuyo-urg-04lx",
        -90 * _DEG,
        -90 * _DEG + 511 * _LOG_STEP,
        _LOG_STEP,
        10.0,
        0.02,
        5.6,
        noise_sigma_m=0.007,
        grazing_limit_rad=_GRAZING,
    ),
    # The 7.5 Hz logs' scanner (its model is not recorded): 768 beams over 270°, 0.03-11 m,
    # σ 4 mm.
    "hokuyo-270deg-7.5hz": LaserSpec(
        "hokuyo-270deg-7.5hz",
        -135 * _DEG,
        -135 * _DEG + 767 * _LOG_STEP,
        _LOG_STEP,
        7.5,
        0.03,
        11.0,
        noise_sigma_m=0.004,
        grazing_limit_rad=_GRAZING,
    ),
}
"""Scanner presets. The LMS200 at 0.25° covers 100° (its own limit at that resolution)."""

LOGS_LIKE = ("hokuyo-urg-04lx", "hokuyo-270deg-7.5hz")
"""The presets of the scanners the shared real logs were recorded with."""


@dataclass(frozen=True)
class Scan:
    """One scan, with the fields of ROS ``sensor_msgs/LaserScan`` and the sensor's pose.

    Attributes:
        stamp_s: Time of the first beam [s].
        frame_id: The sensor's frame name.
        angle_min: First beam angle [rad].
        angle_max: Last beam angle [rad].
        angle_increment: Between beams [rad].
        time_increment: Between beams [s].
        scan_time: Between scans [s].
        range_min: [m].
        range_max: [m].
        ranges: Measured ranges, float32, shape (beams,) [m]; REP-117 special values.
        intensities: float32, shape (beams,): 1 where a beam returned, 0 otherwise.
        sensor_pose: The sensor in the world, (x [m], y [m], yaw [rad]).
    """

    stamp_s: float
    frame_id: str
    angle_min: float
    angle_max: float
    angle_increment: float
    time_increment: float
    scan_time: float
    range_min: float
    range_max: float
    ranges: np.ndarray
    intensities: np.ndarray
    sensor_pose: tuple[float, float, float]

    def __post_init__(self) -> None:
        self.ranges.setflags(write=False)
        self.intensities.setflags(write=False)

    @property
    def angles(self) -> np.ndarray:
        """Beam angles in the sensor frame [rad]."""
        return self.angle_min + self.angle_increment * np.arange(len(self.ranges))

    def points_in_world(self) -> np.ndarray:
        """The finite returns as world points, shape (k, 2) [m]."""
        ranges = self.ranges.astype(float)
        valid = np.isfinite(ranges)
        x, y, yaw = self.sensor_pose
        angles = self.angles[valid] + yaw
        return np.column_stack(
            [x + ranges[valid] * np.cos(angles), y + ranges[valid] * np.sin(angles)]
        )


class LaserScanner:
    """Casts a :class:`LaserSpec`'s beams and adds its imperfections.

    Args:
        spec: The scanner.
        frame_id: Name of the sensor frame in the scans.
    """

    def __init__(self, spec: LaserSpec, frame_id: str = "laser") -> None:
        self.spec = spec
        self.frame_id = frame_id
        self._angles = spec.angles_rad

    def directions(self, yaw_rad: float) -> np.ndarray:
        """World-frame unit beam directions for a sensor heading, shape (beams, 2)."""
        angles = self._angles + yaw_rad
        return np.column_stack([np.cos(angles), np.sin(angles)])

    def true_ranges(
        self,
        sensor_pose: tuple[float, float, float],
        segments: np.ndarray,
        clutter: Obstacles | None = None,
        *,
        compiled: bool | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Noise-free ranges and hit indices (see :func:`cast_rays`).

        Leg outlines are thousands of millimetre-long segments, each spanning at most a beam or
        two; so each segment is tested only against the beams between its end points' bearings
        (the same closed form as :func:`cast_rays`), not against every beam. ``compiled``
        casts with :mod:`robot.raycast_kernel`; ``False`` with the numpy form it is checked
        against; ``None``: :func:`common.kernels.use_compiled`.
        """
        x, y, yaw = sensor_pose
        origin = np.array([x, y], dtype=float)
        everything = np.asarray(segments, dtype=float)
        if clutter is not None and len(clutter.segments):
            everything = np.concatenate([everything, clutter.segments])
        circles = np.zeros((0, 3))
        if clutter is not None and len(clutter.circles):
            circles = np.asarray(clutter.circles, dtype=float)
        if resolve_compiled(compiled):
            from robot.raycast_kernel import cast

            spec = self.spec
            ranges, hit, directions = cast(
                origin,
                float(yaw),
                self._angles,
                np.ascontiguousarray(everything).reshape(-1, 2, 2),
                np.ascontiguousarray(circles),
                spec.angle_min_rad,
                spec.angle_max_rad,
                spec.angle_increment_rad,
            )
        else:
            directions = self.directions(yaw)
            ranges, hit = self._cast_by_bearing(origin, yaw, directions, everything)
            if len(circles):
                circle_ranges, circle_hit = cast_rays(
                    origin, directions, np.zeros((0, 2, 2)), circles
                )
                closer = circle_ranges < ranges
                ranges[closer] = circle_ranges[closer]
                hit[closer] = circle_hit[closer] + len(everything)
        if self.spec.grazing_limit_rad < math.pi / 2:
            cosine = incidence_cosine(origin, directions, ranges, hit, everything, circles)
            grazing = cosine < math.cos(self.spec.grazing_limit_rad)
            ranges[grazing], hit[grazing] = np.inf, -1
        return ranges, hit

    def _cast_by_bearing(
        self, origin: np.ndarray, yaw: float, directions: np.ndarray, segments: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        spec = self.spec
        beams = len(directions)
        ranges = np.full(beams, np.inf)
        hit = np.full(beams, -1, dtype=np.int64)
        if len(segments) == 0:
            return ranges, hit
        relative = segments - origin  # (S, 2, 2)
        # Bearings from the middle of the field of view, in [-π, π): the seam is behind.
        middle = 0.5 * (spec.angle_min_rad + spec.angle_max_rad)
        bearing = np.arctan2(relative[..., 1], relative[..., 0]) - yaw - middle
        bearing = np.mod(bearing + np.pi, 2 * np.pi) - np.pi
        low, high = (
            np.minimum(bearing[:, 0], bearing[:, 1]),
            np.maximum(bearing[:, 0], bearing[:, 1]),
        )
        wraps = (high - low) > np.pi  # crosses the seam behind: test against every beam
        start = spec.angle_min_rad - middle  # the first beam's bearing
        first = np.ceil((low - start) / spec.angle_increment_rad - 1e-9).astype(np.int64)
        last = np.floor((high - start) / spec.angle_increment_rad + 1e-9).astype(np.int64)
        first, last = np.maximum(first, 0), np.minimum(last, beams - 1)
        span = np.where(wraps, 0, np.maximum(last - first + 1, 0))
        if span.sum():
            segment_index = np.repeat(np.arange(len(segments)), span)
            run_start = np.repeat(np.cumsum(span) - span, span)
            beam_index = np.repeat(first, span) + (np.arange(int(span.sum())) - run_start)
            a = relative[segment_index, 0, :]
            e = relative[segment_index, 1, :] - a
            d = directions[beam_index]
            denominator = d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (a[:, 0] * e[:, 1] - a[:, 1] * e[:, 0]) / denominator
                u = (a[:, 0] * d[:, 1] - a[:, 1] * d[:, 0]) / denominator
            valid = (t > 0.0) & (u >= 0.0) & (u <= 1.0) & np.isfinite(t)
            t = np.where(valid, t, np.inf)
            order = np.lexsort((t, beam_index))  # per beam, nearest first
            beam_sorted = beam_index[order]
            firsts = np.ones(len(order), dtype=bool)
            firsts[1:] = beam_sorted[1:] != beam_sorted[:-1]
            chosen = order[firsts]
            best = t[chosen]
            found = np.isfinite(best)
            ranges[beam_index[chosen][found]] = best[found]
            hit[beam_index[chosen][found]] = segment_index[chosen][found]
        if wraps.any():
            wrapped = np.nonzero(wraps)[0]
            dense, dense_hit = cast_rays(origin, directions, segments[wrapped])
            closer = dense < ranges
            ranges[closer] = dense[closer]
            hit[closer] = wrapped[dense_hit[closer]]
        return ranges, hit

    def scan(
        self,
        sensor_pose: tuple[float, float, float],
        segments: np.ndarray,
        rng: np.random.Generator,
        *,
        stamp_s: float = 0.0,
        clutter: Obstacles | None = None,
    ) -> Scan:
        """One scan of the segments (legs) and clutter from a sensor pose.

        Args:
            sensor_pose: (x [m], y [m], yaw [rad]) of the sensor in the world.
            segments: Outline segments in the scan plane, shape (S, 2, 2) [m].
            rng: Source of the noise and dropouts.
            stamp_s: The scan's time [s].
            clutter: Static obstacles.
        """
        ranges, _ = self.true_ranges(sensor_pose, segments, clutter)
        return self.scan_from_true_ranges(sensor_pose, ranges, rng, stamp_s=stamp_s)

    def scan_from_true_ranges(
        self,
        sensor_pose: tuple[float, float, float],
        true_ranges: np.ndarray,
        rng: np.random.Generator,
        *,
        stamp_s: float = 0.0,
    ) -> Scan:
        """The scan for noise-free ranges already cast (:meth:`true_ranges`), with the noise.

        For callers that also want the hit indices without casting twice.
        """
        return self.scan_from_ranges(sensor_pose, self.measure(true_ranges, rng), stamp_s=stamp_s)

    def scan_from_ranges(
        self, sensor_pose: tuple[float, float, float], ranges: np.ndarray, *, stamp_s: float = 0.0
    ) -> Scan:
        """The scan for ranges as measured (a replay of a recorded scan): no noise is added.

        Args:
            sensor_pose: (x [m], y [m], yaw [rad]) of the sensor in the world.
            ranges: One range per beam [m], REP-117 special values allowed.
            stamp_s: The scan's time [s].
        """
        spec = self.spec
        measured = np.asarray(ranges, dtype=float)
        if measured.shape != (spec.beams,):
            raise ValueError(f"ranges must have shape ({spec.beams},), got {measured.shape}")
        returned = np.isfinite(measured)
        return Scan(
            stamp_s=float(stamp_s),
            frame_id=self.frame_id,
            angle_min=spec.angle_min_rad,
            angle_max=spec.angle_min_rad + spec.angle_increment_rad * (spec.beams - 1),
            angle_increment=spec.angle_increment_rad,
            time_increment=spec.time_increment_s,
            scan_time=spec.scan_time_s,
            range_min=spec.range_min_m,
            range_max=spec.range_max_m,
            ranges=measured.astype(np.float32),
            intensities=returned.astype(np.float32),
            sensor_pose=(float(sensor_pose[0]), float(sensor_pose[1]), float(sensor_pose[2])),
        )

    def measure(self, true_ranges: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Noise, bias, quantisation, range limits and dropout applied to true ranges [m].

        The generator is drawn from the same way whatever the ranges are (noise for every
        beam, then a dropout draw for every beam), so the same seed gives the same bytes.
        """
        spec = self.spec
        noise = rng.normal(0.0, 1.0, size=true_ranges.shape) * spec.noise_sigma_m
        dropout = rng.random(size=true_ranges.shape) < spec.dropout_probability
        measured = true_ranges + spec.bias_m + noise
        if spec.quantisation_m > 0.0:
            with np.errstate(invalid="ignore"):
                measured = np.round(measured / spec.quantisation_m) * spec.quantisation_m
        measured = np.where(np.isfinite(true_ranges), measured, np.inf)
        measured = np.where(measured > spec.range_max_m, np.inf, measured)
        measured = np.where(measured < spec.range_min_m, -np.inf, measured)
        return np.where(dropout, np.nan, measured)
