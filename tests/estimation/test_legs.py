"""Leg candidates from scans of known geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from estimation.legs import DetectorParameters, detect_legs
from robot.laser import Clutter, LaserScanner, LaserSpec, Scan


def _circle(cx: float, cy: float, r: float, n: int = 128) -> np.ndarray:
    angles = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    points = np.column_stack([cx + r * np.cos(angles), cy + r * np.sin(angles)])
    return np.stack([points, np.roll(points, -1, axis=0)], axis=1)


@pytest.fixture
def scanner() -> LaserScanner:
    return LaserScanner(
        LaserSpec.preset("sick-lms200-0.5deg", noise_sigma_m=0.0, quantisation_m=0.0)
    )


def test_two_legs_give_two_candidates_with_centres_behind_the_visible_arc(
    scanner: LaserScanner,
) -> None:
    legs = np.concatenate([_circle(2.0, 0.1, 0.05), _circle(2.2, -0.12, 0.05)])
    scan = scanner.scan((0.0, 0.0, 0.0), legs, np.random.default_rng(0))
    candidates = detect_legs(scan)
    assert len(candidates) == 2
    centres = sorted((c.position for c in candidates), key=lambda p: -p[1])
    # The centre correction is biased by up to ~1.5 cm (see estimation.legs).
    np.testing.assert_allclose(centres[0], [2.0, 0.1], atol=0.015)
    np.testing.assert_allclose(centres[1], [2.2, -0.12], atol=0.015)
    assert not any(c.merged for c in candidates)


def test_a_wall_is_not_a_leg_and_a_wide_cluster_is_two_merged_legs(scanner: LaserScanner) -> None:
    wall = np.array([[[3.0, -1.0], [3.0, 1.0]]])
    merged = np.concatenate([_circle(2.0, 0.0, 0.07), _circle(2.03, 0.12, 0.07)])
    scan = scanner.scan((0.0, 0.0, 0.0), np.concatenate([wall, merged]), np.random.default_rng(0))
    candidates = detect_legs(scan)
    assert len(candidates) == 1 and candidates[0].merged
    assert abs(candidates[0].position[1] - 0.06) < 0.05


def test_candidates_are_in_the_world_frame(scanner: LaserScanner) -> None:
    leg = _circle(5.0, 1.0, 0.05)
    scan = scanner.scan((3.0, 1.0, 0.0), leg, np.random.default_rng(0))
    (candidate,) = detect_legs(scan)
    np.testing.assert_allclose(candidate.position, [5.0, 1.0], atol=0.015)
    turned = scanner.scan((5.0, -1.0, math.pi / 2), leg, np.random.default_rng(0))
    (candidate,) = detect_legs(turned)
    np.testing.assert_allclose(candidate.position, [5.0, 1.0], atol=0.015)


def test_invalid_ranges_and_empty_scans_give_no_crash(scanner: LaserScanner) -> None:
    scan = scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), np.random.default_rng(0))
    assert detect_legs(scan) == []
    noisy = LaserScanner(
        LaserSpec.preset("sick-lms200-1deg", dropout_probability=0.3, noise_sigma_m=0.03)
    )
    clutter = Clutter(circles=np.array([[1.5, 0.5, 0.03], [2.5, -0.4, 0.02]]))
    scan = noisy.scan(
        (0.0, 0.0, 0.0), _circle(2.0, 0.0, 0.05), np.random.default_rng(3), clutter=clutter
    )
    for candidate in detect_legs(scan):
        assert np.all(np.isfinite(candidate.position))


def test_invalid_detector_settings_name_the_field() -> None:
    with pytest.raises(ValueError, match="jump_m"):
        DetectorParameters(jump_m=0.0)


def _hokuyo_like() -> LaserScanner:
    """0.35° beams over 180°, as the shared real logs' scanners, without noise."""
    return LaserScanner(
        LaserSpec(
            name="0.35-degree test scanner",
            angle_min_rad=-math.pi / 2,
            angle_max_rad=math.pi / 2,
            angle_increment_rad=math.radians(0.35),
            rate_hz=10.0,
            range_min_m=0.02,
            range_max_m=20.0,
            noise_sigma_m=0.0,
            quantisation_m=0.0,
        )
    )


def test_a_wall_seen_at_a_grazing_angle_gives_no_candidates() -> None:
    # A wall along the beams (x = 0.38 m, y from 1.5 to 3.5 m, as in positive_4): at 80° of
    # bearing its returns are ~8 cm apart along it — one or two per cluster, hopping from
    # scan to scan like feet. A leg's returns lie about one beam footprint apart.
    wall = Clutter(segments=np.array([[[0.38, 1.5], [0.38, 3.5]]]))
    scan = _hokuyo_like().scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), np.random.default_rng(0),
                               clutter=wall)  # fmt: skip
    assert np.isfinite(scan.ranges).sum() > 20
    assert detect_legs(scan) == []
    # The same rules keep a leg standing by that wall.
    leg = _circle(0.6, 2.3, 0.05)
    scan = _hokuyo_like().scan((0.0, 0.0, 0.0), leg, np.random.default_rng(0), clutter=wall)
    (candidate,) = detect_legs(scan)
    np.testing.assert_allclose(candidate.position, [0.6, 2.3], atol=0.02)


