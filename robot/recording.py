"""Laser logs as robots record them: ROS 1 bags, ROS 2 bags (sqlite3 or MCAP) and plain MCAP.

:func:`read_log` reads one ``sensor_msgs/LaserScan`` topic through ``rosbags`` and gives each
scan its sensor pose in a fixed frame from the log's tf (``/tf`` and ``/tf_static``, planar:
x, y and yaw of each transform, linearly interpolated in time). Without tf, or when the scan's
frame is not in the tf tree, the sensor frame is the world and :attr:`ScanLog.frame_note` says
so.

Driver conventions met in real logs are mapped to REP-117: a range of 0, below
``range_min`` or above ``range_max`` is "no return" (``inf``); NaN stays a dropout. Any beam
count is accepted as long as the ranges agree with the angle fields (to one beam: drivers
differ on whether ``angle_max`` is the last beam's angle).

Every way a log can be wrong ends in one :class:`LogError` naming the file and what was
expected; nothing is half-read.
"""

from __future__ import annotations

import bisect
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from common.planar import compose, invert
from robot.base import BaseState
from robot.errors import LogError
from robot.laser import Scan

__all__ = ["ScanLog", "laser_scan_topics", "read_log"]

_LASER_SCAN_TYPES = ("sensor_msgs/msg/LaserScan", "sensor_msgs/LaserScan")
_TF_TYPES = ("tf2_msgs/msg/TFMessage", "tf/msg/tfMessage", "tf2_msgs/TFMessage")
_PREFERRED_FIXED_FRAMES = ("odom", "map", "world")
_BASE_FRAMES = ("base_footprint", "base_link")
_BEAM_COUNT_TOLERANCE = 1


@dataclass(frozen=True)
class ScanLog:
    """The scans of one topic of a log, with their sensor poses in one frame.

    Attributes:
        path: The log read.
        topic: The LaserScan topic.
        scans: The scans in time order; each ``sensor_pose`` is in :attr:`frame`.
        frame: The frame the poses (and so the tracks) are in.
        sensor_frame: The scans' frame.
        has_tf: Whether the poses come from the log's tf (else the sensor frame is the world).
        bases: The robot base's pose in :attr:`frame` per scan, where tf gives one (``None``
            otherwise).
        frame_note: One sentence for the user on which frame the output is in.
    """

    path: Path
    topic: str
    scans: list[Scan]
    frame: str
    sensor_frame: str
    has_tf: bool
    bases: list[BaseState | None] = field(default_factory=list)
    frame_note: str = ""

    @property
    def rate_hz(self) -> float:
        """The median scan rate [Hz] (NaN with fewer than two scans)."""
        if len(self.scans) < 2:
            return math.nan
        gaps = np.diff([s.stamp_s for s in self.scans])
        return 1.0 / float(np.median(gaps)) if float(np.median(gaps)) > 0 else math.nan


@dataclass
class _Edge:
    """One parent → child transform over time (planar)."""

    static: bool
    times: list[float] = field(default_factory=list)
    poses: list[tuple[float, float, float]] = field(default_factory=list)

    def at(self, time_s: float) -> tuple[float, float, float]:
        """The transform at ``time_s``: interpolated, held at the ends."""
        if self.static or len(self.times) == 1:
            return self.poses[-1]
        k = bisect.bisect_right(self.times, time_s)
        if k == 0:
            return self.poses[0]
        if k == len(self.times):
            return self.poses[-1]
        t0, t1 = self.times[k - 1], self.times[k]
        w = 0.0 if t1 <= t0 else (time_s - t0) / (t1 - t0)
        (x0, y0, a0), (x1, y1, a1) = self.poses[k - 1], self.poses[k]
        turn = math.remainder(a1 - a0, 2 * math.pi)
        return (x0 + w * (x1 - x0), y0 + w * (y1 - y0), a0 + w * turn)


