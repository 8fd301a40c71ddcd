"""The estimator accuracy report: ``report.html``, its figures and ``metrics.json``.

The trials, the trackers compared and their scores are :mod:`validation.compare.estimator`'s;
this module draws and writes them.
"""

from __future__ import annotations

import base64
import math
import os
from dataclasses import asdict
from pathlib import Path
from typing import Any, cast

import numpy as np

from biped.gait import SIDES
from biped.trajectory import GaitTrajectory
from common.files import strict_json, write_atomic
from validation.compare.cadence import CadenceRow
from validation.compare.estimator import (
    GOALS,
    ROBOT_AHEAD_M,
    VARIANTS,
    EstimatorTrial,
    summarise,
)
from validation.compare.metrics import EstimatorRun
from validation.reports.crowd import CrowdReport
from validation.reports.html import STYLE, figure_png

__all__ = ["estimator_plots", "write_estimator_report"]

_COLOURS = {"left": "tab:green", "right": "tab:red"}


def estimator_plots(
    trials: list[EstimatorTrial],
    walks: list[GaitTrajectory],
    runs: list[dict[str, EstimatorRun]],
    summaries: dict[str, dict[str, object]],
) -> dict[str, bytes]:
    """The report's figures as PNG bytes, by file name."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return {
        "fig4_leg_paths.png": _fig4(plt, trials, walks, runs),
        "timeline.png": _timeline(plt, trials, runs),
        "accuracy.png": _accuracy(plt, summaries),
    }


def _fig4(
    plt: Any,
    trials: list[EstimatorTrial],
    walks: list[GaitTrajectory],
    runs: list[dict[str, EstimatorRun]],
) -> bytes:
    """The seed's Fig. 4 walkers: true and estimated leg paths in the robot's frame."""
    colours = _COLOURS
    fig4 = [k for k, t in enumerate(trials) if t.label.startswith("seed Fig. 4")] or [0]
    figure, axes = plt.subplots(
        len(fig4), 1, figsize=(9, 3.4 * len(fig4)), squeeze=False, constrained_layout=True
    )
    for axis, k in zip(axes[:, 0], fig4, strict=True):
        run = runs[k]["seed eq. 13"]
        for side in SIDES:
            # In the robot's frame, as the seed plots it: the laser at the origin.
            truth = walks[k].section_centroid_m[side]
            axis.plot(
                ROBOT_AHEAD_M - truth[:, 0],
                -truth[:, 1],
                color=colours[side],
                lw=0.8,
                alpha=0.5,
                label=f"{side} true",
            )
            axis.plot(
                ROBOT_AHEAD_M - run.position[side][:, 0],
                -run.position[side][:, 1],
                ".",
                ms=2.5,
                color=colours[side],
                label=f"{side} estimated",
            )
        axis.set_title(trials[k].label)
        axis.set_xlabel("distance ahead of the robot [m]")
        axis.set_ylabel("lateral [m]")
        axis.set_ylim(-0.4, 0.4)
        axis.invert_xaxis()
        axis.legend(loc="upper left", fontsize=7, ncol=4)
    png = figure_png(figure)
    plt.close(figure)
    return png


def _timeline(plt: Any, trials: list[EstimatorTrial], runs: list[dict[str, EstimatorRun]]) -> bytes:
    """The first trial's true and estimated stages, heel strikes and landings over time."""
    colours = _COLOURS
    run = runs[0]["seed eq. 13"]
    figure, axis = plt.subplots(figsize=(10, 3), constrained_layout=True)
    axis.step(run.time_s, run.true_stage, where="post", color="black", lw=1.2, label="true stage")
    axis.step(
        run.time_s,
        run.stage + 0.08,
        where="post",
        color="tab:blue",
        lw=1.0,
        label="estimated stage",
    )
    for time, side in run.heel_strikes:
        axis.axvline(time, color=colours[side], lw=0.8, ls="--")
    for time, side in run.landings:
        axis.plot(time, 4.6, "v", color=colours[side])
    axis.set_yticks(range(5), ["DS", "1", "2", "3", "4"])
    axis.set_xlabel("time [s]  (dashed: true heel strikes; triangles: estimated landings)")
    axis.set_title(f"{trials[0].label}: stages and landings, seed filter")
    axis.legend(loc="lower right", fontsize=7)
    png = figure_png(figure)
    plt.close(figure)
    return png


