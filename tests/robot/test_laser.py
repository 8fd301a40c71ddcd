"""The ray caster against closed-form geometry, and the sensor model's statistics."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from robot.laser import (
    LOGS_LIKE,
    PRESETS,
    Clutter,
    LaserScanner,
    LaserSpec,
    UnknownPreset,
    cast_rays,
    incidence_cosine,
)

RANGE_AGREEMENT_M = 1e-9


def _circle_polygon(cx: float, cy: float, r: float, n: int = 64) -> np.ndarray:
    """A regular polygon's edges, counter-clockwise, as segments (S, 2, 2)."""
    angles = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    points = np.column_stack([cx + r * np.cos(angles), cy + r * np.sin(angles)])
    return np.stack([points, np.roll(points, -1, axis=0)], axis=1)


def _reference_circle_range(origin: np.ndarray, direction: np.ndarray, circle: np.ndarray) -> float:
    """Smallest positive root of |o + t d - c|² = r², from numpy's polynomial roots."""
    offset = origin - circle[:2]
    roots = np.roots(
        [direction @ direction, 2 * direction @ offset, offset @ offset - circle[2] ** 2]
    )
    positive = [r.real for r in roots if abs(r.imag) < 1e-12 and r.real > 0]
    return min(positive) if positive else math.inf


def test_circle_hits_match_the_closed_form(rng: np.random.Generator) -> None:
    circles = np.column_stack(
        [rng.uniform(1, 5, 6), rng.uniform(-2, 2, 6), rng.uniform(0.03, 0.1, 6)]
    )
    origin = np.array([0.0, 0.0])
    angles = np.linspace(-np.pi / 2, np.pi / 2, 2001)
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    ranges, hit = cast_rays(origin, directions, np.zeros((0, 2, 2)), circles)
    for k, direction in enumerate(directions):
        expected = min(_reference_circle_range(origin, direction, c) for c in circles)
        if math.isinf(expected):
            assert math.isinf(ranges[k]) and hit[k] == -1
        else:
            assert ranges[k] == pytest.approx(expected, abs=RANGE_AGREEMENT_M)
    assert np.isfinite(ranges).sum() > 20


def test_tangent_beam_grazes_the_circle() -> None:
    circle = np.array([[2.0, 0.1, 0.1]])
    # A beam along y = 0 touches the circle at (2, 0).
    ranges, _ = cast_rays(np.zeros(2), np.array([[1.0, 0.0]]), np.zeros((0, 2, 2)), circle)
    assert ranges[0] == pytest.approx(2.0, abs=1e-7)


def test_square_hits_at_d_over_cos() -> None:
    square = np.array(
        [[[1, -1], [1, 1]], [[1, 1], [3, 1]], [[3, 1], [3, -1]], [[3, -1], [1, -1]]], float
    )
    angles = np.linspace(-0.7, 0.7, 101)
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    ranges, hit = cast_rays(np.zeros(2), directions, square)
    np.testing.assert_allclose(ranges, 1.0 / np.cos(angles), atol=RANGE_AGREEMENT_M)
    assert set(hit.tolist()) == {0}


def test_a_leg_behind_another_is_hidden_and_the_gap_between_two_is_seen() -> None:
    front, behind = _circle_polygon(2.0, 0.0, 0.06, 256), _circle_polygon(2.5, 0.0, 0.06, 256)
    side = _circle_polygon(2.0, 0.3, 0.06, 256)
    segments = np.concatenate([front, behind, side])
    angles = np.linspace(-0.3, 0.3, 601)
    ranges, hit = cast_rays(
        np.zeros(2), np.column_stack([np.cos(angles), np.sin(angles)]), segments
    )
    which = np.where(hit < 0, -1, hit // 256)
    assert 1 not in which  # the leg straight behind is hidden
    assert {0, 2} <= set(which.tolist())
    gap = np.abs(angles - math.atan2(0.15, 2.0)) < 0.01  # between the front and the side leg
    assert np.isinf(ranges[gap]).all()


def test_nothing_hit_gives_inf_and_too_close_gives_minus_inf(rng: np.random.Generator) -> None:
    spec = LaserSpec("test", -0.1, 0.1, 0.1, 10.0, 0.5, 8.0, noise_sigma_m=0.0, quantisation_m=0.0)
    scanner = LaserScanner(spec)
    near = _circle_polygon(0.3, 0.0, 0.05)
    scan = scanner.scan((0.0, 0.0, 0.0), near, rng)
    assert scan.ranges[1] == -np.inf  # 0.25 m < range_min
    empty = scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng)
    assert np.isposinf(empty.ranges).all()
    far = scanner.scan((0.0, 0.0, 0.0), _circle_polygon(9.0, 0.0, 0.05), rng)
    assert np.isposinf(far.ranges[1])


