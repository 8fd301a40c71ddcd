"""Several walkers in a scene: per-beam truth, presence, odometry that drifts as √distance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.trajectory import GaitTrajectory, PlacedWalk
from robot.base import BaseState
from robot.laser import LaserSpec
from robot.survey import OdometryNoise, scan_crowd
from world import Pole, Scene, Wall

SPEC = LaserSpec.preset("sick-lms200-1deg", noise_sigma_m=0.0, quantisation_m=0.0, rate_hz=25.0)


@pytest.fixture(scope="module")
def crowd(walk: GaitTrajectory) -> tuple[list[PlacedWalk], Scene]:
    walks = [
        PlacedWalk(walk, (1.5, -1.5, math.pi / 2), 0.0),  # crossing the view
        PlacedWalk(walk, (5.0, 0.8, math.pi), 1.0),  # towards the robot, from 1 s
    ]
    scene = Scene("s", (Wall((7.0, -4.0), (7.0, 4.0)), Pole((3.0, -1.0), 0.1)))
    return walks, scene


def test_every_beam_names_what_it_hit(crowd: tuple[list[PlacedWalk], Scene]) -> None:
    walks, scene = crowd
    scans = scan_crowd(walks, SPEC, BaseState(), np.random.default_rng(0), scene=scene)
    on_items = on_legs = 0
    for crowd_scan in scans:
        scan = crowd_scan.scan
        points = np.column_stack(
            [scan.sensor_pose[0] + scan.ranges * np.cos(scan.angles + scan.sensor_pose[2]),
             scan.sensor_pose[1] + scan.ranges * np.sin(scan.angles + scan.sensor_pose[2])]
        )  # fmt: skip
        item = crowd_scan.beam_item >= 0
        np.testing.assert_allclose(scene.distance(points[item]), 0.0, atol=1e-5)
        person = crowd_scan.beam_person
        assert ((person >= 0) == (crowd_scan.beam_side >= 0)).all()
        assert not (item & (person >= 0)).any()
        for p, placed in enumerate(walks):
            ankles = placed.ankles_at(scan.stamp_s)
            for s, side in enumerate(("left", "right")):
                mine = (person == p) & (crowd_scan.beam_side == s)
                assert mine.sum() == crowd_scan.beams_on[p, s]
                if mine.any():  # the 0.1 m section is of the foot or shank, about the ankle
                    assert np.hypot(*(points[mine] - ankles[side]).T).max() < 0.3
        on_items += int(item.sum())
        on_legs += int((person >= 0).sum())
        assert np.isinf(scan.ranges[(person < 0) & ~item]).all()
    assert on_items > 1000 and on_legs > 1000


def test_a_walker_is_there_from_its_start(crowd: tuple[list[PlacedWalk], Scene]) -> None:
    walks, scene = crowd
    scans = scan_crowd(walks, SPEC, BaseState(), np.random.default_rng(0), scene=scene)
    for crowd_scan in scans:
        t = crowd_scan.scan.stamp_s
        expected = [placed.start_s <= t for placed in walks]
        assert crowd_scan.present.tolist() == expected
        assert (crowd_scan.beams_on[~crowd_scan.present] == 0).all()
    assert scans[0].scan.stamp_s == 0.0
    assert scans[-1].scan.stamp_s <= max(p.end_s for p in walks)


def test_the_same_seed_gives_the_same_scans(crowd: tuple[list[PlacedWalk], Scene]) -> None:
    walks, scene = crowd
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=25.0)
    start = BaseState(v_mps=0.3)
    runs = [
        scan_crowd(walks, spec, start, np.random.default_rng(5), scene=scene,
                   odometry=OdometryNoise())
        for _ in range(2)
    ]  # fmt: skip
    for a, b in zip(*runs, strict=True):
        assert a.scan.ranges.tobytes() == b.scan.ranges.tobytes()
        assert a.logged.base == b.logged.base


def test_odometry_drifts_as_the_root_of_the_distance() -> None:
    noise = OdometryNoise(distance_m_per_sqrt_m=0.02, heading_rad_per_sqrt_m=0.01)
    rng = np.random.default_rng(3)
    dt, v = 0.1, 0.5  # 5 cm a step
    reads = np.array([noise.read(v, 0.0, dt, rng) for _ in range(20000)])
    step = v * dt
    assert np.mean(reads[:, 0]) * dt == pytest.approx(step, rel=1e-3)
    assert np.std(reads[:, 0] * dt) == pytest.approx(0.02 * math.sqrt(step), rel=0.03)
    assert np.std(reads[:, 1] * dt) == pytest.approx(0.01 * math.sqrt(step), rel=0.03)
    # Summed over 1 m in 20 steps, the heading's σ is 0.01 rad whatever the step.
    heading = reads[:, 1].reshape(-1, 20).sum(axis=1) * dt
    assert np.std(heading) == pytest.approx(0.01, rel=0.08)
    with pytest.raises(ValueError, match="heading_rad_per_sqrt_m"):
        OdometryNoise(heading_rad_per_sqrt_m=-1.0)


def test_a_robot_without_odometry_noise_knows_where_it_is(
    crowd: tuple[list[PlacedWalk], Scene],
) -> None:
    walks, scene = crowd
    start = BaseState(v_mps=0.4, omega_radps=0.1)
    scans = scan_crowd(walks, SPEC, start, np.random.default_rng(0), scene=scene, depart_s=0.5)
    assert all(s.logged.base == s.true_base for s in scans)
    assert scans[5].true_base.x_m == 0.0  # standing until 0.5 s
    assert scans[-1].true_base.x_m > 1.0


def test_a_walk_scanned_in_a_scene_labels_legs_furniture_and_walls(walk: GaitTrajectory) -> None:
    from robot.survey import scan_walk

    scene = Scene("s", (Wall((-1.0, -3.0), (-1.0, 3.0)), Pole((2.0, 1.5), 0.1)))
    start = BaseState(5.0, 0.0, math.pi)
    scans = scan_walk(walk, SPEC, start, np.random.default_rng(0), clutter=scene)
    for walk_scan in scans:
        label = walk_scan.beam_label
        assert label is not None and label.dtype == np.int8
        assert (label == 0).sum() == walk_scan.beams_on["left"]
        assert (label == 1).sum() == walk_scan.beams_on["right"]
    every = np.concatenate([s.beam_label for s in scans if s.beam_label is not None])
    assert {2, 3} <= set(np.unique(every).tolist())  # the pole and the wall behind the walker