def _accuracy(plt: Any, summaries: dict[str, dict[str, object]]) -> bytes:
    """Position RMSE (all scans, hidden) and the landing latencies, per variant."""
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.2), constrained_layout=True)
    names = list(summaries)
    hidden = [float(summaries[n]["hidden_position_rmse_m"]) for n in names]  # type: ignore[arg-type]
    overall = [float(summaries[n]["position_rmse_m"]) for n in names]  # type: ignore[arg-type]
    x = np.arange(len(names))
    axes[0].bar(x - 0.2, overall, 0.4, label="all scans")
    axes[0].bar(x + 0.2, hidden, 0.4, label="while hidden")
    axes[0].axhline(
        GOALS["hidden_position_rmse_m"], color="black", ls=":", lw=1, label="goal (hidden)"
    )
    axes[0].set_xticks(x, names, fontsize=8)
    axes[0].set_ylabel("position RMSE [m]")
    axes[0].legend(fontsize=7)
    for name in names:
        latencies = np.asarray(summaries[name]["landing_latencies_s"])
        if len(latencies):
            axes[1].hist(latencies * 1e3, bins=20, range=(-100, 100), histtype="step", label=name)
    axes[1].set_xlabel("landing latency [ms]")
    axes[1].legend(fontsize=7)
    png = figure_png(figure)
    plt.close(figure)
    return png


def _verdict(name: str, value: float) -> str:
    goal = GOALS[name]
    if not math.isfinite(value):
        return "n/a"
    ok = (
        value <= goal
        if name in ("hidden_position_rmse_m", "landing_latency_median_s")
        else value >= goal
    )
    return "meets" if ok else "misses"


def _gain(summaries: dict[str, dict[str, object]]) -> float:
    """1 - (the seed filter's hidden-leg RMSE) / (the constant-velocity one's); goal ≥ 0.3."""
    seed = float(summaries["seed eq. 13"]["hidden_position_rmse_m"])  # type: ignore[arg-type]
    cv = float(summaries["constant velocity"]["hidden_position_rmse_m"])  # type: ignore[arg-type]
    return 1.0 - seed / cv if cv > 0 else float("nan")


def write_estimator_report(
    folder: str | os.PathLike[str],
    trials: list[EstimatorTrial],
    walks: list[GaitTrajectory],
    runs: list[dict[str, EstimatorRun]],
    *,
    crowd: CrowdReport | None = None,
    real_logs: list[CadenceRow] | None = None,
    rates: dict[float, list[dict[str, EstimatorRun]]] | None = None,
) -> dict[str, object]:
    """Write ``report.html``, the PNGs and ``metrics.json``; returns the metrics.

    With ``rates`` (the trials' runs by scan rate,
    :func:`~validation.compare.estimator.run_estimator_rates`), a section comparing the
    variants at each rate, ``rates.png``, and their summaries under ``"rates"`` (by rate in Hz).

    With ``crowd``, the report also holds its multi-object section (and its PNGs, and its
    figures under ``"crowd"`` in the metrics); with ``real_logs``
    (:func:`validation.compare.cadence.real_log_cadence`), the cadence check on real logs
    (under ``"real_logs"``).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    summaries = {name: summarise([r[name] for r in runs]) for name in VARIANTS}
    plots = estimator_plots(trials, walks, runs, summaries)
    for name, data in plots.items():
        write_atomic(folder / name, data)
    gain = _gain(summaries)
    metrics: dict[str, object] = {
        "trials": [asdict(t) for t in trials],
        "variants": summaries,
        "goals": GOALS,
        "hidden_gain_over_constant_velocity": gain,
    }
    if crowd is not None:
        metrics["crowd"] = crowd.metrics()
        for name, data in crowd.plots.items():
            write_atomic(folder / name, data)
    if real_logs is not None:
        metrics["real_logs"] = [row.as_dict() for row in real_logs]
    by_rate = None
    if rates:
        by_rate = {
            rate: {name: summarise([r[name] for r in runs_at]) for name in VARIANTS}
            for rate, runs_at in sorted(rates.items(), reverse=True)
        }
        metrics["rates"] = {
            f"{rate:g}": {
                name: {k: v for k, v in summary.items() if k in _RATE_FIGURES}
                for name, summary in at.items()
            }
            for rate, at in by_rate.items()
        }
        plots["rates.png"] = _rates_plot(by_rate)
        write_atomic(folder / "rates.png", plots["rates.png"])
    write_atomic(folder / "metrics.json", strict_json(metrics))
    rows = []
    shown = [
        ("position_rmse_m", "position RMSE against the section centroid [m]"),
        ("hidden_position_rmse_m", "position RMSE while hidden [m]"),
        ("ankle_rmse_m", "ankle RMSE through the cut model [m]"),
        ("visible_ankle_rmse_m", "ankle RMSE, leg measured [m]"),
        ("hidden_ankle_rmse_m", "ankle RMSE while hidden [m]"),
        ("hidden_centre_to_ankle_rmse_m", "leg centre − ankle while hidden, RMSE [m]"),
        ("velocity_rmse_mps", "velocity RMSE [m/s]"),
        ("hidden_velocity_rmse_mps", "velocity RMSE while hidden [m/s]"),
        ("hidden_fraction", "fraction of leg-scans hidden"),
        ("stage_accuracy", "stage accuracy (single support)"),
        ("landing_latency_median_s", "landing |latency|, median [s]"),
        ("landing_bias_median_s", "landing latency, signed median (bias) [s]"),
        ("landing_latency_p90_s", "landing |latency|, 90th percentile [s]"),
        ("landing_report_delay_median_s", "landing reported after the heel strike, median [s]"),
        ("landing_precision", "landing precision (±100 ms)"),
        ("landing_recall", "landing recall (±100 ms)"),
        ("steady_landing_precision", "landing precision after the first step"),
        ("steady_landing_recall", "landing recall after the first step"),
        ("followed_landing_precision", "landing precision, scans going on 0.3 s after"),
        ("followed_landing_recall", "landing recall, scans going on 0.3 s after"),
        ("swaps_per_100_scans", "left/right swaps per 100 scans"),
        ("nis_mean", "mean NIS (χ² 2 dof: 2)"),
        ("nees_mean", "mean NEES (χ² 4 dof: 4)"),
        ("tracked_fraction", "fraction of scans with a track"),
    ]
    for key, label in shown:
        cells = []
        for name in VARIANTS:
            value = float(summaries[name][key])  # type: ignore[arg-type]
            verdict = f" ({_verdict(key, value)})" if key in GOALS else ""
            cells.append(f"<td>{value:.3f}{verdict}</td>")
        rows.append(f"<tr><th>{label}</th>{''.join(cells)}</tr>")
    images = "".join(
        f'<h2>{name}</h2><img src="data:image/png;base64,{base64.b64encode(data).decode()}"/>'
        for name, data in plots.items()
    )
    trial_rows = "".join(
        f"<tr><td>{t.label}</td><td>{t.stride_m:.2f}</td><td>{t.period_s:.2f}</td>"
        f"<td>{t.noise_sigma_m * 1000:.0f}</td><td>{t.spec}</td></tr>"
        for t in trials
    )
    html = f"""<!doctype html><html><head><meta charset="utf-8">