def test_noise_sigma_and_dropout_rate_match_the_spec() -> None:
    spec = LaserSpec.preset(
        "sick-lms200-1deg", noise_sigma_m=0.03, quantisation_m=0.0, dropout_probability=0.3
    )
    scanner = LaserScanner(spec)
    true = np.full(10_000, 3.0)
    measured = scanner.measure(true, np.random.default_rng(5))
    kept = measured[~np.isnan(measured)]
    assert np.std(kept - 3.0) == pytest.approx(0.03, rel=0.10)
    assert np.mean(np.isnan(measured)) == pytest.approx(0.3, abs=0.01)


def test_the_same_seed_gives_identical_ranges() -> None:
    scanner = LaserScanner(LaserSpec.preset("hokuyo-utm-30lx", dropout_probability=0.1))
    clutter = Clutter(circles=np.array([[3.0, 0.5, 0.04], [2.0, -1.0, 0.05]]))
    a = scanner.scan(
        (0.0, 0.0, 0.2), _circle_polygon(2.0, 0.0, 0.06), np.random.default_rng(9), clutter=clutter
    )
    b = scanner.scan(
        (0.0, 0.0, 0.2), _circle_polygon(2.0, 0.0, 0.06), np.random.default_rng(9), clutter=clutter
    )
    assert a.ranges.tobytes() == b.ranges.tobytes()


def test_presets_have_the_datasheet_beams_and_rates() -> None:
    assert (PRESETS["sick-lms200-1deg"].beams, PRESETS["sick-lms200-1deg"].rate_hz) == (181, 75.0)
    assert (PRESETS["sick-lms200-0.5deg"].beams, PRESETS["sick-lms200-0.5deg"].rate_hz) == (
        361,
        37.5,
    )
    assert (PRESETS["hokuyo-utm-30lx"].beams, PRESETS["hokuyo-utm-30lx"].rate_hz) == (1081, 40.0)
    spec = PRESETS["sick-lms200-1deg"]
    assert spec.time_increment_s * 360 == pytest.approx(spec.scan_time_s)
    with pytest.raises(UnknownPreset, match="sick-lms200-1deg"):
        LaserSpec.preset("lms100")


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"rate_hz": -75.0}, "rate_hz"),
        ({"angle_increment_rad": 0.0}, "angle_increment_rad"),
        ({"angle_min_rad": -4.0, "angle_max_rad": 4.0}, "angle_max_rad"),
        ({"dropout_probability": 1.0}, "dropout_probability"),
        ({"range_max_m": 0.0}, "range_max_m"),
    ],
)
def test_bad_specs_name_the_field(changes: dict[str, float], field: str) -> None:
    with pytest.raises(ValueError, match=field):
        LaserSpec.preset("sick-lms200-1deg", **changes)


