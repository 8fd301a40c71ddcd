"""The estimator accuracy report's figures (:mod:`validation.report` writes them)."""

from __future__ import annotations

from typing import Any

import numpy as np

from biped.gait import SIDES
from biped.trajectory import GaitTrajectory
from validation.html import figure_png
from validation.metrics import EstimatorRun
from validation.report import GOALS, ROBOT_AHEAD_M, EstimatorTrial

__all__ = ["report_plots"]

_COLOURS = {"left": "tab:green", "right": "tab:red"}


def report_plots(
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
