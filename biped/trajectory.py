"""The ground truth of a walk: q(t), the ankles, the laser-height sections, events and stages.

:class:`GaitTrajectory` is what :class:`~biped.walk.Walker` produces and what everything
downstream compares against. It saves to and loads from one Parquet file: a row per sample,
column names with their units (``ankle_left_x_m``), and the parameters and gait events in the
file's metadata (JSON under the key ``pedlab``).
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pyarrow as pa
import pyarrow.parquet as pq

from biped.gait import SIDES, GaitEvent, GaitParameters, stage_labels
from biped.model import FREE_JOINTS, HumanModel
from biped.section import sectioner_for
from common.checks import check_in_range
from common.files import pedlab_version, write_atomic
from common.planar import to_world

__all__ = ["SCHEMA_VERSION", "GaitTrajectory", "PlacedWalk"]

SCHEMA_VERSION = 1
"""Version of the Parquet layout written by :meth:`GaitTrajectory.save`."""

_BASE_COLUMNS = (
    "q_trunk_x_m", "q_trunk_y_m", "q_trunk_z_m",
    "q_trunk_qx", "q_trunk_qy", "q_trunk_qz", "q_trunk_qw",
)  # fmt: skip
Q_COLUMNS: tuple[str, ...] = _BASE_COLUMNS + tuple(f"q_{name}_rad" for name in FREE_JOINTS)
"""Parquet column of each entry of q, in the HumanModel's order."""