<title>pedlab estimator report</title><style>{STYLE}</style></head><body>
<h1>Estimator accuracy</h1>
<p>{len(trials)} trials; the robot stands {ROBOT_AHEAD_M} m ahead of each walker's start,
facing it. Goals: hidden-leg RMSE ≤ 3 cm, stage accuracy ≥ 95 %, landing latency median
≤ 40 ms, precision and recall ≥ 98 %, the seed filter ≥ 30 % better than constant velocity
while hidden (here: {100 * gain:.0f} %). A
landing's latency is the time it is dated to minus the heel strike's; the row "reported after
the heel strike" is when the tracker says so.</p>
<table><tr><th></th>{"".join(f"<th>{n}</th>" for n in VARIANTS)}</tr>{"".join(rows)}</table>
<h2>Trials</h2><table><tr><th>walker</th><th>stride [m]</th><th>period [s]</th><th>noise [mm]</th>
<th>laser</th></tr>{trial_rows}</table>{_rates_html(by_rate, trials)}
{crowd.html() if crowd else ""}{_cadence_html(real_logs)}
{images}</body></html>"""
    write_atomic(folder / "report.html", html)
    return metrics


_RATE_FIGURES = (
    "landing_precision",
    "landing_recall",
    "followed_landing_precision",
    "followed_landing_recall",
    "landing_latency_median_s",
    "landing_report_delay_median_s",
    "stage_accuracy",
    "hidden_position_rmse_m",
    "position_rmse_m",
    "hidden_ankle_rmse_m",
    "visible_ankle_rmse_m",
    "swaps_per_100_scans",
    "tracked_fraction",
)
"""The figures compared across rates."""


def _rates_html(
    by_rate: dict[float, dict[str, dict[str, object]]] | None, trials: list[EstimatorTrial]
) -> str:
    """The section comparing the variants at each scan rate (empty without rates)."""
    if not by_rate:
        return ""
    names = list(VARIANTS)
    rows = []
    for rate, at in by_rate.items():
        cells = []
        for name in names:
            f = {k: float(cast(float, at[name][k])) for k in _RATE_FIGURES}
            cells.append(
                f"<td>{f['landing_precision']:.2f} / {f['landing_recall']:.2f} "
                f"({f['followed_landing_precision']:.2f} / {f['followed_landing_recall']:.2f})<br>"
                f"{f['landing_report_delay_median_s'] * 1e3:.0f} ms · stage "
                f"{f['stage_accuracy']:.2f}<br>hidden {f['hidden_position_rmse_m'] * 100:.1f} cm"
                f" · swaps {f['swaps_per_100_scans']:.1f}</td>"
            )
        rows.append(f"<tr><th>{rate:g} Hz</th>{''.join(cells)}</tr>")
    specs = ", ".join(sorted({t.spec for t in trials}))
    return f"""<h2>At other scan rates</h2>
