"""The pedestrian validation's files: the V1-V8 table per model, MPD plots, paths, report.html.

The runs and the targets are :mod:`validation.compare.pedestrian`'s; this module draws and
writes them.
"""

from __future__ import annotations

import html
import io
import math
import os
import warnings
from pathlib import Path
from typing import cast

import numpy as np

from common.files import pedlab_version, strict_json, write_atomic
from validation.compare.pedestrian import (
    MPD_GRID_S,
    PAIR_SCENARIOS,
    PEDESTRIAN_SCENARIOS,
    Target,
    pair_targets,
    pedestrian_targets,
)
from validation.reports.html import figure_png, image_tag, page

__all__ = ["format_pair_targets", "format_targets", "write_pedestrian_report"]

_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")


def format_targets(targets: dict[str, list[Target]]) -> str:
    """The V1-V8 table, a model per column block (Markdown)."""
    lines = ["| target | band | " + " | ".join(targets) + " |"]
    lines.append("|---|---|" + "---|" * len(targets))
    first = next(iter(targets.values()))
    for k, target in enumerate(first):
        cells = []
        for model_targets in targets.values():
            t = model_targets[k]
            mark = "input" if t.met is None else ("met" if t.met else "NOT met")
            cells.append(f"**{mark}**: {t.value}")
        lines.append(f"| {target.name} {target.what} | {target.band} | " + " | ".join(cells) + " |")
    counted = {model: sum(1 for t in ts if t.met) for model, ts in targets.items()}
    lines.append("")
    lines.append(
        "Met (of the 7 counted; V3 is an input): "
        + ", ".join(f"{model} {count}" for model, count in counted.items())
    )
    return "\n".join(lines) + "\n"


def _mpd_plot(rows: list[dict[str, object]], scenarios: tuple[str, ...]) -> bytes:
    """MPD over the time to the crossing, median and quartiles per model, as Olivier et al."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, len(scenarios), figsize=(5 * len(scenarios), 3.8), sharey=True)
    axes = np.atleast_1d(axes)
    grid = np.array(MPD_GRID_S)
    models = list(dict.fromkeys(str(r["model"]) for r in rows))
    for axis, name in zip(axes, scenarios, strict=True):
        for colour, model in zip(_COLOURS, models, strict=False):
            curves = np.array(
                [
                    [math.nan if v is None else float(v) for v in cast(list, r["mpd_curve"])]
                    for r in rows
                    if r["model"] == model and r["scenario"] == name
                ],
                dtype=float,
            )
            if not len(curves):
                continue
            with warnings.catch_warnings():  # grid times no run reached are all NaN
                warnings.simplefilter("ignore", RuntimeWarning)
                median = np.nanmedian(curves, axis=0)
                low, high = np.nanpercentile(curves, [25, 75], axis=0)
            axis.plot(grid, median, color=colour, label=f"{model} (n={len(curves)})")
            axis.fill_between(grid, low, high, color=colour, alpha=0.2)
        axis.axhline(1.0, color="grey", lw=0.8, ls="--")
        axis.axvline(0.0, color="black", lw=0.8)
        axis.set_title(name)
        axis.set_xlabel("time to the crossing [s]")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("minimal predicted distance [m]")
    axes[0].legend(fontsize=8)
    data = figure_png(figure)
    plt.close(figure)
    return data


def _paths_plot(rows: list[dict[str, object]], scenarios: tuple[str, ...]) -> bytes:
    """The walkers' paths (the robot's in grey), a panel per scenario, a colour per model."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, len(scenarios), figsize=(5 * len(scenarios), 4))
    axes = np.atleast_1d(axes)
    models = list(dict.fromkeys(str(r["model"]) for r in rows))
    for axis, name in zip(axes, scenarios, strict=True):
        for colour, model in zip(_COLOURS, models, strict=False):
            mine = [r for r in rows if r["model"] == model and r["scenario"] == name]
            for k, r in enumerate(mine):
                path = np.array(r["walker_path"], dtype=float)
                robot = np.array(r["robot_path"], dtype=float)
                axis.plot(robot[:, 0], robot[:, 1], color="grey", lw=0.6, alpha=0.5)
                axis.plot(
                    path[:, 0], path[:, 1], color=colour, lw=0.8, alpha=0.6,
                    label=model if k == 0 else None,
                )  # fmt: skip
                if r["collision"]:
                    axis.plot(*path[-1], "x", color=colour, ms=8)
        axis.set_title(name)
        axis.set_aspect("equal")
        axis.set_xlabel("x [m]")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("y [m]")
    axes[0].legend(fontsize=8)
    data = figure_png(figure)
    plt.close(figure)
    return data


