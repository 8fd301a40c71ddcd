"""Monte Carlo comparison of the controllers on shared seeds.

:func:`evaluate` samples ``trials`` encounters (:func:`~validation.scenario.sample_scenario`:
walker, offset, angle, p_comply, p_right and sensor noise drawn per trial) from one seed and
runs every controller on every trial with the same scenario and the same run seed, so the
controllers meet the same pedestrians with the same sensor noise. Each run's
:class:`~validation.outcome.EncounterOutcome` is a row of ``results.parquet``; the table
gives per controller the success, collision, blocking and timeout rates with Clopper-Pearson
95 % intervals, and the medians of the minimum separation and the time to goal. Because
p_comply and the noise are sampled per trial, the sensitivity plots bin the same runs by
them (no extra runs). Runs go to local processes, or to a Dask cluster; the table does not
depend on which.
"""

from __future__ import annotations

import html
import itertools
import json
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, cast

import numpy as np

from biped import SwingCache
from common.checks import check_in_range
from common.files import write_atomic
from control import CONTROLLERS
from validation.html import figure_png, image_tag, page
from validation.outcome import clopper_pearson, encounter_outcome
from validation.parallel import map_jobs
from validation.scenario import Scenario, sample_scenario, scenario

__all__ = [
    "evaluate",
    "format_table",
    "sample_encounters",
    "summarise_outcomes",
    "write_evaluation_report",
]

_RATES = ("success", "collision", "blocking", "timeout", "same_way")


def sample_encounters(
    trials: int, seed: int = 0, base: str = "head-on"
) -> list[tuple[Scenario, int]]:
    """The trials' scenarios and run seeds, the same for every controller.

    Args:
        trials: Number of trials, in [1, 100000].
        seed: The evaluation's seed.
        base: The scenario the trials vary.
    """
    check_in_range("trials", trials, 1, 100_000)
    base_scenario = scenario(base)
    children = np.random.SeedSequence(seed).spawn(trials)
    out = []
    for child in children:
        rng = np.random.default_rng(child)
        sampled = sample_scenario(rng, base=base_scenario)
        out.append((sampled, int(rng.integers(0, 2**31 - 1))))
    return out


def _run(
    job: tuple[int, str, dict[str, object], int, str | None],
) -> tuple[dict[str, object], dict[str, object]]:
    """One run: its outcome row and its timing (module level, so Dask can pickle it)."""
    from validation.simulation import run_encounter

    trial, controller, scenario_values, seed, cache_dir = job
    cache = _CACHES.setdefault(cache_dir or "", SwingCache(cache_dir))
    record = run_encounter(Scenario.from_dict(scenario_values), controller, seed=seed, cache=cache)
    row = encounter_outcome(record).to_dict()
    row["trial"] = trial
    timing = {
        "trial": trial,
        "controller": record.controller,
        "wall_s": record.wall_s,
        "real_time_factor": record.real_time_factor if record.wall_s > 0 else None,
    }
    return row, timing


_CACHES: dict[str, SwingCache] = {}


def evaluate(
    trials: int = 300,
    controllers: Sequence[str] = tuple(CONTROLLERS),
    *,
    seed: int = 0,
    workers: int = 1,
    scheduler: str | None = None,
    cache_dir: str | None = None,
    base: str = "head-on",
    progress: Callable[[str, int, int], None] | None = None,
) -> tuple[list[dict[str, object]], list[dict[str, object]]]:
    """Run every controller on every trial.

    Returns:
        The outcome rows, sorted by (trial, controller) — the same for the same seed on any
        machine — and each run's wall time and real-time factor, in the same order.

    Raises:
        ValueError: For an unknown controller (the message lists them).
    """
    unknown = sorted(set(controllers) - set(CONTROLLERS))
    if unknown or not controllers:
        raise ValueError(
            f"controllers must be some of {', '.join(CONTROLLERS)}, got {', '.join(controllers)}"
        )
    jobs = [
        (trial, name, sampled.to_dict(), run_seed, cache_dir)
        for trial, (sampled, run_seed) in enumerate(sample_encounters(trials, seed, base))
        for name in controllers
    ]
    results: dict[int, tuple[dict[str, object], dict[str, object]]] = {}
    if progress is not None:
        progress("run", 0, len(jobs))
    for done, (index, result) in enumerate(
        map_jobs(_run, jobs, workers=workers, scheduler=scheduler), start=1
    ):
        results[index] = result
        if progress is not None:
            progress("run", done, len(jobs))
    ordered = [results[i] for i in range(len(jobs))]  # jobs are by (trial, controller)
    return [row for row, _ in ordered], [timing for _, timing in ordered]


