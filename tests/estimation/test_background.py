"""The static world model: what stands still becomes background, at the same pace at any rate."""

from __future__ import annotations

import math

import numpy as np
import pytest

from estimation.background import BackgroundParameters, LogFreeSpace, StaticWorldModel
from estimation.legs import LegCandidate, detect_legs
from robot.laser import Clutter, LaserScanner, LaserSpec

POLE = Clutter(circles=np.array([[3.0, 0.5, 0.03]]))


def _pole_candidate(model: StaticWorldModel, scan) -> LegCandidate:  # type: ignore[no-untyped-def]
    candidates = detect_legs(scan)
    assert len(candidates) == 1
    return candidates[0]


@pytest.mark.parametrize("rate_hz", [7.5, 75.0])
def test_a_still_pole_becomes_background_after_the_same_time_at_any_rate(rate_hz: float) -> None:
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=rate_hz, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    parameters = BackgroundParameters()
    model = StaticWorldModel(parameters)
    rng = np.random.default_rng(0)
    # A cell hit at every scan reaches the threshold after tau ln(1 / (1 - threshold)).
    expected = parameters.time_constant_s * math.log(1 / (1 - parameters.threshold))
    became = None
    for k in range(int(4 * expected * rate_hz)):
        scan = scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=k / rate_hz,
                            clutter=POLE)  # fmt: skip
        if became is None and model.on_background([_pole_candidate(model, scan)])[0]:
            became = scan.stamp_s
        model.update(scan)
    assert became is not None
    assert became == pytest.approx(expected, abs=1.5 / rate_hz + 0.05)


def test_a_walking_foot_never_becomes_background_and_a_moved_pole_is_forgotten() -> None:
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=10.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    model = StaticWorldModel()
    rng = np.random.default_rng(0)
    t = 0.0
    # A foot standing 0.7 s at each step, 0.7 m apart, across the view.
    for step in range(8):
        foot = Clutter(circles=np.array([[3.0, -2.0 + 0.7 * step, 0.05]]))
        for _ in range(7):
            scan = scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=t,
                                clutter=foot)  # fmt: skip
            assert not any(model.on_background(detect_legs(scan)))
            model.update(scan)
            t += 0.1
    # A pole that stood for 10 s, then is moved away: its place is free again.
    for _ in range(100):
        model.update(scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=t,
                                  clutter=POLE))  # fmt: skip
        t += 0.1
    assert model.is_static(np.array([[3.0, 0.5]]))[0]
    for _ in range(100):
        model.update(scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=t))
        t += 0.1
    assert not model.is_static(np.array([[3.0, 0.5]]))[0]


def test_the_map_is_in_the_fixed_frame_so_it_follows_a_moving_sensor() -> None:
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=10.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    model = StaticWorldModel()
    rng = np.random.default_rng(0)
    for k in range(60):  # the sensor drives 1.2 m and turns 0.3 rad
        pose = (0.02 * k, 0.0, 0.005 * k)
        model.update(scanner.scan(pose, np.zeros((0, 2, 2)), rng, stamp_s=0.1 * k, clutter=POLE))
    assert model.is_static(np.array([[3.0, 0.5]]))[0]
    assert not model.is_static(np.array([[2.0, 0.5], [3.0, 1.0]])).any()


def test_background_parameters_name_the_bad_value() -> None:
    with pytest.raises(ValueError, match=r"threshold must be in \(0, 0.999\], got 1.5"):
        BackgroundParameters(threshold=1.5)


def test_thin_poles_far_away_among_walkers_become_background(human) -> None:  # type: ignore[no-untyped-def]
    # pedlab bench's crowd: five walkers crossing the view of a 1° scanner, poles of 2-3 cm
    # behind them at 6-7 m, where a beam is 10-12 cm wide. A pole there is hit at its edge by
    # one beam, its returns wander between neighbouring cells, and the walkers hide it now and
    # then: per cell, without a wide beam's returns spreading to the cells around, a fifth of
    # those candidates are still not background after 3 s.
    from validation.bench import crowd_scans

    model = StaticWorldModel()
    background: list[bool] = []
    for scan in crowd_scans(human, 5, 30, np.random.default_rng(0)):
        far = [c for c in detect_legs(scan) if c.position[0] > 6.0]  # poles only
        if scan.stamp_s > 3.0:
            background += model.on_background(far)
        model.update(scan)
    assert len(background) > 500
    assert np.mean(background) >= 0.99