class _TfTree:
    """A tf tree from a log's ``/tf`` and ``/tf_static``: child → (parent, edge)."""

    def __init__(self) -> None:
        self.edges: dict[str, tuple[str, _Edge]] = {}

    def add(self, message: Any, static: bool) -> None:
        for transform in message.transforms:
            parent = transform.header.frame_id.lstrip("/")
            child = transform.child_frame_id.lstrip("/")
            stamp = transform.header.stamp.sec + transform.header.stamp.nanosec * 1e-9
            t, q = transform.transform.translation, transform.transform.rotation
            yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
            entry = self.edges.get(child)
            if entry is None or entry[0] != parent:
                entry = (parent, _Edge(static))
                self.edges[child] = entry
            edge = entry[1]
            if edge.times and stamp < edge.times[-1]:
                k = bisect.bisect_right(edge.times, stamp)
                edge.times.insert(k, stamp)
                edge.poses.insert(k, (t.x, t.y, yaw))
            else:
                edge.times.append(stamp)
                edge.poses.append((t.x, t.y, yaw))

    @property
    def frames(self) -> set[str]:
        return set(self.edges) | {parent for parent, _ in self.edges.values()}

    def chain(self, frame: str) -> list[str]:
        """``frame`` and its ancestors up to the root."""
        out = [frame]
        while out[-1] in self.edges and len(out) <= len(self.edges):
            out.append(self.edges[out[-1]][0])
        return out

    def root(self, frame: str) -> str:
        return self.chain(frame)[-1]

    def connected(self, a: str, b: str) -> bool:
        return bool(set(self.chain(a)) & set(self.chain(b)))

    def lookup(self, target: str, source: str, time_s: float) -> tuple[float, float, float]:
        """The pose of ``source`` in ``target`` at ``time_s``."""
        up_source, up_target = self.chain(source), self.chain(target)
        common = next(f for f in up_source if f in up_target)
        return compose(
            invert(self._to_ancestor(target, common, time_s)),
            self._to_ancestor(source, common, time_s),
        )

    def _to_ancestor(self, frame: str, ancestor: str, time_s: float) -> tuple[float, float, float]:
        pose = (0.0, 0.0, 0.0)
        while frame != ancestor:
            parent, edge = self.edges[frame]
            pose = compose(edge.at(time_s), pose)
            frame = parent
        return pose