def summarise_outcomes(rows: list[dict[str, object]]) -> dict[str, dict[str, object]]:
    """Per controller: counts, rates with 95 % intervals, medians (JSON-ready)."""
    names = list(dict.fromkeys(str(r["controller"]) for r in rows))
    summary: dict[str, dict[str, object]] = {}
    for name in names:
        mine = [r for r in rows if r["controller"] == name]
        n = len(mine)
        entry: dict[str, object] = {"runs": n}
        for rate in _RATES:
            k = sum(1 for r in mine if r[rate])
            low, high = clopper_pearson(k, n)
            entry[rate] = {"count": k, "rate": k / n, "ci95": [low, high]}
        outcomes: dict[str, int] = {}
        for r in mine:
            outcomes[str(r["outcome"])] = outcomes.get(str(r["outcome"]), 0) + 1
        entry["outcomes"] = dict(sorted(outcomes.items()))

        def values(key: str, rows_: list[dict[str, object]] = mine) -> np.ndarray:
            data = np.array([float(cast(float, r[key])) for r in rows_], dtype=float)
            return data[np.isfinite(data)]

        for key in (
            "min_separation_m",
            "time_to_goal_s",
            "intimate_s",
            "personal_s",
            "path_length_ratio",
            "dances",
            "turn_after_true_landing_s",
            "turn_after_estimated_landing_scans",
            "turn_after_dated_landing_s",
        ):
            data = values(key)
            entry[key] = {
                "median": float(np.median(data)) if len(data) else math.nan,
                "mean": float(np.mean(data)) if len(data) else math.nan,
                "count": len(data),
            }
        scans = values("turn_after_estimated_landing_scans")
        entry["turn_within_one_scan"] = (
            float(np.mean(np.abs(scans) <= 1)) if len(scans) else math.nan
        )
        summary[name] = entry
    return summary


def _sensitivity_plot(
    rows: list[dict[str, object]], key: str, edges: np.ndarray, label: str
) -> bytes:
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
    import io

    buffer = io.BytesIO()
    pq.write_table(table, buffer)
    write_atomic(folder / "results.parquet", buffer.getvalue())
    summary = summarise_outcomes(rows)
    write_atomic(
        folder / "summary.json",
        json.dumps({"settings": settings, "controllers": summary}, indent=2, allow_nan=True),
    )
    plots = {
        "sensitivity_p_comply.png": _sensitivity_plot(
            rows, "p_comply", np.linspace(0.5, 1.0, 6), "the pedestrian's p_comply"
        ),
        "sensitivity_noise.png": _sensitivity_plot(
            rows, "noise_sigma_m", np.linspace(0.0, 0.02, 5), "range noise σ [m]"
        ),
    }
    for name, data in plots.items():
        write_atomic(folder / name, data)
    write_atomic(folder / "table.md", format_table(summary))
    if timings is not None:
        write_atomic(folder / "timings.json", json.dumps(timings, indent=2))
    header = (
        "<tr><th>controller</th><th>runs</th><th>success</th><th>collision</th>"
        "<th>blocking</th><th>timeout</th><th>same-way dodge (from motion)</th>"
        "<th>min separation [m]</th><th>time to goal [s]</th>"
        "<th>dances (mean)</th></tr>"
    )
    body_rows = []
    for name, entry in summary.items():
        cells = [f"<td>{html.escape(name)}</td><td>{entry['runs']}</td>"]
        for rate in _RATES:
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
(seed {settings.get("seed")}), every controller on the same pedestrians and sensor noise.
Rates with Clopper-Pearson 95 % intervals; medians over the runs.</p>
<table>{header}{"".join(body_rows)}</table>
<h2>Sensitivity to the pedestrian's compliance</h2>
{image_tag(plots["sensitivity_p_comply.png"], "p_comply")}
<h2>Sensitivity to the sensor's noise</h2>{image_tag(plots["sensitivity_noise.png"], "noise")}"""
    write_atomic(folder / "report.html", page("pedlab evaluation", body))
    return summary


def format_table(summary: dict[str, dict[str, object]]) -> str:
    """The side-by-side table as Markdown (what ``pedlab evaluate`` prints)."""
    lines = [
        "| controller | runs | success | collision | blocking | timeout | same-way (motion) | "
        "min sep [m] | time to goal [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, entry in summary.items():
        cells = [name, str(entry["runs"])]
        for rate in _RATES:
            value = cast(dict[str, Any], entry[rate])
            low, high = value["ci95"]
            cells.append(f"{value['rate']:.1%} [{low:.1%}, {high:.1%}]")
        for key in ("min_separation_m", "time_to_goal_s"):
            value = cast(dict[str, Any], entry[key])
            cells.append(f"{value['median']:.2f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