def test_seen_free_is_where_a_remembered_beam_passed_by() -> None:
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=10.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    rng = np.random.default_rng(0)
    wall = Clutter(segments=np.array([[[4.0, -2.0], [4.0, 2.0]]]))
    model = StaticWorldModel(BackgroundParameters(free_memory_s=1.0))
    for k in range(5):
        model.update(scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=0.1 * k,
                                  clutter=wall))  # fmt: skip
    # Before the wall on a beam: passed; on it, behind it, out of the view, far in no-return
    # space, or between two beams (1° beams are 3.5 cm apart at 2 m): not.
    on_beam = [2.0, 2.0 * np.tan(np.radians(9.0))]
    between = [2.0, 2.0 * np.tan(np.radians(9.5))]
    points = np.array([on_beam, [3.95, 0.0], [4.5, 0.0], [-1.0, 0.0], [2.0, 5.0], between])
    np.testing.assert_array_equal(
        model.seen_free(points), [True, False, False, False, False, False]
    )
    # A beam with no return saw empty space near the scanner, where nothing drops out.
    near_no_return = np.array([[3.0 * np.cos(np.radians(70.0)), 3.0 * np.sin(np.radians(70.0))]])
    assert model.seen_free(near_no_return)[0]
    # A scanner that always returns within range may count any "no return" as empty space.
    trusting = StaticWorldModel(BackgroundParameters(no_return_is_free=True))
    trusting.update(scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=0.0,
                                 clutter=wall))  # fmt: skip
    far = [5.0 * np.cos(np.radians(70.0)), 5.0 * np.sin(np.radians(70.0))]
    np.testing.assert_array_equal(
        trusting.seen_free(np.array([on_beam, far]), at_least_s=0.0), [True, True]
    )
    # The memory is the last free_memory_s of scans; a disabled map never says "not free".
    model.update(scanner.scan((0.0, 0.0, np.pi), np.zeros((0, 2, 2)), rng, stamp_s=9.0))
    assert not model.seen_free(points[:1])[0]  # seen free only by scans now forgotten
    off = StaticWorldModel(BackgroundParameters(enabled=False))
    assert off.seen_free(points).all()


def test_a_place_is_seen_free_only_when_beams_passed_it_for_long_enough() -> None:
    """free_min_s: a driving robot's beam slipping past a thin leg is no place left empty."""
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=20.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    rng = np.random.default_rng(0)
    wall = Clutter(segments=np.array([[[4.0, -2.0], [4.0, 2.0]]]))
    pole = Clutter(circles=np.array([[2.0, 0.0, 0.05]]), segments=wall.segments)
    model = StaticWorldModel(BackgroundParameters(free_memory_s=3.0, free_min_s=0.4))
    point = np.array([[2.0, 0.0]])

    def at(k: int) -> tuple[float, float, float]:
        return (0.002 * k, 0.0, 0.0)  # driving at 4 cm/s

    for k in range(20):  # 1 s with the pole there, then 0.25 s (5 scans) without it
        clutter = pole if k < 15 else wall
        model.update(scanner.scan(at(k), np.zeros((0, 2, 2)), rng, stamp_s=0.05 * k,
                                  clutter=clutter))  # fmt: skip
    assert not model.seen_free(point)[0]  # 0.25 s < 0.4 s
    assert model.seen_free(point, at_least_s=0.2)[0]
    for k in range(20, 24):
        model.update(scanner.scan(at(k), np.zeros((0, 2, 2)), rng, stamp_s=0.05 * k,
                                  clutter=wall))  # fmt: skip
    assert model.seen_free(point)[0]  # now 0.45 s of scans saw it empty
    # A still sensor's one scan is evidence enough.
    still = StaticWorldModel(BackgroundParameters(free_min_s=0.4))
    still.update(scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, clutter=wall))
    assert still.seen_free(point)[0]