<p>The same {len(trials)} walks scanned again by the same laser ({specs}) with only its rate
changed, from the same pose with the same noise seed, and tracked by every variant. Each cell:
landing precision / recall (±100 ms), in brackets on the heel strikes the scans go on for
0.3 s after (a walk's last heel strike comes 0.1-0.3 s before its scans end, too soon for a
footprint at 10 Hz); the median delay from the heel strike to the scan that reports its
landing; stage accuracy in single support; position RMSE while hidden; left/right swaps per
100 scans. Parameters are in seconds, so no variant is retuned per rate.</p>
<table><tr><th>rate</th>{"".join(f"<th>{n}</th>" for n in names)}</tr>{"".join(rows)}</table>
<p>The figure rates.png, below with the others, draws the same figures against the rate.</p>"""


def _rates_plot(by_rate: dict[float, dict[str, dict[str, object]]]) -> bytes:
    """Landing precision, recall and report delay, and stage accuracy, against the rate."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rates = sorted(by_rate)
    figure, axes = plt.subplots(1, 4, figsize=(14, 3.2), constrained_layout=True)
    panels = (
        ("landing_precision", "landing precision", 1.0),
        ("landing_recall", "landing recall", 1.0),
        ("landing_report_delay_median_s", "reported after the heel strike [ms]", 1e3),
        ("stage_accuracy", "stage accuracy (single support)", 1.0),
    )
    for axis, (key, label, scale) in zip(axes, panels, strict=True):
        for name in VARIANTS:
            values = [float(cast(float, by_rate[r][name][key])) * scale for r in rates]
            axis.plot(rates, values, marker="o", label=name)
        axis.set_xscale("log")
        axis.set_xticks(rates, [f"{r:g}" for r in rates])
        axis.minorticks_off()
        axis.set_xlabel("scan rate [Hz]")
        axis.set_ylabel(label)
        if scale == 1.0:
            axis.set_ylim(0, 1.02)
    axes[0].legend(fontsize=7)
    png = figure_png(figure)
    plt.close(figure)
    return png


def _cadence_html(rows: list[CadenceRow] | None) -> str:
    """The real logs' cadence section (empty without rows)."""
    if not rows:
        return ""
    body = "".join(
        f"<tr><td>{r.log}</td><td>{r.topic}</td><td>{r.rule}</td>"
        f"<td>{r.result.walking_s:.1f}</td><td>{r.result.persons}</td><td>{r.result.steps}</td>"
        f"<td>{r.result.steps_per_s:.2f}</td><td>{r.result.landings}</td>"
        f"<td>{r.result.ratio:.2f}</td><td>{r.result.on_crest}</td></tr>"
        for r in rows
    )
    return f"""<h2>Real logs: landings per step</h2>
<p>No heel strike is labelled in a real log, but steps can be counted from its scans: while a
person walks, the returns from their legs (rare at their beam: the still sensor's background
is what a beam sees most) stretch along the walk as the feet part and shrink as one passes
the other, once a step; the stretch crests as the heel strikes (within a median 17 ms in the
simulator). Over the seconds each tracked person walks (body faster than 0.3 m/s for 1.5 s or
more, from its first crest to its last), the landings each rule reported against the steps
counted: 1 is one landing a step, the goal 0.8-1.2; "on a crest" counts the landings dated
within ±100 ms of one (at most one a crest). Walking along the beams, a person's rear leg
hides behind the front one and the stretch is small: the count is then the least sure.</p>
<table><tr><th>log</th><th>topic</th><th>landing rule</th><th>walking [s]</th><th>persons</th>
<th>steps counted</th><th>steps/s</th><th>landings</th><th>landings per step</th>
<th>on a crest</th></tr>{body}
</table>"""