def _pairs_plot(rows: list[dict[str, object]]) -> bytes:
    """Both walkers' paths of each pair run, a panel per scenario, a colour per model."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, len(PAIR_SCENARIOS), figsize=(5 * len(PAIR_SCENARIOS), 4))
    axes = np.atleast_1d(axes)
    models = list(dict.fromkeys(str(r["model"]) for r in rows))
    for axis, name in zip(axes, PAIR_SCENARIOS, strict=True):
        for colour, model in zip(_COLOURS, models, strict=False):
            mine = [r for r in rows if r["model"] == model and r["scenario"] == name]
            for k, r in enumerate(mine):
                for i, style in ((0, "-"), (1, "--")):
                    path = np.array(r[f"path_{i}"], dtype=float)
                    label = model if (k == 0 and i == 0) else None
                    axis.plot(*path.T, style, color=colour, lw=0.8, alpha=0.6, label=label)
                if r["contact"]:  # where they touched
                    axis.plot(*np.array(r["crossing_xy"], dtype=float), "x", color=colour, ms=8)
        axis.set_title(f"{name} (solid: the walker from the origin)")
        axis.set_aspect("equal")
        axis.set_xlabel("x [m]")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("y [m]")
    axes[0].legend(fontsize=8)
    data = figure_png(figure)
    plt.close(figure)
    return data


def format_pair_targets(targets: dict[str, list[Target]]) -> str:
    """The between-walkers table (Markdown), as :func:`format_targets`'s but not counted."""
    table = format_targets(targets)
    return table[: table.rindex("\nMet (of the 7")] + "\n"


