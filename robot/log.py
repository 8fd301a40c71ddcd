"""Scan logs as MCAP with ROS 2 messages, so Foxglove and ROS 2 tools open them.

Topics written:

- ``/scan``: ``sensor_msgs/msg/LaserScan``, one message per scan, ``header.frame_id`` the
  sensor frame (``laser``);
- ``/tf``: ``tf2_msgs/msg/TFMessage`` with ``odom`` → ``base_footprint`` (the robot's pose in
  the world frame W, here called ``odom``) at each scan;
- ``/tf_static``: ``base_footprint`` → ``laser`` once, from the PowerBot URDF.

:func:`read_scans` reads the scans back into :class:`~robot.laser.Scan` objects, taking the
sensor pose from tf when it is there, through :func:`robot.recording.read_log` (which reads
real robots' ROS 1 and ROS 2 bags too).
"""

from __future__ import annotations

import io
import json
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mcap_ros2.writer import Writer

from common.files import pedlab_version, write_atomic
from robot.base import BaseState
from robot.laser import Scan
from robot.recording import read_log

__all__ = [
    "LASER_SCAN_MSGDEF",
    "TF_MESSAGE_MSGDEF",
    "LoggedScan",
    "mcap_bytes",
    "read_scans",
    "write_scans",
]

_TIME = """================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec"""
_HEADER = f"""================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
{_TIME}"""

LASER_SCAN_MSGDEF = f"""std_msgs/Header header
float32 angle_min
float32 angle_max
float32 angle_increment
float32 time_increment
float32 scan_time
float32 range_min
float32 range_max
float32[] ranges
float32[] intensities
{_HEADER}"""
"""The ROS 2 ``sensor_msgs/msg/LaserScan`` definition, with its dependencies."""

TF_MESSAGE_MSGDEF = f"""geometry_msgs/TransformStamped[] transforms
================================================================================
MSG: geometry_msgs/TransformStamped
std_msgs/Header header
string child_frame_id
geometry_msgs/Transform transform
================================================================================
MSG: geometry_msgs/Transform
geometry_msgs/Vector3 translation
geometry_msgs/Quaternion rotation
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
{_HEADER}"""
"""The ROS 2 ``tf2_msgs/msg/TFMessage`` definition, with its dependencies."""


@dataclass(frozen=True)
class LoggedScan:
    """A scan and the robot's pose when it was taken.

    Attributes:
        scan: The scan.
        base: The robot base's state in the world (``None`` when the log has no tf).
    """

    scan: Scan
    base: BaseState | None


_FOREVER = "\n    sec: 2147483647\n    nsec: 4294967295"
LATCHED_QOS = (
    "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n"
    f"  deadline:{_FOREVER}\n  lifespan:{_FOREVER}\n  liveliness: 1\n"
    f"  liveliness_lease_duration:{_FOREVER}\n  avoid_ros_namespace_conventions: false\n"
)
"""The QoS rosbag2 records for a latched topic (reliable, transient local, depth 1), as its
``offered_qos_profiles`` YAML: players and Foxglove then hand ``/tf_static`` to late
subscribers, as ROS does."""


