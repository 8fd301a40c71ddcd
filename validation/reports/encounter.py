"""One encounter's report: what happened, a top view, a Fig. 9-style plot, and the replay.

:func:`write_encounter_report` writes into a folder:

- ``run.parquet`` and ``run.json``: the whole record (:meth:`EncounterRecord.save`), which
  ``pedlab view DIR`` replays;
- ``outcome.json``: the run's :class:`~validation.run.outcome.EncounterOutcome`;
- ``trajectories.png``: the top view — the robot's path with its footprint every half
  second, both legs' true sections and the tracker's estimates, foot placements, the turn
  start and the pedestrian's decisions, the scene's walls and furniture and the other
  walkers' paths;
- ``fig9.png``: like the seed's Fig. 9, both legs' filtered positions along the robot's
  initial heading and across it against time, with the robot's, the true heel strikes, the
  tracker's landings and the turn start marked;
- ``separation.png``: footprint-to-leg distance against time, the proxemic zones shaded;
- ``replay.html``: the animated meshcat replay (offline; it needs no server);
- ``report.html``: all of it on one page.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import numpy as np

from biped.gait import SIDES
from common.files import strict_json, write_atomic
from common.planar import to_world
from validation.reports.html import figure_png, image_tag, page
from validation.run.outcome import INTIMATE_M, PERSONAL_M, EncounterOutcome, encounter_outcome
from validation.run.simulation import EncounterRecord

__all__ = ["encounter_plots", "write_encounter_report"]

_LEG = {"left": "#33b35a", "right": "#cc4d40"}
_ROBOT = "#c89a10"


def _turn_starts(record: EncounterRecord) -> list[tuple[float, int]]:
    return [
        (float(e.time_s), int(e.direction)) for e in record.control_events if e.kind == "turn_start"
    ]


def encounter_plots(record: EncounterRecord) -> dict[str, bytes]:
    """The report's three figures as PNG bytes, by file name."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    turns = _turn_starts(record)
    return {
        "trajectories.png": _top_view(plt, record, turns),
        "fig9.png": _fig9(plt, record, turns),
        "separation.png": _separation(plt, record),
    }


def _top_view(plt: Any, record: EncounterRecord, turns: list[tuple[float, int]]) -> bytes:
    """The robot's path and footprints, the legs (estimated and true) and the turns, from above."""
    time = record.time_s
    figure, axis = plt.subplots(figsize=(10, 4.8))
    axis.plot(record.robot[:, 0], record.robot[:, 1], color=_ROBOT, label="robot (turning centre)")
    step = max(1, round(0.5 / float(np.median(np.diff(time))))) if len(time) > 1 else 1
    for k in range(0, len(time), step):
        x, y, yaw = record.robot[k, :3]
        corners = to_world((x, y, yaw), record.footprint_m)
        closed = np.vstack([corners, corners[:1]])
        axis.plot(closed[:, 0], closed[:, 1], color=_ROBOT, alpha=0.25, linewidth=0.8)
    for index, side in enumerate(SIDES):
        true = record.section_centroid[:, index]
        axis.plot(true[:, 0], true[:, 1], ".", color=_LEG[side], markersize=2, alpha=0.5)
        estimated = record.estimate_position[:, index]
        axis.plot(
            estimated[:, 0],
            estimated[:, 1],
            "-",
            color=_LEG[side],
            linewidth=1.2,
            label=f"{side} leg: estimate (line), true section (dots)",
        )
    for t, direction in turns:
        k = int(np.clip(np.searchsorted(time, t), 0, len(time) - 1))
        axis.plot(*record.robot[k, :2], "k^", markersize=9)
        axis.annotate(
            f"turn {'left' if direction > 0 else 'right'} {t:.2f} s",
            (float(record.robot[k, 0]), float(record.robot[k, 1])),
            textcoords="offset points",
            xytext=(6, 8 * (1 if direction > 0 else -1) - 4),
            fontsize=8,
        )
    axis.plot(*record.goal_xy, "kx", markersize=10, label="goal")
    _draw_scene_and_walkers(axis, record)
    axis.set_aspect("equal")
    axis.set_xlabel("x [m] (the robot's initial heading)")
    axis.set_ylabel("y [m]")
    axis.grid(alpha=0.3)
    axis.legend(loc="upper left", fontsize=8)
    outcome = encounter_outcome(record).outcome
    axis.set_title(f"{record.controller} in {record.scenario.name}: {outcome} ({record.end})")
    png = figure_png(figure)
    plt.close(figure)
    return png