@pytest.mark.parametrize(("distance_m", "kept"), [(2.0, False), (5.0, True)])
def test_a_lone_return_is_a_leg_only_where_a_leg_may_catch_one_beam(
    distance_m: float, kept: bool
) -> None:
    # A 1 cm pole catches one 0.35° beam. At 2 m a beam is 1.2 cm wide and a 5 cm leg would
    # have caught four; at 5 m it is 3.1 cm wide, and a leg that far may catch only one.
    pole = Clutter(circles=np.array([[distance_m, 0.0, 0.005]]))
    scan = _hokuyo_like().scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), np.random.default_rng(0),
                               clutter=pole)  # fmt: skip
    assert np.isfinite(scan.ranges).sum() == 1
    assert (len(detect_legs(scan)) == 1) == kept


def _scan_of(clutter: Clutter, spec_name: str = "sick-lms200-1deg") -> Scan:
    spec = LaserSpec.preset(spec_name, noise_sigma_m=0.0, quantisation_m=0.0)
    return LaserScanner(spec).scan(
        (0.0, 0.0, 0.0), np.zeros((0, 2, 2)), np.random.default_rng(0), clutter=clutter
    )


def test_a_wall_broken_into_lone_returns_is_no_leg() -> None:
    """1° beams meet a wall 6 m away at 50°: returns 16 cm apart, each a lone 'leg'."""
    wall = Clutter(segments=np.array([[[3.0, -4.0], [7.0, -4.0]]]))
    scan = _scan_of(wall)
    on_wall = [c for c in detect_legs(scan, DetectorParameters(surface_chain=0))]
    assert len(on_wall) >= 10
    assert detect_legs(scan) == []
    # Two legs 5 m away are never three in a row on one line: both are kept.
    legs = Clutter(circles=np.array([[5.0, 0.0, 0.06], [5.05, 0.25, 0.06]]))
    assert len(detect_legs(_scan_of(legs))) == 2


def test_open_flank_drops_a_piece_of_wall_seen_through_a_gap() -> None:
    """Between two nearer poles a wall shows a leg-sized piece; a leg has a farther flank."""
    gap = Clutter(
        circles=np.array([[2.0, -0.1, 0.05], [2.0, 0.1, 0.05]]),
        segments=np.array([[[4.0, -3.0], [4.0, 3.0]]]),
    )
    scan = _scan_of(gap, "hokuyo-urg-04lx")
    piece = [c for c in detect_legs(scan) if c.position[0] > 3.5]
    assert len(piece) == 1
    kept = detect_legs(scan, DetectorParameters(open_flank=True))
    assert [c for c in kept if c.position[0] > 3.5] == []
    assert len([c for c in kept if c.position[0] < 2.5]) == 2  # the poles stand in front


def _same_candidates(compiled: list, numpy_: list) -> None:  # type: ignore[type-arg]
    assert len(compiled) == len(numpy_)
    for a, b in zip(compiled, numpy_, strict=True):
        np.testing.assert_allclose(a.position, b.position, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.points, b.points, rtol=0, atol=1e-12)
        assert a.width_m == pytest.approx(b.width_m, rel=0, abs=1e-12)
        assert (a.merged, a.first_beam) == (b.merged, b.first_beam)


SETTINGS = [
    DetectorParameters(),
    DetectorParameters(open_flank=True, jump_footprints=2.5, surface_chain=3),
    DetectorParameters(surface_chain=0, max_range_m=4.0),
]


def test_the_compiled_detector_finds_the_numpy_forms_candidates_in_a_real_log() -> None:
    from pathlib import Path

    from robot.recording import read_log

    log = read_log(Path(__file__).parents[1] / "data" / "real-logs" / "positive_4.bag")
    for parameters in SETTINGS:
        for scan in log.scans[::3]:
            _same_candidates(
                detect_legs(scan, parameters), detect_legs(scan, parameters, compiled=False)
            )


def test_the_compiled_detector_finds_the_numpy_forms_candidates_in_an_office(
    rng: np.random.Generator,
) -> None:
    from world import Scene

    office = Scene.preset("office")
    for preset in ("sick-lms200-1deg", "hokuyo-urg-04lx", "hokuyo-270deg-7.5hz"):
        scanner = LaserScanner(LaserSpec.preset(preset))
        for _ in range(30):
            legs = np.concatenate(
                [_circle(*rng.uniform(-3, 3, 2), rng.uniform(0.04, 0.07)) for _ in range(4)]
            )
            pose = (rng.uniform(-2, 2), rng.uniform(-1.5, 1.5), rng.uniform(-np.pi, np.pi))
            scan = scanner.scan(pose, legs, rng, clutter=office)
            for parameters in SETTINGS:
                _same_candidates(
                    detect_legs(scan, parameters), detect_legs(scan, parameters, compiled=False)
                )
