"""Logs as robots record them: a real ROS 1 bag, ROS 2 bags written here, and bad logs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from common.planar import compose, invert
from robot.errors import LogError
from robot.recording import laser_scan_topics, read_log

REAL_LOG = Path(__file__).parents[1] / "data" / "real-logs" / "positive_4.bag"
TYPES = get_typestore(Stores.ROS2_HUMBLE)


def _scan_message(stamp_s: float, ranges: list[float], angle_max: float | None = None):  # type: ignore[no-untyped-def]
    Time = TYPES.types["builtin_interfaces/msg/Time"]
    Header = TYPES.types["std_msgs/msg/Header"]
    LaserScan = TYPES.types["sensor_msgs/msg/LaserScan"]
    increment = 0.01
    n = len(ranges)
    stamp = Time(sec=int(stamp_s), nanosec=int((stamp_s % 1) * 1e9))
    return LaserScan(
        header=Header(stamp=stamp, frame_id="laser"),
        angle_min=-0.5, angle_max=-0.5 + increment * (n - 1) if angle_max is None else angle_max,
        angle_increment=increment, time_increment=0.0, scan_time=0.1, range_min=0.05,
        range_max=10.0, ranges=np.asarray(ranges, dtype=np.float32),
        intensities=np.zeros(0, dtype=np.float32),
    )  # fmt: skip


def _tf_message(stamp_s: float, parent: str, child: str, x: float, y: float, yaw: float):  # type: ignore[no-untyped-def]
    t = TYPES.types
    stamp = t["builtin_interfaces/msg/Time"](sec=int(stamp_s), nanosec=int((stamp_s % 1) * 1e9))
    transform = t["geometry_msgs/msg/TransformStamped"](
        header=t["std_msgs/msg/Header"](stamp=stamp, frame_id=parent),
        child_frame_id=child,
        transform=t["geometry_msgs/msg/Transform"](
            translation=t["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0),
            rotation=t["geometry_msgs/msg/Quaternion"](
                x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
            ),
        ),
    )
    return t["tf2_msgs/msg/TFMessage"](transforms=[transform])


def write_bag(folder: Path, topics: dict[str, list], storage: str = "mcap") -> Path:  # type: ignore[type-arg]
    """A ROS 2 bag with the given messages per topic (LaserScan or TFMessage)."""
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(folder, version=8, storage_plugin=plugin) as writer:
        for topic, messages in topics.items():
            kind = "tf2_msgs/msg/TFMessage" if "tf" in topic else "sensor_msgs/msg/LaserScan"
            connection = writer.add_connection(topic, kind, typestore=TYPES)
            for message in messages:
                stamp = (
                    message.header.stamp
                    if kind.startswith("sensor")
                    else (message.transforms[0].header.stamp)
                )
                writer.write(
                    connection,
                    stamp.sec * 1_000_000_000 + stamp.nanosec,
                    TYPES.serialize_cdr(message, kind),
                )
    return folder


def test_a_real_ros1_bag_reads_with_its_topic_and_no_tf() -> None:
    assert laser_scan_topics(REAL_LOG) == ["right_scan"]
    log = read_log(REAL_LOG, topic="/right_scan")  # a leading slash is forgiven
    assert log.topic == "right_scan" and len(log.scans) == 307
    assert not log.has_tf and log.frame == "right_laser" and "sensor frame" in log.frame_note
    assert log.rate_hz == pytest.approx(7.5, abs=0.1)
    assert all(s.sensor_pose == (0.0, 0.0, 0.0) for s in log.scans)
    ranges = np.concatenate([s.ranges for s in log.scans])
    assert not np.any(ranges == 0.0)  # the driver's 0 for "no return" is inf (REP-117)
    assert np.isposinf(ranges).mean() > 0.01


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_tf_gives_each_scan_its_pose_in_the_fixed_frame(tmp_path: Path, storage: str) -> None:
    scans = [_scan_message(10.0 + 0.1 * k, [2.0] * 11) for k in range(5)]
    odometry = [
        _tf_message(10.0 + 0.2 * k, "odom", "base_link", 0.5 * k, 0.0, 0.1 * k) for k in range(3)
    ]
    static = [_tf_message(10.0, "base_link", "laser", 0.2, 0.0, 0.0)]
    bag = write_bag(tmp_path / "bag", {"front": scans, "/tf": odometry, "/tf_static": static},
                    storage)  # fmt: skip
    log = read_log(bag)
    assert log.has_tf and log.frame == "odom" and log.sensor_frame == "laser"
    for scan, base in zip(log.scans, log.bases, strict=True):
        # odom → base_link interpolated in time, then the static mount
        w = (scan.stamp_s - 10.0) / 0.2
        expected = compose((0.5 * w, 0.0, 0.1 * w), (0.2, 0.0, 0.0))
        np.testing.assert_allclose(scan.sensor_pose, expected, atol=1e-6)
        assert base is not None and base.x_m == pytest.approx(0.5 * w, abs=1e-6)
    np.testing.assert_allclose(compose(invert((1.0, 2.0, 0.7)), (1.0, 2.0, 0.7)), 0, atol=1e-12)
    # A sensor frame asked for that the tf does not hold is a mistake, not a still sensor.
    with pytest.raises(LogError, match=r"the sensor frame 'lidar' asked is not in the log's tf"):
        read_log(bag, sensor_frame="lidar")


def _bad_logs(tmp_path: Path) -> dict[str, tuple[Path, dict[str, str], str]]:
    text = tmp_path / "notes.bag"
    text.write_text("these are not the scans you are looking for\n")
    truncated = tmp_path / "truncated.bag"
    truncated.write_bytes(REAL_LOG.read_bytes()[:200_000])
    empty = write_bag(tmp_path / "empty", {"/scan": []})
    zero = write_bag(tmp_path / "zero", {"/scan": [_scan_message(1.0, [])]})
    mismatch = write_bag(tmp_path / "mismatch", {"/scan": [_scan_message(1.0, [1.0] * 10, 0.5)]})
    two = write_bag(tmp_path / "two", {"/front": [_scan_message(1.0, [1.0] * 3)],
                                       "/rear": [_scan_message(1.0, [1.0] * 3)]})  # fmt: skip
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    folder = tmp_path / "just a folder"
    folder.mkdir()
    (folder / "scan.db3.bak").write_text("x")
    return {
        "text": (text, {}, "cannot be read as a ROS 1 bag"),
        "truncated": (truncated, {}, "cannot be read as a ROS 1 bag"),
        "empty log": (empty, {}, "holds no scans"),
        "zero beams": (zero, {}, "has no beams"),
        "ranges and angles": (mismatch, {}, "has 10 ranges, but its angle fields"),
        "several topics": (two, {}, r"several LaserScan topics, choose one with --topic"),
        "wrong topic": (two, {"topic": "/scan"}, r"has no LaserScan topic '/scan'"),
        "not a log": (plain, {}, "not a laser log; expected a ROS 1 bag"),
        "a folder": (folder, {}, "a folder without metadata.yaml, not a ROS 2 bag; expected"),
    }


BAD = ["text", "truncated", "empty log", "zero beams", "ranges and angles", "several topics",
       "wrong topic", "not a log", "a folder"]  # fmt: skip


@pytest.mark.parametrize("case", BAD)
def test_a_bad_log_raises_one_log_error_naming_the_file(tmp_path: Path, case: str) -> None:
    path, options, message = _bad_logs(tmp_path)[case]
    with pytest.raises(LogError, match=message) as caught:
        read_log(path, **options)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)


@pytest.mark.parametrize("case", BAD)
def test_pedlab_track_on_a_bad_log_exits_2_with_one_line_and_writes_nothing(
    tmp_path: Path, case: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from validation.cli import main

    path, options, message = _bad_logs(tmp_path)[case]
    out = tmp_path / "out"
    args = ["track", str(path), "-o", str(out / "t.parquet"), "--plot", str(out / "t.png")]
    args += ["--topic", options["topic"]] if "topic" in options else []
    assert main(args) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pedlab track: error: ")
    assert message.split(r"\(")[0].replace("\\", "") in lines[-1]
    assert not out.exists()