_WALKERS = ("#b030b0", "#707070", "#20a0a0", "#e07020")
"""The other walkers' paths, in the replay's colours (white drawn grey on white paper)."""


def _draw_scene_and_walkers(axis: Any, record: EncounterRecord) -> None:
    """The scene's items and the other walkers' paths, within 1.5 m of what moved."""
    moved = [record.robot[:, :2], record.section_centroid.reshape(-1, 2)]
    moved.append(record.others_centroid.reshape(-1, 2))
    points = np.concatenate(moved)
    points = points[np.isfinite(points).all(axis=1)]
    low, high = points.min(axis=0) - 1.5, points.max(axis=0) + 1.5
    scene = record.scene
    for k, (a, b) in enumerate(scene.segments):
        axis.plot(*np.stack([a, b]).T, color="#6b4a2b", linewidth=1.2, label=None if k else "scene")
    for x, y, r in scene.circles:
        axis.add_patch(_circle(x, y, r))
    for index, walker in enumerate(record.others):
        body = np.nanmean(record.others_centroid[:, index], axis=1)
        axis.plot(
            body[:, 0], body[:, 1], "--", color=_WALKERS[index % len(_WALKERS)], linewidth=1.0,
            label=f"walker {index + 2}: {walker['route']}",
        )  # fmt: skip
    if scene.items or record.others:
        axis.set_xlim(low[0], high[0])
        axis.set_ylim(low[1], high[1])


def _circle(x: float, y: float, r: float) -> Any:
    from matplotlib.patches import Circle

    return Circle((x, y), max(r, 0.02), color="#6b4a2b", fill=True)


def _fig9(plt: Any, record: EncounterRecord, turns: list[tuple[float, int]]) -> bytes:
    """X and y of the filtered legs and the robot over time, with landings and turns."""
    time = record.time_s
    strikes = [e for e in record.events if e.kind == "heel_strike"]
    figure, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for panel, (axis, column, label) in enumerate(
        zip(axes, (0, 1), ("x [m] (along the robot's path)", "y [m] (across it)"), strict=True)
    ):
        for index, side in enumerate(SIDES):
            axis.plot(
                time,
                record.estimate_position[:, index, column],
                color=_LEG[side],
                label=f"{side} leg (filtered)",
            )
            hidden = record.estimate_hidden[:, index]
            axis.plot(
                time[hidden],
                record.estimate_position[hidden, index, column],
                ".",
                color=_LEG[side],
                markersize=3,
                alpha=0.6,
            )
        axis.plot(time, record.robot[:, column], color=_ROBOT, label="robot")
        for n, event in enumerate(strikes):
            axis.axvline(
                event.time_s,
                color=_LEG[event.side],
                linestyle=":",
                linewidth=1,
                label="true landing" if n == 0 and panel == 0 else None,
            )
        for n, (t, side, _) in enumerate(record.estimated_landings):
            axis.axvline(
                t,
                color=_LEG[side],
                linestyle="--",
                linewidth=0.8,
                alpha=0.7,
                label="estimated landing" if n == 0 and panel == 0 else None,
            )
        for n, (t, _) in enumerate(turns):
            axis.axvline(
                t, color="k", linewidth=1.6, label="turn start" if n == 0 and panel == 0 else None
            )
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=3)
    axes[1].set_xlabel("time [s] (dots: a leg hidden, predicted only)")
    axes[0].set_title("Filtered legs and the robot, landings and the turn (cf. the seed's Fig. 9)")
    png = figure_png(figure)
    plt.close(figure)
    return png


def _separation(plt: Any, record: EncounterRecord) -> bytes:
    """The footprint-to-legs distance over time, over the proxemic zones."""
    time = record.time_s
    figure, axis = plt.subplots(figsize=(10, 3))
    separation = np.where(np.isfinite(record.separation_m), record.separation_m, np.nan)
    axis.axhspan(0, INTIMATE_M, color="#e06060", alpha=0.25, label="intimate (< 0.45 m)")
    axis.axhspan(INTIMATE_M, PERSONAL_M, color="#f0c060", alpha=0.25, label="personal")
    axis.plot(time, separation, color="k")
    axis.set_ylim(0, max(3.0, float(np.nanmax(separation)) if np.isfinite(separation).any() else 3))
    axis.set_xlabel("time [s]")
    axis.set_ylabel("footprint to legs [m]")
    axis.legend(loc="upper right", fontsize=8)
    axis.grid(alpha=0.3)
    png = figure_png(figure)
    plt.close(figure)
    return png