@dataclass(frozen=True)
class GaitTrajectory:
    """A walk sampled at a fixed rate: the ground truth.

    Attributes:
        time_s: Sample times, shape (n,) [s].
        q: HumanModel configurations, shape (n, 19).
        ankle_m: Ankle joint positions in the world, ``{"left": (n, 3), "right": (n, 3)}`` [m].
        ankle_velocity_mps: Their velocities (central differences), same shapes [m/s].
        section_centroid_m: Centroid (x, y) of each leg's cut by the plane z = section height,
            ``{"left": (n, 2), "right": (n, 2)}`` [m]; NaN where the plane misses the leg.
        section_height_m: Height of that plane [m].
        stage: True stage per sample (0 = double support, 1-4 as the seed numbers them).
        seed_stage: The seed's Stage per sample (1-4; it has no double support).
        events: Gait events in time order.
        gait: The walk's parameters.
        height_m: Subject's height [m].
        mass_kg: Subject's mass [kg].
    """

    time_s: np.ndarray
    q: np.ndarray
    ankle_m: dict[str, np.ndarray]
    ankle_velocity_mps: dict[str, np.ndarray]
    section_centroid_m: dict[str, np.ndarray]
    section_height_m: float
    stage: np.ndarray
    seed_stage: np.ndarray
    events: tuple[GaitEvent, ...]
    gait: GaitParameters
    height_m: float
    mass_kg: float

    def __post_init__(self) -> None:
        arrays = [self.time_s, self.q, self.stage, self.seed_stage]
        for group in (self.ankle_m, self.ankle_velocity_mps, self.section_centroid_m):
            arrays.extend(group.values())
        for array in arrays:
            array.setflags(write=False)

    @property
    def rate_hz(self) -> float:
        """Sampling rate [Hz]."""
        return float(1.0 / np.median(np.diff(self.time_s)))

    @property
    def double_support(self) -> np.ndarray:
        """Whether both feet are down, per sample."""
        return self.stage == 0

    def configuration_at(self, t_s: float) -> np.ndarray:
        """The configuration at any time: joints linearly interpolated, quaternion renormalised.

        Times outside the walk give its first or last configuration.
        """
        t = float(np.clip(t_s, self.time_s[0], self.time_s[-1]))
        if t in (self.time_s[0], self.time_s[-1]):  # a sample as it is, not renormalised
            return self.q[0 if t == self.time_s[0] else -1].copy()
        k = int(np.clip(np.searchsorted(self.time_s, t, side="right") - 1, 0, len(self.time_s) - 2))
        span = self.time_s[k + 1] - self.time_s[k]
        weight = 0.0 if span <= 0.0 else (t - self.time_s[k]) / span
        q = (1.0 - weight) * self.q[k] + weight * self.q[k + 1]
        if np.dot(self.q[k, 3:7], self.q[k + 1, 3:7]) < 0.0:  # the shorter way round
            q[3:7] = (1.0 - weight) * self.q[k, 3:7] - weight * self.q[k + 1, 3:7]
        q[3:7] /= np.linalg.norm(q[3:7])
        return q

    def events_of(self, kind: str, side: str | None = None) -> list[GaitEvent]:
        """Events of one kind (``toe_off``, ``mid_swing``, ``heel_strike``), optionally one side."""
        return [e for e in self.events if e.kind == kind and (side is None or e.side == side)]

    # --- Parquet ------------------------------------------------------------------------

    def to_table(self) -> pa.Table:
        """The samples as a pyarrow table, with the metadata attached."""
        columns: dict[str, Any] = {"t_s": self.time_s}
        for k, name in enumerate(Q_COLUMNS):
            columns[name] = self.q[:, k]
        for side in SIDES:
            for k, axis in enumerate("xyz"):
                columns[f"ankle_{side}_{axis}_m"] = self.ankle_m[side][:, k]
            for k, axis in enumerate("xyz"):
                columns[f"ankle_{side}_v{axis}_mps"] = self.ankle_velocity_mps[side][:, k]
            for k, axis in enumerate("xy"):
                columns[f"section_{side}_{axis}_m"] = self.section_centroid_m[side][:, k]
        columns["stage"] = self.stage.astype(np.int8)
        columns["seed_stage"] = self.seed_stage.astype(np.int8)
        columns["double_support"] = self.double_support
        metadata = {
            "kind": "gait",
            "schema_version": SCHEMA_VERSION,
            "pedlab_version": pedlab_version(),
            "gait": asdict(self.gait),
            "height_m": self.height_m,
            "mass_kg": self.mass_kg,
            "section_height_m": self.section_height_m,
            "events": [asdict(e) for e in self.events],
        }
        table = pa.table(columns)
        return table.replace_schema_metadata({"pedlab": json.dumps(metadata)})

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write one Parquet file (temporary name, then rename); returns its path."""
        buffer = io.BytesIO()
        pq.write_table(self.to_table(), buffer, compression="zstd")
        return write_atomic(path, buffer.getvalue())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> GaitTrajectory:
        """Read a file written by :meth:`save`.

        Raises:
            ValueError: If the file is not a pedlab gait file or has another schema version.
        """
        table = pq.read_table(path)
        raw = (table.schema.metadata or {}).get(b"pedlab")
        if raw is None:
            raise ValueError(f"{path} is not a pedlab gait trajectory (no 'pedlab' metadata)")
        metadata = json.loads(raw)
        kind = metadata.get("kind", "gait" if "events" in metadata else None)
        if kind != "gait":
            what = f"a pedlab {kind} file" if kind else "another pedlab file"
            raise ValueError(f"{path} is not a gait trajectory but {what}")
        if metadata.get("schema_version") != SCHEMA_VERSION:
            raise ValueError(
                f"{path} has schema version {metadata.get('schema_version')!r}; this pedlab "
                f"reads version {SCHEMA_VERSION}: regenerate it with `pedlab gait`"
            )
        data = {name: table.column(name).to_numpy() for name in table.column_names}

        def stack(*names: str) -> np.ndarray:
            return np.column_stack([np.asarray(data[n], dtype=float) for n in names])

        sides = SIDES
        return cls(
            time_s=np.asarray(data["t_s"], dtype=float),
            q=stack(*Q_COLUMNS),
            ankle_m={s: stack(*(f"ankle_{s}_{a}_m" for a in "xyz")) for s in sides},
            ankle_velocity_mps={s: stack(*(f"ankle_{s}_v{a}_mps" for a in "xyz")) for s in sides},
            section_centroid_m={s: stack(*(f"section_{s}_{a}_m" for a in "xy")) for s in sides},
            section_height_m=float(metadata["section_height_m"]),
            stage=np.asarray(data["stage"], dtype=int),
            seed_stage=np.asarray(data["seed_stage"], dtype=int),
            events=tuple(GaitEvent(**e) for e in metadata["events"]),
            gait=GaitParameters(**metadata["gait"]),
            height_m=float(metadata["height_m"]),
            mass_kg=float(metadata["mass_kg"]),
        )


def ground_truth(
    human: HumanModel,
    times: np.ndarray,
    q: np.ndarray,
    events: list[GaitEvent],
    gait: GaitParameters,
    section_height_m: float = 0.1,
) -> GaitTrajectory:
    """The ground truth of a sampled walk: ankles and leg sections by pinocchio FK on q(t).

    Args:
        human: The walker's model.
        times: Sample times [s].
        q: Configurations, one row per sample.
        events: The walk's gait events, in time order; the stages follow from them.
        gait: The gait walked.
        section_height_m: Height of the legs' cross-sections [m].
    """
    model, data = human.model, human.model.createData()
    ankle_ids = {side: human.frame_id(f"{side}_foot_segment") for side in SIDES}
    ankles = {side: np.zeros((len(times), 3)) for side in ankle_ids}
    sectioner = sectioner_for(human)
    centroids = {side: np.full((len(times), 2), np.nan) for side in ankle_ids}
    for k, row in enumerate(q):
        pin.framesForwardKinematics(model, data, row)
        for side, frame in ankle_ids.items():
            ankles[side][k] = data.oMf[frame].translation
        for side, section in sectioner.sections(row, section_height_m).items():
            centroids[side][k] = section.centroid
    velocities = {side: np.gradient(path, times, axis=0) for side, path in ankles.items()}
    stage, seed_stage = stage_labels(times, events)
    return GaitTrajectory(
        time_s=times,
        q=q,
        ankle_m=ankles,
        ankle_velocity_mps=velocities,
        section_centroid_m=centroids,
        section_height_m=section_height_m,
        stage=stage,
        seed_stage=seed_stage,
        events=tuple(events),
        gait=gait,
        height_m=human.height_m,
        mass_kg=human.mass_kg,
    )


@dataclass(frozen=True)
class PlacedWalk:
    """A walk put somewhere in the world, at some time: one walker of a crowd.

    Attributes:
        walk: The walk, in its own frame (it starts standing at the origin, facing +x).
        pose: Where the walk's frame is in the world, (x [m], y [m], yaw [rad]).
        start_s: World time of the walk's first sample [s]; before it the walker stands at
            its start, after its end at its end.
    """

    walk: GaitTrajectory
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start_s: float = 0.0

    def __post_init__(self) -> None:
        for name, value in zip(("x", "y", "yaw"), self.pose, strict=True):
            check_in_range(f"pose {name}", value, -1e3, 1e3)
        check_in_range("start_s", self.start_s, -1e6, 1e6, "s")

    @property
    def end_s(self) -> float:
        """World time of the walk's last sample [s]."""
        return self.start_s + float(self.walk.time_s[-1] - self.walk.time_s[0])

    @property
    def walking_s(self) -> tuple[float, float]:
        """World times of its first toe-off and its last heel strike: while it walks [s]."""
        offs = [e.time_s for e in self.walk.events_of("toe_off")]
        strikes = [e.time_s for e in self.walk.events_of("heel_strike")]
        t0 = float(self.walk.time_s[0])
        if not offs or not strikes:
            return (self.start_s, self.end_s)
        return (self.start_s + min(offs) - t0, self.start_s + max(strikes) - t0)

    def local_time(self, t_s: float) -> float:
        """The walk's own time at world time ``t_s`` [s]."""
        return float(self.walk.time_s[0]) + (t_s - self.start_s)

    def configuration_at(self, t_s: float) -> np.ndarray:
        """The walker's configuration in the world at world time ``t_s``."""
        from biped.walk.frames import configuration_to_world

        q = self.walk.configuration_at(self.local_time(t_s))
        return configuration_to_world(q, np.array(self.pose[:2]), self.pose[2])

    def ankles_at(self, t_s: float) -> dict[str, np.ndarray]:
        """Each ankle's (x, y) in the world at world time ``t_s`` [m] (interpolated)."""
        t = float(np.clip(self.local_time(t_s), self.walk.time_s[0], self.walk.time_s[-1]))
        out = {}
        for side in SIDES:
            local = np.array(
                [np.interp(t, self.walk.time_s, self.walk.ankle_m[side][:, k]) for k in (0, 1)]
            )
            out[side] = to_world(self.pose, local[None])[0]
        return out

    def centre_at(self, t_s: float) -> np.ndarray:
        """The person's centre in the world: the midpoint of the ankles [m]."""
        ankles = self.ankles_at(t_s)
        return 0.5 * (ankles["left"] + ankles["right"])