def test_a_whole_log_says_where_a_place_was_vacated_and_how_often_it_was_hit() -> None:
    """LogFreeSpace over 10 s at 10 Hz, in front of a wall.

    A pole stands for the first 2 s and is taken away, a chair leg stays, another flickers (hit
    in every fourth scan); each on a beam, 2.2 m away.
    """
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=10.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    rng = np.random.default_rng(0)
    wall = np.array([[[4.0, -2.0], [4.0, 2.0]]])
    taken, stays, flicker = (
        [2.2 * math.cos(a), 2.2 * math.sin(a), 0.05]
        for a in (0.0, math.radians(20.0), -math.radians(20.0))
    )
    scans = []
    for k in range(100):
        circles = [stays] + ([taken] if k < 20 else []) + ([flicker] if k % 4 == 0 else [])
        clutter = Clutter(circles=np.array(circles), segments=wall)
        scans.append(scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=0.1 * k,
                                  clutter=clutter))  # fmt: skip
    log = LogFreeSpace(scans)
    # Each leg's near side, where the beam towards its centre hits it, and a point out of view.
    centres = np.array([taken[:2], stays[:2], flicker[:2]])
    near_side = centres * (1.0 - 0.05 / np.hypot(*centres.T))[:, None]
    points = np.vstack([near_side, [[-1.0, 0.0]]])
    free = log.free_at(points)
    assert free.shape == (100, 4)
    np.testing.assert_array_equal(free[:, 0], np.arange(100) >= 20)  # the wall seen through
    assert not free[:, 1].any() and not free[:, 3].any()  # a leg that stays; out of view
    np.testing.assert_array_equal(free[:, 2], np.arange(100) % 4 != 0)
    # Vacated: free on end for the run asked (7.9 s for the pole; 0.2 s for the flicker).
    run, share, hit_s = log.summary(points)
    np.testing.assert_array_equal(run >= 1.0, [True, False, False, False])
    np.testing.assert_array_equal(run >= 0.2 - 1e-9, [True, False, True, False])
    assert run[0] < 8.0
    np.testing.assert_allclose(share, [0.2, 1.0, 0.25, 0.0])
    np.testing.assert_allclose(hit_s, [2.0, 10.0, 2.5, 0.0])


def test_a_driving_robots_log_is_asked_only_of_the_scans_its_drift_leaves_in_register() -> None:
    """A robot drives 4 m past a pole at 0.4 m/s, its recorded heading drifting 1° a metre.

    Far along its path the pole seems to have moved, and its place seems free (17 scans of
    100). Asked about the first scan, only the scans within the drift's allowance count: the
    pole's place is hit in every one of them, and never free.
    """
    import dataclasses

    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=10.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    rng = np.random.default_rng(0)
    clutter = Clutter(
        circles=np.array([[1.0, 2.0, 0.05]]), segments=np.array([[[-5.0, 4.0], [9.0, 4.0]]])
    )
    scans = []
    for k in range(100):
        x = 0.04 * k
        scan = scanner.scan((x, 0.0, math.pi / 2), np.zeros((0, 2, 2)), rng, stamp_s=0.1 * k,
                            clutter=clutter)  # fmt: skip
        drift = math.radians(1.0) * x  # the recorded heading, off by 1° a metre driven
        scans.append(dataclasses.replace(scan, sensor_pose=(x, 0.0, math.pi / 2 + drift)))
    log = LogFreeSpace(scans)
    near_side = np.array([[1.0 - 0.05 * 1.0 / math.sqrt(5.0), 2.0 - 0.05 * 2.0 / math.sqrt(5.0)]])
    assert log.free_at(near_side).sum() >= 10  # every scan asked: the drifted ones see through
    assert not log.free_at(near_side, at=0).any()
    _, share, _ = log.summary(near_side)
    _, share_in_register, hit_s = log.summary(near_side, at=0)
    assert share[0] < 0.8 and share_in_register[0] == 1.0 and hit_s[0] > 0.5


def test_a_thin_leg_caught_now_and_then_has_been_hit_all_along_and_a_footprint_not() -> None:
    """hit_since: how long the beams have been hitting a place.

    A chair tube caught by one scan in five since t = 0 (never static) has been hit since its
    first second; the place a foot stood 0.6 s in, since the foot came.
    """
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=10.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    model = StaticWorldModel()
    rng = np.random.default_rng(0)
    tube = Clutter(circles=np.array([[3.0, 0.0, 0.014]]))  # on the 0° beam
    foot_at, foot = np.array([3.0, -1.0]), Clutter(circles=np.array([[3.0, -1.0, 0.05]]))
    for k in range(60):
        t = k / 10.0
        shown = [c for c, on in ((tube, k % 5 == 0), (foot, 3.0 <= t < 3.6)) if on]
        circles = np.vstack([c.circles for c in shown]) if shown else np.zeros((0, 3))
        model.update(scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=t,
                                  clutter=Clutter(circles=circles)))  # fmt: skip
    assert not model.is_static(np.array([[2.986, 0.0]]))[0]  # too rarely hit to be background
    since = model.hit_since(np.array([[2.986, 0.0], foot_at - (0.05, 0.0), [3.0, 2.0]]))
    # Hit since its hits lifted its cell's score to 0.05 (the third hit); the footprint since
    # the foot came (its third scan).
    assert since[0] <= 1.0
    assert since[1] == pytest.approx(3.1, abs=0.15)
    assert since[2] == np.inf