def _summary_rows(outcome: EncounterOutcome, real_time_factor: float) -> str:
    rows = [
        ("outcome", outcome.outcome),
        ("success (passed, the body never within 0.45 m)", str(outcome.success)),
        ("success on the 0.1 m cut", str(outcome.success_cut)),
        ("passed (goal, no collision, no blocking)", str(outcome.passed)),
        ("near miss (< 0.2 m, no collision)", str(outcome.near_miss)),
        ("minimum separation [m]", f"{outcome.min_separation_m:.2f}"),
        ("time in intimate zone [s]", f"{outcome.intimate_s:.2f}"),
        ("time in personal zone [s]", f"{outcome.personal_s:.2f}"),
        ("time to goal [s]", f"{outcome.time_to_goal_s:.2f}"),
        ("path length ratio", f"{outcome.path_length_ratio:.3f}"),
        ("dances", str(outcome.dances)),
        ("first turn start [s]", f"{outcome.turn_start_s:.3f}"),
        ("turn after true landing [s]", f"{outcome.turn_after_true_landing_s:.3f}"),
        (
            "turn after estimated landing [scans]",
            f"{outcome.turn_after_estimated_landing_scans:.0f}",
        ),
        ("real-time factor", f"{real_time_factor:.1f}×"),
    ]
    return "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)


def write_encounter_report(
    record: EncounterRecord, folder: str | Path, *, replay: bool = True
) -> EncounterOutcome:
    """Write the report's files (see the module's docstring) and return the outcome."""
    from validation.viewer import write_encounter_page

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    record.save(folder)
    outcome = encounter_outcome(record)
    write_atomic(folder / "outcome.json", strict_json(outcome.to_dict()))
    plots = encounter_plots(record)
    for name, data in plots.items():
        write_atomic(folder / name, data)
    if replay:
        write_encounter_page(record, folder / "replay.html")
    decisions = "".join(
        f"<tr><td>{d.time_s:.2f}</td><td>{d.on_course}</td><td>{d.side:+d}</td>"
        f"<td>{d.reason}</td><td>{d.blocked}</td><td>{d.cue_mps:+.2f}</td>"
        f"<td>{d.offset_m:+.2f}</td><td>{d.shift_m:+.3f}</td></tr>"
        for d in record.decisions
    )
    events = "".join(
        f"<tr><td>{e.time_s:.3f}</td><td>{html.escape(e.kind)}</td><td>{e.direction:+d}</td>"
        f"<td>{html.escape(e.detail)}</td></tr>"
        for e in record.control_events
    )
    scenario = record.scenario
    body = f"""<h1>Encounter: {html.escape(record.controller)} in
{html.escape(scenario.name)}</h1>
<p>The robot starts at the origin facing +x, its goal {scenario.goal_distance_m:g} m ahead; the
pedestrian ({scenario.height_m:.2f} m, {scenario.gait().speed_mps:.2f} m/s, stride
{2 * scenario.gait().step_length_m:.2f} m) starts {scenario.pedestrian_distance_m:g} m ahead,
walking towards it; p_comply {scenario.pedestrian.p_comply:.2f}, p_right
{scenario.pedestrian.p_right:.2f}; laser {html.escape(scenario.laser)}; seed {record.seed}.
The run ended: <b>{record.end}</b>.</p>
<table>{_summary_rows(outcome, record.real_time_factor)}</table>
<h2>Top view</h2>{image_tag(plots["trajectories.png"], "top view")}
<h2>Filtered legs, landings and the turn</h2>{image_tag(plots["fig9.png"], "fig 9")}
<h2>Separation</h2>{image_tag(plots["separation.png"], "separation")}
<h2>Replay</h2><p>{
        '<a href="replay.html">replay.html</a> (meshcat, offline)' if replay else "not written"
    }; live: <code>pedlab view {html.escape(folder.name)}</code>.</p>
{'<iframe src="replay.html" width="1000" height="560"></iframe>' if replay else ""}
<h2>The pedestrian's decisions (one per landing)</h2>
<table><tr><th>t [s]</th><th>on course</th><th>side</th><th>reason</th><th>blocked</th>
<th>robot lateral [m/s]</th><th>offset [m]</th><th>shift [m]</th></tr>{decisions}</table>
<h2>The controller's events</h2>
<table><tr><th>t [s]</th><th>kind</th><th>direction</th><th>detail</th></tr>{events}</table>"""
    write_atomic(folder / "report.html", page("pedlab encounter", body))
    return outcome