def write_pedestrian_report(
    folder: str | os.PathLike[str],
    rows: list[dict[str, object]],
    *,
    settings: dict[str, object],
    pairs: list[dict[str, object]] | None = None,
) -> dict[str, list[Target]]:
    """Write ``runs.parquet``, ``targets.json``, ``table.md``, the PNGs and ``report.html``.

    With ``pairs`` (:func:`~validation.compare.pedestrian.run_pair_validation`'s rows), also
    ``pairs.parquet``, ``pairs.png`` and the between-walkers targets in the table, the JSON
    and the page.

    Returns:
        The targets per model.
    """
    import dataclasses

    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    latency = float(cast(float, settings["latency_s"]))
    targets = pedestrian_targets(rows, latency)
    table = pa.Table.from_pylist(rows)
    provenance = {"kind": "pedestrian validation", "pedlab_version": pedlab_version()}
    table = table.replace_schema_metadata(
        {"pedlab": strict_json({**provenance, "settings": settings}, sort_keys=True)}
    )
    buffer = io.BytesIO()
    pq.write_table(table, buffer)
    write_atomic(folder / "runs.parquet", buffer.getvalue())
    between = pair_targets(pairs) if pairs else {}
    if pairs:
        pair_table = pa.Table.from_pylist(pairs).replace_schema_metadata(
            {"pedlab": strict_json({**provenance, "settings": settings}, sort_keys=True)}
        )
        buffer = io.BytesIO()
        pq.write_table(pair_table, buffer)
        write_atomic(folder / "pairs.parquet", buffer.getvalue())
    document: dict[str, object] = {
        "settings": settings,
        "targets": {model: [dataclasses.asdict(t) for t in ts] for model, ts in targets.items()},
    }
    if between:
        document["between_walkers"] = {
            model: [dataclasses.asdict(t) for t in ts] for model, ts in between.items()
        }
    write_atomic(folder / "targets.json", strict_json(document))
    markdown = format_targets(targets)
    if between:
        markdown += "\nBetween walkers (not counted):\n\n" + format_pair_targets(between)
    write_atomic(folder / "table.md", markdown)
    plots = {
        "mpd.png": _mpd_plot(rows, ("head-on", "offset", "crossing")),
        "paths.png": _paths_plot(rows, ("head-on", "crossing", "standing")),
    }
    if pairs:
        plots["pairs.png"] = _pairs_plot(pairs)
    for name, data in plots.items():
        write_atomic(folder / name, data)
    scenarios = "".join(
        f"<li><b>{html.escape(name)}</b>: {html.escape(setup.description)}</li>"
        for name, setup in PEDESTRIAN_SCENARIOS.items()
    )
    head, body_rows = _html_rows(targets)
    between_html = ""
    if between:
        pair_head, pair_rows = _html_rows(between)
        pair_scenarios = "".join(
            f"<li><b>{html.escape(name)}</b>: {html.escape(setup.description)}</li>"
            for name, setup in PAIR_SCENARIOS.items()
        )
        between_html = (
            f"<h2>Between walkers (not counted)</h2><p>{len(pairs or [])} runs of two walkers "
            "that see each other as they see the robot (both the same model), the setting "
            "of the studies behind V1-V3.</p><ul>"
            f"{pair_scenarios}</ul><table><tr><th>target</th>{pair_head}</tr>{pair_rows}"
            f"</table>{image_tag(plots['pairs.png'], 'pairs')}"
        )
    body = (
        "<h1>pedlab report pedestrian</h1>"
        f"<p>{len(rows)} runs: every model on the same sampled walkers (common random "
        f"numbers), perceptual latency τ = {latency:.2f} s, the robot not reacting (it drives "
        "to its goal, or stands); the oracle estimator. Settings: "
        f"<code>{html.escape(strict_json(settings))}</code>.</p>"
        f"<h2>Targets V1-V8 (DESIGN.md, Pedestrian realism)</h2><table><tr><th>target</th>"
        f"{head}</tr>{body_rows}</table>"
        f"<h2>Scenarios</h2><ul>{scenarios}</ul>"
        "<p>V1-V3 and V8 are measured against the robot here, the role the studies' second "
        "walker played; between two walkers below.</p>"
        "<h2>Minimal predicted distance over time</h2>"
        "<p>Median and quartiles over the runs, against the time to the crossing (the closest "
        "approach); the dashed line is 1 m, where Olivier et al. (2012) saw adaptation start.</p>"
        f"{image_tag(plots['mpd.png'], 'MPD over time')}"
        f"<h2>Paths</h2>{image_tag(plots['paths.png'], 'paths')}"
        f"{between_html}"
    )
    write_atomic(folder / "report.html", page("pedlab report pedestrian", body))
    return targets


def _html_rows(targets: dict[str, list[Target]]) -> tuple[str, str]:
    """The models' header cells and the targets' rows of an HTML table."""
    models = list(targets)
    head = "".join(f"<th>{html.escape(m)}</th>" for m in models)
    body_rows = ""
    for k, target in enumerate(next(iter(targets.values()))):
        cells = ""
        for model in models:
            t = targets[model][k]
            colour = "#777" if t.met is None else ("#1a7f37" if t.met else "#b3261e")
            mark = "input" if t.met is None else ("met" if t.met else "not met")
            cells += f'<td><b style="color:{colour}">{mark}</b><br>{html.escape(t.value)}</td>'
        body_rows += (
            f"<tr><td><b>{target.name}</b> {html.escape(target.what)}<br><i>"
            f"{html.escape(target.band)}</i></td>{cells}</tr>"
        )
    return head, body_rows
