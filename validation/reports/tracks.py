"""Tracker output as a table (one row per person per scan) and as a picture to check it by.

The table's columns carry their units; its Parquet metadata (key ``pedlab``, JSON) says where
it came from: the log, the topic, the frame the positions are in and how that was decided. The
picture (:func:`tracks_figure`) is what one looks at to trust a tracker on a real log: the
scan points over time, each person's legs and landings over them.
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from biped.gait import SIDES
from common.files import pedlab_version, write_atomic
from estimation.person import PedestrianEstimate
from robot.laser import Scan

__all__ = ["TRACKS_SCHEMA_VERSION", "tracks_figure", "tracks_table", "write_tracks"]

TRACKS_SCHEMA_VERSION = 5
"""Version of the tracks table: 2 added ``person_id`` (one row per person per scan), 3
``retrodicted`` (rows a person got after the fact: the scans before its first online row,
carried back by :mod:`estimation.backward`; files of earlier versions flag its walking
evidence's scans), 4
null instead of an empty string in ``idling`` and ``landing_side`` where there is none, 5 the
ankles through the cut model (``<side>_ankle_{x,y}_m``)."""


def tracks_table(
    estimates: Iterable[PedestrianEstimate | None],
    metadata: dict[str, object] | None = None,
    *,
    laser_height_m: float = 0.1,
) -> pa.Table:
    """The estimates as a table, one row per person per scan.

    Columns: ``t_s``; ``person_id``; per leg ``<side>_{x,y}_m`` (the leg's centre at the
    scan plane), ``<side>_v{x,y}_mps``, ``<side>_hidden``, ``<side>_ankle_{x,y}_m`` (the ankle
    under it through the cut model at ``laser_height_m``,
    :meth:`~estimation.person.PedestrianEstimate.ankles`); ``stage``, ``seed_stage``,
    ``idling`` (``left``/``right``/null); ``landing_side`` (null when none at this scan) and
    ``landing_t_s``; ``next_landing_t_s``; ``stride_m``, ``idle_time_s``; ``retrodicted``.
    ``metadata`` goes to the file under the key ``pedlab``.

    Raises:
        ValueError: For a laser height the cut model was not learned for.
    """
    from estimation.cut import CutModel

    rows = [e for e in estimates if e is not None]
    model = CutModel.load()
    ankles = [e.ankles(model, laser_height_m) for e in rows]
    columns: dict[str, object] = {
        "t_s": np.array([e.time_s for e in rows], dtype=float),
        "person_id": np.array([e.person_id for e in rows], dtype=np.int32),
    }
    for side in SIDES:
        for k, axis in enumerate("xy"):
            columns[f"{side}_{axis}_m"] = np.array([e.legs[side].position[k] for e in rows])
        for k, axis in enumerate("xy"):
            columns[f"{side}_v{axis}_mps"] = np.array([e.legs[side].velocity[k] for e in rows])
        columns[f"{side}_hidden"] = np.array([e.legs[side].hidden for e in rows], dtype=bool)
        for k, axis in enumerate("xy"):
            columns[f"{side}_ankle_{axis}_m"] = np.array([a[side][k] for a in ankles])
    columns["stage"] = np.array([e.stage.stage for e in rows], dtype=np.int8)
    columns["seed_stage"] = np.array([e.stage.seed_stage for e in rows], dtype=np.int8)
    columns["idling"] = pa.array([e.stage.idling for e in rows], type=pa.string())
    columns["landing_side"] = pa.array(
        [e.stage.landing.side if e.stage.landing else None for e in rows], type=pa.string()
    )
    columns["landing_t_s"] = np.array(
        [e.stage.landing.time_s if e.stage.landing else np.nan for e in rows]
    )
    columns["next_landing_t_s"] = np.array([e.stage.next_landing_s for e in rows])
    columns["stride_m"] = np.array([e.stage.stride_m for e in rows])
    columns["idle_time_s"] = np.array([e.stage.idle_time_s for e in rows])
    columns["retrodicted"] = np.array([e.retrodicted for e in rows], dtype=bool)
    table = pa.table(columns)
    meta = {
        "kind": "tracks",
        "schema_version": TRACKS_SCHEMA_VERSION,
        "pedlab_version": pedlab_version(),
        **(metadata or {}),
    }
    return table.replace_schema_metadata({"pedlab": json.dumps(meta, sort_keys=True)})


def write_tracks(
    path: str | os.PathLike[str],
    estimates: Iterable[PedestrianEstimate | None],
    metadata: dict[str, object] | None = None,
    *,
    laser_height_m: float = 0.1,
) -> tuple[Path, int, int]:
    """Write :func:`tracks_table` to Parquet atomically; returns (path, rows, landings)."""
    table = tracks_table(estimates, metadata, laser_height_m=laser_height_m)
    buffer = io.BytesIO()
    pq.write_table(table, buffer, compression="zstd")
    landings = sum(1 for side in table.column("landing_side").to_pylist() if side)
    return write_atomic(Path(path), buffer.getvalue()), table.num_rows, landings


def _draw_returns(
    top: Any, waterfall: Any, scans: Sequence[Scan], t0: float, max_range_m: float
) -> None:
    """Every scan's returns (at most 600 scans) as grey dots, from above and over time."""
    every = max(1, len(scans) // 600)
    xs, ys, ts, ds = [], [], [], []
    for scan in scans[::every]:
        points = scan.points_in_world()
        origin = np.array(scan.sensor_pose[:2])
        distance = np.hypot(*(points - origin).T) if len(points) else np.zeros(0)
        keep = distance <= max_range_m
        xs.append(points[keep, 0])
        ys.append(points[keep, 1])
        ds.append(distance[keep])
        ts.append(np.full(int(keep.sum()), scan.stamp_s))
    if xs:
        top.scatter(np.concatenate(xs), np.concatenate(ys), s=0.3, c="0.2", alpha=0.05, lw=0)
        waterfall.scatter(
            np.concatenate(ts) - t0, np.concatenate(ds), s=0.3, c="0.3", alpha=0.15, lw=0
        )


def tracks_figure(
    scans: Sequence[Scan],
    estimates: Sequence[Sequence[PedestrianEstimate]],
    *,
    title: str = "",
    max_range_m: float = 8.0,
) -> bytes:
    """The picture of a tracked log as PNG bytes.

    Left: the top view — every scan's returns as grey dots (dark where they stay: walls and
    furniture), each person's legs as coloured paths, its landings as dots. Right: the same
    returns' distance from the sensor over time, with each person's two legs (solid left,
    dashed right) and landings (▲ left, ▼ right), which shows the legs taking turns; shaded in
    the person's colour, the time its rows were carried back (``retrodicted``).

    Args:
        scans: The scans, in time order.
        estimates: Per scan, the persons' estimates at it.
        title: The figure's title.
        max_range_m: Returns beyond this are not drawn [m].
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from validation.reports.html import figure_png

    figure, (top, waterfall) = plt.subplots(1, 2, figsize=(15, 6.5))
    t0 = scans[0].stamp_s if scans else 0.0
    _draw_returns(top, waterfall, scans, t0, max_range_m)
    by_person: dict[int, list[PedestrianEstimate]] = {}
    for scan_estimates in estimates:
        for e in scan_estimates:
            by_person.setdefault(e.person_id, []).append(e)
    colours = plt.get_cmap("tab10")
    origin_of = {s.stamp_s: np.array(s.sensor_pose[:2]) for s in scans}
    for n, (pid, rows) in enumerate(sorted(by_person.items())):
        colour = colours(n % 10)
        t = np.array([e.time_s for e in rows]) - t0
        for side, style in (("left", "-"), ("right", "--")):
            xy = np.array([e.legs[side].position for e in rows])
            origin = np.array([origin_of.get(e.time_s, np.zeros(2)) for e in rows])
            top.plot(xy[:, 0], xy[:, 1], style, color=colour, lw=0.8, label=None)
            waterfall.plot(t, np.hypot(*(xy - origin).T), style, color=colour, lw=0.8)
        back = [e.time_s - t0 for e in rows if e.retrodicted]
        if back:
            waterfall.axvspan(min(back), max(back), color=colour, alpha=0.12, lw=0)
        landed = [e for e in rows if e.stage.landing is not None]
        for e in landed:
            assert e.stage.landing is not None
            marker = "^" if e.stage.landing.side == "left" else "v"
            where = e.stage.landing.position
            origin = origin_of.get(e.time_s, np.zeros(2))
            top.plot(*where, marker, color=colour, ms=4)
            waterfall.plot(
                e.stage.landing.time_s - t0, np.hypot(*(where - origin)), marker, color=colour, ms=4
            )
        top.plot(
            [], [], color=colour, label=f"person {pid}: {len(rows)} scans, {len(landed)} landings"
        )
    top.set_aspect("equal")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title("top view: returns (grey), legs (left solid, right dashed), landings")
    if by_person:
        top.legend(loc="best", fontsize=8)
    waterfall.set_xlabel("time [s]")
    waterfall.set_ylabel("distance from the sensor [m]")
    waterfall.set_ylim(0, max_range_m)
    waterfall.set_title(
        "returns over time; legs and landings (▲ left, ▼ right); shaded: carried back"
    )
    if title:
        figure.suptitle(title)
    data = figure_png(figure, dpi=100)
    plt.close(figure)
    return data
