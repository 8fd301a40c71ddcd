"""The evaluation's files: the side-by-side table, the sensitivity plots and ``report.html``.

The runs and their summary are :mod:`validation.compare.evaluation`'s; this module draws and
writes them.
"""

from __future__ import annotations

import html
import itertools
import math
import os
from pathlib import Path
from typing import Any, cast

import numpy as np

from common.files import pedlab_version, strict_json, write_atomic
from validation.compare.evaluation import (
    BASELINE,
    PAIRED_AGAINST,
    RATES,
    against_baseline,
    summarise_outcomes,
)
from validation.reports.html import figure_png, image_tag, page
from validation.run.outcome import clopper_pearson

__all__ = ["evaluation_plots", "format_paired", "format_table", "write_evaluation_report"]


def evaluation_plots(rows: list[dict[str, object]]) -> dict[str, bytes]:
    """The evaluation's figures as PNG bytes, by file name: the sensitivity plots."""
    return {
        "sensitivity_p_comply.png": _sensitivity_plot(
            rows, "p_comply", np.linspace(0.5, 1.0, 6), "the pedestrian's p_comply"
        ),
        "sensitivity_noise.png": _sensitivity_plot(
            rows, "noise_sigma_m", np.linspace(0.0, 0.02, 5), "range noise σ [m]"
        ),
    }


def _sensitivity_plot(
    rows: list[dict[str, object]], key: str, edges: np.ndarray, label: str
) -> bytes:
    """Blocking-or-collision rate per controller in bins of ``key`` (edges), with 95 % CIs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(8, 4))
    names = list(dict.fromkeys(str(r["controller"]) for r in rows))
    centres = (edges[:-1] + edges[1:]) / 2
    width = (edges[1] - edges[0]) / (len(names) + 1)
    for i, name in enumerate(names):
        mine = [r for r in rows if r["controller"] == name]
        rates, lows, highs = [], [], []
        for low_edge, high_edge in itertools.pairwise(edges):
            chosen = [r for r in mine if low_edge <= float(r[key]) < high_edge]  # type: ignore[arg-type]
            if not chosen:
                rates.append(math.nan)
                lows.append(0.0)
                highs.append(0.0)
                continue
            k = sum(1 for r in chosen if r["blocking"] or r["collision"])
            low, high = clopper_pearson(k, len(chosen))
            rate = k / len(chosen)
            rates.append(rate)
            lows.append(rate - low)
            highs.append(high - rate)
        x = centres + (i - (len(names) - 1) / 2) * width
        axis.errorbar(x, rates, yerr=[lows, highs], fmt="o", capsize=3, label=name)
    axis.set_xlabel(label)
    axis.set_ylabel("blocking or collision rate (95 % CI)")
    axis.set_ylim(-0.02, 1.02)
    axis.grid(alpha=0.3)
    axis.legend(fontsize=8)
    data = figure_png(figure)
    plt.close(figure)
    return data


def write_evaluation_report(
    folder: str | os.PathLike[str],
    rows: list[dict[str, object]],
    *,
    settings: dict[str, object],
    timings: list[dict[str, object]] | None = None,
) -> dict[str, dict[str, object]]:
    """Write the evaluation's files; returns the summary.

    ``results.parquet``, ``summary.json``, ``table.md``, the sensitivity PNGs and
    ``report.html`` are the same bytes for the same rows; the wall times, if given, go to
    ``timings.json``.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    table = pa.Table.from_pylist(rows)
    provenance = {
        "kind": "evaluation results",
        "pedlab_version": pedlab_version(),
        "settings": settings,
    }
    table = table.replace_schema_metadata({"pedlab": strict_json(provenance, sort_keys=True)})
    import io

    buffer = io.BytesIO()
    pq.write_table(table, buffer)
    write_atomic(folder / "results.parquet", buffer.getvalue())
    summary = summarise_outcomes(rows)
    paired = against_baseline(rows)
    write_atomic(
        folder / "summary.json",
        strict_json({"settings": settings, "controllers": summary, "against_" + BASELINE: paired}),
    )
    plots = evaluation_plots(rows)
    for name, data in plots.items():
        write_atomic(folder / name, data)
    write_atomic(folder / "table.md", format_table(summary) + format_paired(paired))
    if timings is not None:
        write_atomic(folder / "timings.json", strict_json(timings))
    header = (
        "<tr><th>controller</th><th>runs</th><th>success (passed, body ≥ 0.45 m)</th>"
        "<th>success on the 0.1 m cut</th><th>passed</th>"
        "<th>collision</th><th>near miss (&lt; 0.2 m)</th><th>furniture</th><th>blocking</th>"
        "<th>timeout</th><th>same-way dodge (from motion)</th>"
        "<th>min separation [m]</th><th>time to goal [s]</th>"
        "<th>dances (mean)</th></tr>"
    )
    body_rows = []
    for name, entry in summary.items():
        cells = [f"<td>{html.escape(name)}</td><td>{entry['runs']}</td>"]
        for rate in RATES:
            value = cast(dict[str, Any], entry[rate])
            low, high = value["ci95"]
            cells.append(f"<td>{value['rate']:.1%} [{low:.1%}, {high:.1%}]</td>")
        for key, statistic in (
            ("min_separation_m", "median"),
            ("time_to_goal_s", "median"),
            ("dances", "mean"),
        ):
            value = cast(dict[str, Any], entry[key])
            cells.append(f"<td>{value[statistic]:.2f}</td>")
        body_rows.append(f"<tr>{''.join(cells)}</tr>")
    body = f"""<h1>Controllers compared</h1>
<p>{settings.get("trials")} trials of the {html.escape(str(settings.get("base")))} encounter
(seed {settings.get("seed")}) in the {html.escape(str(settings.get("scene", "empty")))} scene
with {settings.get("walkers", 1)} walker(s), every controller on the same pedestrians and
sensor noise; the persons estimated by {html.escape(_estimation(settings))}.
Rates with Clopper-Pearson 95 % intervals; medians over the runs.</p>
<table>{header}{"".join(body_rows)}</table>
<h2>Sensitivity to the pedestrian's compliance</h2>
{image_tag(plots["sensitivity_p_comply.png"], "p_comply")}
<h2>Sensitivity to the sensor's noise</h2>{image_tag(plots["sensitivity_noise.png"], "noise")}"""
    write_atomic(folder / "report.html", page("pedlab evaluation", body))
    return summary