def test_scan_carries_the_laserscan_fields(rng: np.random.Generator) -> None:
    scan = LaserScanner(PRESETS["sick-lms200-1deg"]).scan(
        (1.0, 2.0, 0.5), _circle_polygon(3.0, 3.0, 0.1), rng, stamp_s=1.5
    )
    assert scan.ranges.dtype == np.float32 and len(scan.ranges) == 181
    assert scan.angle_max == pytest.approx(math.pi / 2)
    assert scan.stamp_s == 1.5 and scan.frame_id == "laser"
    points = scan.points_in_world()
    assert np.all(np.linalg.norm(points - [3.0, 3.0], axis=1) < 0.11)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_bearing_culled_casting_equals_casting_every_beam(
    preset: str, rng: np.random.Generator
) -> None:
    # Every hit returns here: the grazing limit is tested on its own below.
    scanner = LaserScanner(dataclasses.replace(PRESETS[preset], grazing_limit_rad=math.pi / 2))
    for trial in range(60):
        if trial % 2:
            segments = rng.uniform(-3, 3, (40, 2, 2))  # long segments, some behind the sensor
        else:
            segments = rng.uniform(-3, 3, (1, 1, 2)) + rng.normal(0, 0.003, (300, 2, 2))  # a leg
        pose = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-np.pi, np.pi))
        culled, culled_hit = scanner.true_ranges(pose, segments)
        dense, dense_hit = cast_rays(np.array(pose[:2]), scanner.directions(pose[2]), segments)
        assert np.array_equal(np.isinf(culled), np.isinf(dense))
        finite = np.isfinite(dense)
        np.testing.assert_allclose(culled[finite], dense[finite], rtol=0, atol=RANGE_AGREEMENT_M)
        np.testing.assert_array_equal(culled_hit[finite], dense_hit[finite])


def test_clutter_poles_hide_what_is_behind_them(rng: np.random.Generator) -> None:
    spec = LaserSpec("one", 0.0, 0.0, 0.01, 10.0, 0.0, 8.0, noise_sigma_m=0.0, quantisation_m=0.0)
    scanner = LaserScanner(spec)
    leg = _circle_polygon(3.0, 0.0, 0.06)
    pole = Clutter(circles=np.array([[1.5, 0.0, 0.05]]))
    ranges, hit = scanner.true_ranges((0.0, 0.0, 0.0), leg, pole)
    assert ranges[0] == pytest.approx(1.45, abs=RANGE_AGREEMENT_M)
    assert hit[0] == len(leg)  # the first index after the segments: the pole


def test_a_recorded_scan_replays_to_the_same_scan() -> None:
    spec = LaserSpec.preset("sick-lms200-1deg", noise_sigma_m=0.01, dropout_probability=0.2)
    scanner = LaserScanner(spec)
    pose = (0.5, -0.2, 0.3)
    legs = np.array([[[3.0, -0.1], [3.0, 0.1]], [[3.2, 0.3], [3.1, 0.4]]])
    scan = scanner.scan(pose, legs, np.random.default_rng(4), stamp_s=1.25)
    replay = scanner.scan_from_ranges(pose, scan.ranges, stamp_s=1.25)
    assert replay.ranges.tobytes() == scan.ranges.tobytes()  # NaN dropouts and inf included
    assert replay.intensities.tobytes() == scan.intensities.tobytes()
    assert (replay.stamp_s, replay.sensor_pose, replay.angle_max) == (
        scan.stamp_s,
        scan.sensor_pose,
        scan.angle_max,
    )
    with pytest.raises(ValueError, match=r"\(181,\)"):
        scanner.scan_from_ranges(pose, scan.ranges[:-1])


def test_grazing_beams_return_nothing_beyond_the_limit() -> None:
    """A wall x = 3 meets the beam at θ with incidence θ: beyond the limit, no return."""
    wall = Clutter(segments=np.array([[[3.0, -20.0], [3.0, 20.0]]]))
    spec = LaserSpec.preset("sick-lms200-1deg", noise_sigma_m=0.0, range_max_m=30.0)
    limited = dataclasses.replace(spec, grazing_limit_rad=math.radians(60.0))
    angles = spec.angles_rad
    for scanner_spec, limit in ((spec, 90.0), (limited, 60.0)):
        ranges, hit = LaserScanner(scanner_spec).true_ranges(
            (0.0, 0.0, 0.0), np.zeros((0, 2, 2)), wall
        )
        seen = np.abs(angles) <= math.radians(limit) - 1e-9
        seen &= np.abs(angles) < math.atan2(20.0, 3.0)
        np.testing.assert_allclose(ranges[seen], 3.0 / np.cos(angles[seen]))
        assert np.isinf(ranges[~seen & (np.abs(angles) > math.radians(limit) + 1e-9)]).all()
        assert (hit[np.isinf(ranges)] == -1).all()