def _open(path: Path) -> Any:
    """An opened-to-be ``AnyReader`` for a ROS 1 bag, a rosbag2 folder, a .db3 or a .mcap."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if not path.exists():
        raise LogError(f"{path}: no such file or folder")
    expected = (
        "expected a ROS 1 bag (.bag), a ROS 2 bag (a folder with metadata.yaml, .db3 or .mcap) "
        "or an MCAP file (.mcap)"
    )
    if path.is_file() and path.suffix not in (".bag", ".mcap", ".db3"):
        raise LogError(f"{path}: not a laser log; {expected}")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise LogError(f"{path}: a folder without metadata.yaml, not a ROS 2 bag; {expected}")
    for mcap_file in [path] if path.suffix == ".mcap" else sorted(path.glob("*.mcap")):
        _check_mcap(mcap_file)
    try:  # bags without embedded message definitions (older rosbag2) use the standard types
        return AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
    except Exception as err:  # rosbags raises many kinds for what it cannot read
        raise LogError(f"{path}: cannot be read as a ROS 1 bag, ROS 2 bag or MCAP: {err}") from err


def _check_mcap(path: Path) -> None:
    """Read an MCAP file through once, checking its chunk and data section CRCs.

    ``rosbags`` does not check them, so a flipped bit in a chunk would be read as data.

    Raises:
        LogError: Naming the file and what is wrong with it.
    """
    from mcap.reader import NonSeekingReader

    try:
        with path.open("rb") as stream:
            for _ in NonSeekingReader(stream, validate_crcs=True).iter_messages():
                pass
    except Exception as err:  # the mcap reader raises several kinds for a damaged file
        raise LogError(f"{path}: a damaged MCAP file ({type(err).__name__}: {err})") from err


def laser_scan_topics(path: str | os.PathLike[str]) -> list[str]:
    """The ``sensor_msgs/LaserScan`` topics of a log, sorted.

    Raises:
        LogError: If the file is not a log that can be read.
    """
    path = Path(path)
    reader = _open(path)
    try:
        with reader:
            return sorted({c.topic for c in reader.connections if c.msgtype in _LASER_SCAN_TYPES})
    except LogError:
        raise
    except Exception as err:  # rosbags raises many kinds for a damaged file
        raise LogError(f"{path}: cannot be read as a ROS 1 bag, ROS 2 bag or MCAP: {err}") from err


def _choose_topic(path: Path, connections: Sequence[Any], topic: str | None) -> str:
    scans = sorted({c.topic for c in connections if c.msgtype in _LASER_SCAN_TYPES})
    if topic is None:
        if len(scans) == 1:
            return scans[0]
        if not scans:
            raise LogError(f"{path}: holds no sensor_msgs/LaserScan topic")
        raise LogError(f"{path}: holds several LaserScan topics, choose one with --topic: {scans}")
    wanted = {topic, topic.lstrip("/"), "/" + topic.lstrip("/")}
    matches = [name for name in scans if name in wanted]
    if not matches:
        raise LogError(f"{path}: has no LaserScan topic {topic!r}; its LaserScan topics: {scans}")
    return matches[0]


def _scan_from_message(path: Path, index: int, msg: Any, frame_id: str) -> Scan:
    """A :class:`Scan` from a LaserScan message, checked and with REP-117 ranges."""
    ranges = np.asarray(msg.ranges, dtype=np.float32)
    stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
    if ranges.size == 0:
        raise LogError(f"{path}: scan {index} (t = {stamp:.3f} s) has no beams")
    increment = float(msg.angle_increment)
    if not (math.isfinite(increment) and increment != 0.0):
        raise LogError(
            f"{path}: scan {index} has angle_increment {increment!r}; it must be finite, not 0"
        )
    expected = round((float(msg.angle_max) - float(msg.angle_min)) / increment) + 1
    if abs(expected - ranges.size) > _BEAM_COUNT_TOLERANCE:
        raise LogError(
            f"{path}: scan {index} has {ranges.size} ranges, but its angle fields (angle_min "
            f"{msg.angle_min:.4f}, angle_max {msg.angle_max:.4f}, angle_increment "
            f"{increment:.6f} rad) give {expected} beams"
        )
    range_min, range_max = float(msg.range_min), float(msg.range_max)
    cleaned = ranges.astype(np.float32, copy=True)
    with np.errstate(invalid="ignore"):
        no_return = np.isfinite(cleaned) & (
            (cleaned <= 0.0) | (cleaned < range_min) | (cleaned > range_max)
        )
    cleaned[no_return] = np.inf  # older drivers write 0 (or range_max + 1) for no return
    intensities = np.asarray(msg.intensities, dtype=np.float32)
    if intensities.shape != cleaned.shape:
        intensities = np.isfinite(cleaned).astype(np.float32)
    return Scan(
        stamp_s=float(stamp),
        frame_id=frame_id,
        angle_min=float(msg.angle_min),
        angle_max=float(msg.angle_max),
        angle_increment=increment,
        time_increment=float(msg.time_increment),
        scan_time=float(msg.scan_time),
        range_min=range_min,
        range_max=range_max,
        ranges=cleaned,
        intensities=intensities,
        sensor_pose=(0.0, 0.0, 0.0),
    )


def _fixed_frame(tree: _TfTree, sensor: str, asked: str | None) -> str | None:
    """The frame to track in: the one asked, else odom/map/world above the sensor, else root."""
    if asked is not None:
        return asked.lstrip("/")
    if sensor not in tree.frames:
        return None
    ancestors = tree.chain(sensor)
    for name in _PREFERRED_FIXED_FRAMES:
        if name in ancestors:
            return name
    return ancestors[-1] if len(ancestors) > 1 else None


def read_log(
    path: str | os.PathLike[str],
    *,
    topic: str | None = None,
    fixed_frame: str | None = None,
    sensor_frame: str | None = None,
) -> ScanLog:
    """Read one LaserScan topic of a log with each scan's sensor pose in a fixed frame.

    Args:
        path: A ROS 1 bag (``.bag``), a ROS 2 bag (its folder, or its ``.db3`` / ``.mcap``), or
            an MCAP file.
        topic: The LaserScan topic (with or without its leading ``/``); by default the log's
            only one.
        fixed_frame: The frame to give poses in (default: ``odom``, ``map`` or ``world`` when
            the sensor's tf chain has one, else its root).
        sensor_frame: The scans' frame in tf (default: each scan's ``header.frame_id``).

    Returns:
        The scans in time order (stamps that go backwards are sorted), with their poses.

    Raises:
        LogError: If the file is not a readable log, the topic is missing or ambiguous, a scan
            is malformed, there are no scans, or an asked-for frame is not in the log's tf.
    """
    path = Path(path)
    name, messages, tree = _messages(path, topic)
    if not messages:
        raise LogError(f"{path}: topic {name!r} holds no scans")
    frame_of_scans = (sensor_frame or messages[0].header.frame_id or "laser").lstrip("/")
    scans = [_scan_from_message(path, k, msg, frame_of_scans) for k, msg in enumerate(messages)]
    scans.sort(key=lambda s: s.stamp_s)
    if sensor_frame is not None and tree.edges and frame_of_scans not in tree.frames:
        raise LogError(
            f"{path}: the sensor frame {frame_of_scans!r} asked is not in the log's tf; tf "
            f"frames in the log: {sorted(tree.frames)}"
        )
    fixed = _fixed_frame(tree, frame_of_scans, fixed_frame)
    if fixed is not None and not (
        frame_of_scans in tree.frames
        and fixed in tree.frames
        and tree.connected(fixed, frame_of_scans)
    ):
        known = sorted(tree.frames) or "none"
        raise LogError(
            f"{path}: no tf from {fixed!r} to the scans' frame {frame_of_scans!r}; "
            f"tf frames in the log: {known}"
        )
    if fixed is None:
        why = "the log has no tf" if not tree.edges else "the scans' frame is not in its tf"
        note = f"{why}: tracks are in the sensor frame {frame_of_scans!r} (a still sensor)"
        return ScanLog(path, name, scans, frame_of_scans, frame_of_scans, False, [], note)
    base_frame = next(
        (f for f in _BASE_FRAMES if f in tree.frames and tree.connected(f, fixed)), None
    )
    posed: list[Scan] = []
    bases: list[BaseState | None] = []
    for scan in scans:
        pose = tree.lookup(fixed, frame_of_scans, scan.stamp_s)
        posed.append(_with_pose(scan, pose))
        if base_frame is not None:
            x, y, yaw = tree.lookup(fixed, base_frame, scan.stamp_s)
            bases.append(BaseState(x, y, yaw))
        else:
            bases.append(None)
    note = f"tracks are in the fixed frame {fixed!r} (sensor frame {frame_of_scans!r}, from tf)"
    return ScanLog(path, name, posed, fixed, frame_of_scans, True, bases, note)


def _messages(path: Path, topic: str | None) -> tuple[str, list[Any], _TfTree]:
    """The chosen topic's name, its messages in log order, and the log's tf tree."""
    reader = _open(path)
    try:
        with reader:
            name = _choose_topic(path, reader.connections, topic)
            scan_connections = [c for c in reader.connections if c.topic == name]
            tf_connections = [
                c
                for c in reader.connections
                if c.msgtype in _TF_TYPES and c.topic.lstrip("/") in ("tf", "tf_static")
            ]
            tree = _TfTree()
            messages = []
            for connection, _, raw in reader.messages(
                connections=scan_connections + tf_connections
            ):
                msg = reader.deserialize(raw, connection.msgtype)
                if connection in tf_connections:
                    tree.add(msg, static=connection.topic.lstrip("/") == "tf_static")
                else:
                    messages.append(msg)
    except LogError:
        raise
    except Exception as err:  # rosbags raises many kinds for a damaged or truncated file
        raise LogError(f"{path}: cannot be read as a ROS 1 bag, ROS 2 bag or MCAP: {err}") from err
    return name, messages, tree


def _with_pose(scan: Scan, pose: tuple[float, float, float]) -> Scan:
    return replace(scan, sensor_pose=(float(pose[0]), float(pose[1]), float(pose[2])))