def test_a_driving_robots_old_scans_show_nothing_free_where_its_odometry_may_have_drifted() -> None:
    """heading_drift_rad_per_sqrt_m: after 1 m of driving a 3 m range is 3 cm uncertain."""
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=20.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    rng = np.random.default_rng(0)
    wall = Clutter(segments=np.array([[[6.0, -4.0], [6.0, 4.0]]]))
    point = np.array([[3.0, 3.0 * np.tan(np.radians(10.0))]])  # on beam 100 at the start

    def drive(parameters: BackgroundParameters) -> StaticWorldModel:
        model = StaticWorldModel(parameters)
        for k in range(20):  # 1 s standing, the point seen free by 20 scans
            model.update(scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng,
                                      stamp_s=0.05 * k, clutter=wall))  # fmt: skip
        for k in range(20, 40):  # then 1 s driving 1 m away from it, blind to it
            pose = (-0.05 * (k - 19), 0.0, np.pi)
            model.update(scanner.scan(pose, np.zeros((0, 2, 2)), rng, stamp_s=0.05 * k,
                                      clutter=wall))  # fmt: skip
        return model

    exact = drive(BackgroundParameters(free_memory_s=3.0, heading_drift_rad_per_sqrt_m=0.0))
    assert exact.seen_free(point, at_least_s=0.4)[0]  # perfect odometry: the old scans count
    # 0.01 rad/√m after 1 m: 3 cm at 4 m from where the robot is now > free_drift_m.
    drifting = drive(BackgroundParameters(free_memory_s=3.0))
    assert not drifting.seen_free(point, at_least_s=0.4)[0]
    # Tolerating 5 cm of drift, they count again.
    tolerant = drive(BackgroundParameters(free_memory_s=3.0, free_drift_m=0.05))
    assert tolerant.seen_free(point, at_least_s=0.4)[0]


def _office_drive(rng: np.random.Generator, scans: int = 240) -> list:  # type: ignore[type-arg]
    """Scans of an office from a sensor that drives and turns, with walkers' legs about."""
    from world import Scene

    office = Scene.preset("office")
    scanner = LaserScanner(LaserSpec.preset("sick-lms200-1deg", dropout_probability=0.02))
    out = []
    for k in range(scans):
        t = k / 75.0
        pose = (-2.0 + 0.4 * t, 0.3 * math.sin(t), 0.2 * math.sin(0.7 * t))
        legs = []
        for j in range(3):  # three pairs of legs crossing the room
            x, y = -1.0 + 0.8 * t * (1 if j % 2 else -1) + j, -1.5 + j
            for dx in (0.0, 0.25 * abs(math.sin(3 * t + j))):
                angles = np.linspace(0, 2 * np.pi, 24, endpoint=False)
                ring = np.column_stack([x + dx + 0.05 * np.cos(angles), y + 0.05 * np.sin(angles)])
                legs.append(np.stack([ring, np.roll(ring, -1, axis=0)], axis=1))
        out.append(scanner.scan(pose, np.concatenate(legs), rng, stamp_s=t, clutter=office))
    return out


def test_the_compiled_map_learns_and_answers_as_the_numpy_form(
    rng: np.random.Generator,
) -> None:
    from pathlib import Path

    from robot.recording import read_log

    logged = read_log(Path(__file__).parents[1] / "data" / "real-logs" / "positive_4.bag")
    for scans in (_office_drive(rng), logged.scans[:200]):
        compiled, reference = StaticWorldModel(), StaticWorldModel()
        answers = []
        for k, scan in enumerate(scans):
            compiled.update(scan)
            reference.update(scan, compiled=False)
            np.testing.assert_array_equal(compiled._keys, reference._keys)
            for name in ("_score", "_since", "_last_hit"):
                np.testing.assert_allclose(
                    getattr(compiled, name), getattr(reference, name), rtol=0, atol=1e-12
                )
            if k % 10 == 0:
                asked = np.concatenate([rng.uniform(-5, 5, (40, 2)), scan.points_in_world()])
                for at_least_s in (None, 0.0, 0.3):
                    answer = compiled.seen_free(asked, at_least_s=at_least_s)
                    np.testing.assert_array_equal(
                        answer, reference.seen_free(asked, at_least_s=at_least_s, compiled=False)
                    )
                    answers.append(answer)
        seen = np.concatenate(answers)
        assert 0.05 < seen.mean() < 0.95  # both answers are asked about
        assert compiled.static_cells().shape[0] > 20  # and the map learned furniture or walls