def test_incidence_on_a_circle_is_the_analytic_one() -> None:
    """A beam passing b from a circle's centre meets it at cos(incidence) = sqrt(1 - (b/r)²)."""
    offsets = np.array([0.0, 0.05, 0.1, 0.15])
    origin = np.zeros(2)
    directions = np.tile([1.0, 0.0], (len(offsets), 1))
    circles = np.array([[2.0, -b, 0.2] for b in offsets])
    for k, b in enumerate(offsets):
        ranges, hit = cast_rays(
            origin, directions[k : k + 1], np.zeros((0, 2, 2)), circles[k : k + 1]
        )
        cosine = incidence_cosine(origin, directions[k : k + 1], ranges, hit, np.zeros((0, 2, 2)),
                                  circles[k : k + 1])  # fmt: skip
        assert cosine[0] == pytest.approx(math.sqrt(1 - (b / 0.2) ** 2), abs=1e-12)


@pytest.mark.parametrize(
    ("name", "beams", "fov_deg", "rate_hz", "range_max_m"),
    [("hokuyo-urg-04lx", 512, 180.0, 10.0, 5.6), ("hokuyo-270deg-7.5hz", 768, 270.0, 7.5, 11.0)],
)
def test_logs_like_presets_are_the_shared_logs_scanners(
    name: str, beams: int, fov_deg: float, rate_hz: float, range_max_m: float
) -> None:
    spec = LaserSpec.preset(name)
    assert name in LOGS_LIKE
    assert spec.beams == beams
    assert spec.angle_increment_rad == pytest.approx(2 * math.pi / 1024, rel=1e-12)
    assert math.degrees(spec.angle_min_rad) == pytest.approx(-fov_deg / 2)
    assert (spec.rate_hz, spec.range_max_m) == (rate_hz, range_max_m)


COMPILED_AGREEMENT_M = 1e-12


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_the_compiled_cast_gives_the_numpy_forms_ranges_and_hits(
    preset: str, rng: np.random.Generator
) -> None:
    scanner = LaserScanner(PRESETS[preset])
    for trial in range(40):
        legs = rng.uniform(-3, 3, (1, 1, 2)) + rng.normal(0, 0.003, (300, 2, 2))
        walls = rng.uniform(-4, 4, (6, 2, 2))  # long, some crossing the seam behind the sensor
        # Poles, some at the sensor's side of a beam by less than a radius (grazed).
        poles = np.column_stack([rng.uniform(-4, 4, (12, 2)), rng.uniform(0.01, 0.2, 12)])
        clutter = Clutter(circles=poles, segments=walls) if trial % 2 else None
        pose = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-np.pi, np.pi))
        compiled, compiled_hit = scanner.true_ranges(pose, legs, clutter)
        numpy_, numpy_hit = scanner.true_ranges(pose, legs, clutter, compiled=False)
        assert np.array_equal(np.isinf(compiled), np.isinf(numpy_))
        finite = np.isfinite(numpy_)
        np.testing.assert_allclose(
            compiled[finite], numpy_[finite], rtol=0, atol=COMPILED_AGREEMENT_M
        )
        np.testing.assert_array_equal(compiled_hit, numpy_hit)


def test_a_beam_grazing_a_circle_agrees_with_the_closed_form() -> None:
    # The beam along +x passes the circle's edge within 1e-9 of tangency: the cross
    # product keeps the root exact where |c - o|² - (d·(c - o))² would cancel.
    spec = LaserSpec("one", 0.0, 0.0, 0.01, 10.0, 0.0, 8.0, noise_sigma_m=0.0, quantisation_m=0.0)
    scanner = LaserScanner(spec)
    r, gap = 0.05, 1e-9
    pole = Clutter(circles=np.array([[3.0, r - gap, r]]))
    expected = 3.0 - math.sqrt(r**2 - (r - gap) ** 2)
    for compiled in (True, False):
        ranges, _ = scanner.true_ranges(
            (0.0, 0.0, 0.0), np.zeros((0, 2, 2)), pole, compiled=compiled
        )
        assert ranges[0] == pytest.approx(expected, abs=1e-12)