def _stamp(nanoseconds: int) -> dict[str, int]:
    return {"sec": nanoseconds // 1_000_000_000, "nanosec": nanoseconds % 1_000_000_000}


def _transform(
    parent: str, child: str, stamp_ns: int, xyz: tuple[float, float, float], yaw: float
) -> dict[str, object]:
    return {
        "header": {"stamp": _stamp(stamp_ns), "frame_id": parent},
        "child_frame_id": child,
        "transform": {
            "translation": {"x": xyz[0], "y": xyz[1], "z": xyz[2]},
            "rotation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)},
        },
    }


def write_scans(
    path: str | os.PathLike[str],
    scans: Iterable[LoggedScan],
    *,
    laser_in_base: tuple[float, float, float] | None = None,
    start_ns: int = 0,
    metadata: dict[str, str] | None = None,
) -> Path:
    """Write scans and robot poses to an MCAP file (temporary name, then rename).

    Args:
        path: The ``.mcap`` file.
        scans: The scans in time order, each with the base pose.
        laser_in_base: The laser's position in ``base_footprint`` [m] for ``/tf_static``;
            by default the PowerBot URDF's.
        start_ns: Added to every stamp [ns since the Unix epoch]: 0 keeps the simulation's
            clock (stamps from 0 s, 1970 to a viewer that shows dates).
        metadata: More entries for the file's ``pedlab`` metadata record (e.g. the laser
            spec).
    """
    return write_atomic(
        path,
        mcap_bytes(scans, laser_in_base=laser_in_base, start_ns=start_ns, metadata=metadata),
    )


def mcap_bytes(
    scans: Iterable[LoggedScan],
    *,
    laser_in_base: tuple[float, float, float] | None = None,
    start_ns: int = 0,
    metadata: dict[str, str] | None = None,
) -> bytes:
    """The MCAP file :func:`write_scans` writes, as bytes."""
    if laser_in_base is None:
        from robot.model import PowerBot

        offset = PowerBot.load().transform_laser_to_base[:3, 3]
        laser_in_base = (float(offset[0]), float(offset[1]), float(offset[2]))
    buffer = io.BytesIO()
    writer = Writer(buffer)
    scan_schema = writer.register_msgdef("sensor_msgs/msg/LaserScan", LASER_SCAN_MSGDEF)
    tf_schema = writer.register_msgdef("tf2_msgs/msg/TFMessage", TF_MESSAGE_MSGDEF)
    # /tf_static is latched: its channel carries the QoS. mcap_ros2's Writer registers a
    # channel without metadata on its first message, so it is registered here first
    # (its private fields, of the pinned mcap-ros2-support).
    static_id = writer._writer.register_channel(
        topic="/tf_static",
        message_encoding="cdr",
        schema_id=tf_schema.id,
        metadata={"offered_qos_profiles": LATCHED_QOS},
    )
    writer._channel_ids["/tf_static"] = static_id
    first = True
    for logged in scans:
        scan = logged.scan
        time_ns = int(start_ns) + round(scan.stamp_s * 1e9)
        if first:
            writer.write_message(
                "/tf_static",
                tf_schema,
                {
                    "transforms": [
                        _transform("base_footprint", scan.frame_id, time_ns, laser_in_base, 0.0)
                    ]
                },
                log_time=time_ns,
                publish_time=time_ns,
            )
            first = False
        if logged.base is not None:
            base = logged.base
            writer.write_message(
                "/tf",
                tf_schema,
                {
                    "transforms": [
                        _transform(
                            "odom",
                            "base_footprint",
                            time_ns,
                            (base.x_m, base.y_m, 0.0),
                            base.yaw_rad,
                        )
                    ]
                },
                log_time=time_ns,
                publish_time=time_ns,
            )
        writer.write_message(
            "/scan",
            scan_schema,
            {
                "header": {"stamp": _stamp(time_ns), "frame_id": scan.frame_id},
                "angle_min": scan.angle_min,
                "angle_max": scan.angle_max,
                "angle_increment": scan.angle_increment,
                "time_increment": scan.time_increment,
                "scan_time": scan.scan_time,
                "range_min": scan.range_min,
                "range_max": scan.range_max,
                "ranges": scan.ranges.astype(np.float32).tolist(),
                "intensities": scan.intensities.astype(np.float32).tolist(),
            },
            log_time=time_ns,
            publish_time=time_ns,
        )
    # Where the file came from, for whoever opens it (Foxglove shows metadata records).
    writer.add_metadata(
        "pedlab",
        {
            "pedlab_version": pedlab_version(),
            "frames": "odom -> base_footprint -> the scans' frame_id (tf, /tf_static)",
            "laser_in_base_m": json.dumps(list(laser_in_base)),
            **(metadata or {}),
        },
    )
    writer.finish()
    return buffer.getvalue()


def read_scans(path: str | os.PathLike[str]) -> list[LoggedScan]:
    """Read the log's LaserScan topic (``/scan`` in pedlab's logs) with the robot's poses.

    :func:`robot.recording.read_log` with its defaults: the sensor pose of each scan from tf
    (``odom`` → ``base_footprint`` → the scan's frame), or the origin when the log has no tf.

    Raises:
        LogError: If the file is not a readable log (see :func:`robot.recording.read_log`).
    """
    log = read_log(path)
    bases = log.bases if log.bases else [None] * len(log.scans)
    return [LoggedScan(scan, base) for scan, base in zip(log.scans, bases, strict=True)]
