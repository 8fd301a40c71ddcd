"""MCAP scan logs read back with the mcap reader as ROS 2 LaserScan messages."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.swing import SwingCache
from biped.trajectory import GaitTrajectory
from biped.walk import Walker
from robot.base import BaseState
from robot.laser import LaserSpec
from robot.log import read_scans, write_scans
from robot.survey import WalkScan, out_of_plane_fraction, rear_leg_hidden_fraction, scan_walk


@pytest.fixture(scope="module")
def walk_scans(walk: GaitTrajectory) -> list[WalkScan]:
    spec = LaserSpec.preset("sick-lms200-1deg")
    return scan_walk(walk, spec, BaseState(5.0, 0.0, math.pi), np.random.default_rng(0))


def test_mcap_holds_one_laserscan_per_scan_and_reads_back(
    walk_scans: list[WalkScan], walk: GaitTrajectory, tmp_path: Path
) -> None:
    path = write_scans(tmp_path / "s.mcap", [s.logged for s in walk_scans])
    with path.open("rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None
        schemas = {schema.name for schema in summary.schemas.values()}
        counts = {
            summary.channels[c].topic: n
            for c, n in summary.statistics.channel_message_counts.items()
        }
    assert "sensor_msgs/msg/LaserScan" in schemas and "tf2_msgs/msg/TFMessage" in schemas
    duration = walk.time_s[-1] - walk.time_s[0]
    assert counts["/scan"] == math.floor(duration * 75.0 + 1e-9) == len(walk_scans)
    back = read_scans(path)
    assert len(back) == len(walk_scans)
    for original, reread in zip(walk_scans, back, strict=True):
        assert reread.scan.ranges.tobytes() == original.scan.ranges.tobytes()
        np.testing.assert_allclose(reread.scan.sensor_pose, original.scan.sensor_pose, atol=1e-9)
        assert reread.scan.stamp_s == pytest.approx(original.scan.stamp_s, abs=1e-9)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.mcap"]


@pytest.fixture(scope="module")
def flat_foot_scans(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> list[WalkScan]:
    """The walker without the push-off (its stance heel down until toe-off), head-on."""
    walk = Walker(human, normal_gait, cache=swing_cache, push_off=None).walk(6)
    spec = LaserSpec.preset("sick-lms200-1deg")
    return scan_walk(walk, spec, BaseState(5.0, 0.0, math.pi), np.random.default_rng(0))


def _swinging_hidden(scans: list[WalkScan]) -> float:
    swinging = {1: "right", 2: "right", 3: "left", 4: "left"}
    return float(
        np.mean([s.beams_on[swinging[s.stage]] == 0 for s in scans if s.stage in swinging])
    )


def test_the_rear_leg_is_hidden_during_part_of_its_swing(
    flat_foot_scans: list[WalkScan], walk_scans: list[WalkScan]
) -> None:
    """The seed's premise, on a walk coming head-on at the robot, 5 m to 2.5 m away.

    It holds for a walker whose stance heel stays down to toe-off: the front leg's cut at
    0.1 m (foot and ankle) hides the rear leg in part of its swing. With the push-off, the
    stance heel rises through the plane in terminal stance and the front leg's cut shrinks
    to the ankle and shank: the rear leg is in view at every scan (measured: 5.5 % of the
    swing's scans hidden without the push-off, none with it).
    """
    assert 0.0 < _swinging_hidden(flat_foot_scans) < 0.5
    assert _swinging_hidden(walk_scans) < 0.02
    # The stance leg, in front while the other swings from behind, is never hidden.
    stance = {1: "left", 2: "left", 3: "right", 4: "right"}
    for scans in (flat_foot_scans, walk_scans):
        assert all(s.beams_on[stance[s.stage]] > 0 for s in scans if s.stage in stance)


def test_rear_leg_hidden_fraction_counts_occlusion_not_feet_above_the_plane(
    flat_foot_scans: list[WalkScan],
) -> None:
    walk_scans = flat_foot_scans
    fractions = rear_leg_hidden_fraction(walk_scans)
    counted = [s for s in walk_scans if s.rear is not None]
    hidden = sum(1 for s in counted if s.beams_on[s.rear] == 0)
    total = sum(
        fractions[stage] * sum(1 for s in counted if s.stage == stage) for stage in fractions
    )
    assert total == pytest.approx(hidden)
    assert 0 < hidden < len(counted)
    lifted = out_of_plane_fraction(walk_scans)
    assert max(lifted.values()) > 0.0  # the swing foot does rise above 0.1 m
    assert lifted[0] == 0.0  # never in double support


def test_the_laser_mount_is_the_static_transform_of_the_scans_frame(
    walk_scans: list[WalkScan], tmp_path: Path
) -> None:
    """A log with other static transforms (an IMU, say) still places the scans right."""
    from mcap_ros2.writer import Writer

    from robot.log import LASER_SCAN_MSGDEF, TF_MESSAGE_MSGDEF

    def transform(parent: str, child: str, x: float, y: float, yaw: float) -> dict[str, object]:
        return {
            "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": parent},
            "child_frame_id": child,
            "transform": {
                "translation": {"x": x, "y": y, "z": 0.0},
                "rotation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)},
            },
        }

    scan = walk_scans[0].scan
    path = tmp_path / "other.mcap"
    with path.open("wb") as stream:
        writer = Writer(stream)
        scan_schema = writer.register_msgdef("sensor_msgs/msg/LaserScan", LASER_SCAN_MSGDEF)
        tf_schema = writer.register_msgdef("tf2_msgs/msg/TFMessage", TF_MESSAGE_MSGDEF)
        static = [
            transform("base_footprint", "laser", 0.251, 0.0, 0.0),
            transform("base_footprint", "imu_link", -0.3, 0.1, 1.0),
        ]
        writer.write_message(
            "/tf_static", tf_schema, {"transforms": static}, log_time=0, publish_time=0
        )
        writer.write_message(
            "/tf",
            tf_schema,
            {"transforms": [transform("odom", "base_footprint", 1.0, 2.0, 0.0)]},
            log_time=0,
            publish_time=0,
        )
        message = {
            "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "laser"},
            "angle_min": scan.angle_min, "angle_max": scan.angle_max,
            "angle_increment": scan.angle_increment, "time_increment": scan.time_increment,
            "scan_time": scan.scan_time, "range_min": scan.range_min, "range_max": scan.range_max,
            "ranges": scan.ranges.tolist(), "intensities": scan.intensities.tolist(),
        }  # fmt: skip
        writer.write_message("/scan", scan_schema, message, log_time=1, publish_time=1)
        writer.finish()
    (logged,) = read_scans(path)
    np.testing.assert_allclose(logged.scan.sensor_pose, (1.251, 2.0, 0.0), atol=1e-12)