def _estimation(settings: dict[str, object]) -> str:
    """What estimated the persons, in words."""
    if settings.get("estimator", "tracker") == "oracle":
        delay = float(cast(float, settings.get("oracle_delay_s", 0.0)))
        return "the oracle (true gait events" + (f", {delay:g} s late)" if delay else ")")
    rule = settings.get("landing_rule")
    return "the tracker" + (f" with the {rule} landing rule" if rule else "")


def format_table(summary: dict[str, dict[str, object]]) -> str:
    """The side-by-side table as Markdown (what ``pedlab evaluate`` prints)."""
    lines = [
        "| controller | runs | success (body ≥ 0.45 m) | success (cut ≥ 0.45 m) | passed | "
        "collision | near miss (< 0.2 m) | furniture | blocking | timeout | same-way (motion) | "
        "min sep [m] | time to goal [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, entry in summary.items():
        cells = [name, str(entry["runs"])]
        for rate in RATES:
            value = cast(dict[str, Any], entry[rate])
            low, high = value["ci95"]
            cells.append(f"{value['rate']:.1%} [{low:.1%}, {high:.1%}]")
        for key in ("min_separation_m", "time_to_goal_s"):
            value = cast(dict[str, Any], entry[key])
            cells.append(f"{value['median']:.2f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def format_models(summaries: dict[tuple[str, float], dict[str, Any]]) -> str:
    """The controllers under each walker model and latency (Markdown; ``models.md``).

    ``summaries``: each evaluation's ``summary.json``, by (model, latency). Per row the
    success (the body ≥ 0.45 m), passing, collision and blocking rates with their 95 %
    intervals, the median minimum separation, and the success against the baseline on the
    same trials.
    """
    lines = [
        f"| walker | τ [s] | controller | runs | success (body ≥ 0.45 m) | passed | collision | "
        f"blocking | min sep [m] | success vs {BASELINE} |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (model, latency), summary in summaries.items():
        paired = summary.get("against_" + BASELINE, {})
        for name, entry in summary["controllers"].items():
            cells = [model, f"{latency:g}", name, str(entry["runs"])]
            for rate in ("success", "passed", "collision", "blocking"):
                low, high = entry[rate]["ci95"]
                cells.append(f"{entry[rate]['rate']:.1%} [{low:.1%}, {high:.1%}]")
            cells.append(f"{entry['min_separation_m']['median']:.2f}")
            if name in paired:
                e = paired[name]["success"]
                cells.append(
                    f"{e['count']:.0f} vs {e['baseline_count']:.0f} ({e['only_controller']:.0f}/"
                    f"{e['only_baseline']:.0f}, p = {e['p_value']:.3g})"
                )
            else:
                cells.append("")
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def format_paired(paired: dict[str, dict[str, dict[str, float]]]) -> str:
    """Each controller against the baseline on the same trials (Markdown; empty without it)."""
    if not paired:
        return ""
    lines = [
        "",
        f"Against {BASELINE} on the same trials (count vs {BASELINE}'s; discordant pairs "
        "only this / only the baseline; McNemar's exact p):",
        "",
        "| controller | " + " | ".join(PAIRED_AGAINST) + " |",
        "|---|" + "---|" * len(PAIRED_AGAINST),
    ]
    for name, entry in paired.items():
        cells = [
            f"{e['count']:.0f} vs {e['baseline_count']:.0f} ({e['only_controller']:.0f}/"
            f"{e['only_baseline']:.0f}, p = {e['p_value']:.3g})"
            for e in (entry[rate] for rate in PAIRED_AGAINST)
        ]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
