"""The gait-realism report: ``report.html``, its figures and ``metrics.json``.

The walks and their scores are :mod:`validation.compare.gait`'s; this module draws them as a
gait lab shows a walk (joint angles over the normalised cycle on the reference's mean ± 1 SD
band) and adds what the laser at the plane's height sees of a leg through the cycle: which part
the plane cuts, the cut's area, and where its centroid lies from the ankle.
"""

from __future__ import annotations

import html
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from biped.kinematics import CYCLE_PERCENT, normalised
from biped.model import HumanModel
from biped.section import LegSectioner
from biped.trajectory import GaitTrajectory
from common.files import strict_json, write_atomic
from validation.compare.gait import (
    COMPARED,
    GOALS,
    Normative,
    WalkFigures,
    goal_checks,
)
from validation.reports.html import figure_png, image_tag, page

__all__ = ["LaserView", "laser_view", "write_gait_report"]

_TITLES = {
    "thigh": "hip: thigh from the vertical [°]",
    "knee": "knee flexion [°]",
    "ankle": "ankle dorsiflexion [°]",
}


class LaserView:
    """What the laser's plane cuts of one leg over one cycle, at the 51 points.

    Attributes:
        area_cm2: The cut's area [cm²] (0 where the plane misses the leg).
        offset_cm: Its centroid's distance ahead of the ankle along the walking direction
            [cm] (NaN where there is no cut).
        lateral_cm: Its distance from the ankle across it, to the walker's left [cm].
    """

    def __init__(self, area_cm2: np.ndarray, offset_cm: np.ndarray, lateral_cm: np.ndarray):
        self.area_cm2 = area_cm2
        self.offset_cm = offset_cm
        self.lateral_cm = lateral_cm


def laser_view(human: HumanModel, walk: GaitTrajectory, figures: WalkFigures) -> LaserView:
    """The cut of the first steady cycle's leg by the plane, from its samples (pinocchio FK)."""
    cycle = (figures.steady or figures.cycles)[0].cycle
    times = cycle.heel_strike_s + CYCLE_PERCENT / 100.0 * cycle.period_s
    sectioner = LegSectioner(human)
    area, offset, lateral = (np.full(len(times), np.nan) for _ in range(3))
    for k, time in enumerate(times):
        q = walk.configuration_at(float(time))
        section = sectioner.sections(q, walk.section_height_m)[cycle.side]
        rotation = human.transform_frame_to_world(q, "trunk")[:3, :3]
        forward = rotation[:2, 0] / np.linalg.norm(rotation[:2, 0])
        left = np.array([-forward[1], forward[0]])
        ankle = np.array(
            [np.interp(time, walk.time_s, walk.ankle_m[cycle.side][:, i]) for i in (0, 1)]
        )
        area[k] = section.area_m2 * 1e4
        if not section.is_empty:
            offset[k] = float((section.centroid - ankle) @ forward) * 100
            lateral[k] = float((section.centroid - ankle) @ left) * 100
    return LaserView(area, offset, lateral)


def _band(axis: Any, normative: Normative, joint: str) -> None:
    mean, sd = normative.mean_deg[joint], normative.sd_deg[joint]
    axis.fill_between(
        normative.percent, mean - sd, mean + sd, color="0.85", label="reference ± 1 SD"
    )
    axis.plot(normative.percent, mean, color="0.4", lw=1.2, label="reference mean")


def _steady_mean(walk: WalkFigures, joint: str) -> np.ndarray:
    return np.mean([c.curves_deg[joint] for c in (walk.steady or walk.cycles)], axis=0)


def _angles_figure(
    plt: Any, walk: WalkFigures, normative: Normative, before: WalkFigures | None
) -> bytes:
    figure, axes = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    for axis, joint in zip(axes, COMPARED, strict=True):
        _band(axis, normative, joint)
        if before is not None:
            axis.plot(
                CYCLE_PERCENT, _steady_mean(before, joint), color="0.25", lw=1.0, ls=(0, (1, 1.5)),
                label=f"before: {before.label}",
            )  # fmt: skip
        groups = (
            (walk.steady, {"color": "tab:blue", "lw": 0.8, "alpha": 0.7}, "steady cycles"),
            (walk.transitions, {"color": "tab:orange", "lw": 0.9, "ls": "--"}, "first and last"),
        )
        for cycles, style, name in groups:
            for n, figures in enumerate(cycles):
                label = f"pedlab, {name}" if n == 0 else None
                axis.plot(CYCLE_PERCENT, figures.curves_deg[joint], label=label, **style)
        if walk.steady:
            axis.axvline(walk.steady[0].cycle.stance_percent, color="tab:blue", lw=0.6, ls=":")
        axis.set_title(_TITLES[joint])
        axis.set_xlabel("% of the gait cycle (heel strike to heel strike)")
        axis.set_xlim(0, 100)
    axes[0].legend(fontsize=7, loc="best")
    figure.suptitle(f"{walk.label}: joint angles against Schwartz et al. 2008 (dotted: toe-off)")
    return figure_png(figure)


def _walks_figure(plt: Any, walks: list[WalkFigures], normative: Normative) -> bytes:
    figure, axes = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(walks), 1)))
    for axis, joint in zip(axes, COMPARED, strict=True):
        _band(axis, normative, joint)
        for colour, walk in zip(colours, walks, strict=True):
            axis.plot(
                CYCLE_PERCENT, _steady_mean(walk, joint), color=colour, lw=1.1, label=walk.label
            )
        axis.set_title(_TITLES[joint])
        axis.set_xlabel("% of the gait cycle")
        axis.set_xlim(0, 100)
    axes[0].legend(fontsize=7)
    figure.suptitle("mean of the steady cycles at each speed and height")
    return figure_png(figure)


def _laser_figure(
    plt: Any,
    walk: WalkFigures,
    view: LaserView,
    plane_m: float,
    before: tuple[WalkFigures, LaserView] | None,
) -> bytes:
    cycle = (walk.steady or walk.cycles)[0].cycle
    figure, axes = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    feet, side = walk.feet, cycle.side
    for name, values, style in (
        ("foot, lowest point", feet.lowest_m[side], "-"),
        ("toe", feet.toe_m[side], "--"),
        ("heel", feet.heel_m[side], "-."),
        ("shank, lowest point", feet.shank_lowest_m[side], ":"),
    ):
        axes[0].plot(
            CYCLE_PERCENT, 100 * normalised(feet.time_s, values, cycle), ls=style, label=name
        )
    axes[0].axhline(100 * plane_m, color="tab:red", lw=0.8, label="laser plane")
    axes[0].set_ylim(-1, 40)
    axes[0].set_ylabel("height [cm]")
    axes[0].set_title(f"{side} foot and shank over the cycle")
    axes[1].plot(CYCLE_PERCENT, view.area_cm2, color="tab:purple", label="pedlab")
    axes[1].set_ylabel("area [cm²]")
    axes[1].set_title(f"the cut at {100 * plane_m:.0f} cm: area")
    axes[2].plot(CYCLE_PERCENT, view.offset_cm, color="tab:green", label="ahead of the ankle")
    axes[2].plot(CYCLE_PERCENT, view.lateral_cm, color="tab:gray", label="to the left")
    if before is not None:
        plain, plain_view = before
        plain_cycle = (plain.steady or plain.cycles)[0].cycle
        heel = 100 * normalised(plain.feet.time_s, plain.feet.heel_m[plain_cycle.side], plain_cycle)
        earlier: dict[str, Any] = {"color": "0.25", "ls": (0, (1, 1.5)), "lw": 1.0}
        axes[0].plot(CYCLE_PERCENT, heel, label="heel, before", **earlier)
        axes[1].plot(CYCLE_PERCENT, plain_view.area_cm2, label=f"before: {plain.label}", **earlier)
        axes[2].plot(CYCLE_PERCENT, plain_view.offset_cm, label="ahead, before", **earlier)
        axes[1].legend(fontsize=7)
    axes[0].legend(fontsize=7)
    axes[2].set_ylabel("[cm]")
    axes[2].set_title("the cut's centroid from the ankle")
    axes[2].legend(fontsize=7)
    for axis in axes:
        axis.set_xlabel("% of the gait cycle")
        axis.set_xlim(0, 100)
        axis.axvline(cycle.stance_percent, color="0.5", lw=0.6, ls=":")
    figure.suptitle(f"{walk.label}: what the laser's plane cuts (dotted: toe-off)")
    return figure_png(figure)


def _summary(walk: WalkFigures) -> dict[str, Any]:
    cycles = walk.steady or walk.cycles

    def mean(key: str) -> float:
        return float(np.mean([getattr(c, key) for c in cycles]))

    return {
        "label": walk.label,
        "height_m": walk.height_m,
        "speed_mps": walk.speed_mps,
        "cycles": len(walk.cycles),
        "steady_cycles": len(walk.steady),
        "rms_deg": {j: float(np.mean([c.rms_deg[j] for c in cycles])) for j in COMPARED},
        "knee_rms_first_last_deg": [c.rms_deg["knee"] for c in walk.transitions],
        "knee_swing_peak_deg": mean("knee_swing_peak_deg"),
        "knee_swing_peak_percent": mean("knee_swing_peak_percent"),
        "loading_peak_deg": mean("loading_peak_deg"),
        "loading_peak_percent": mean("loading_peak_percent"),
        "stance_percent": float(np.mean([c.cycle.stance_percent for c in cycles])),
        "double_support_percent": float(np.mean([c.cycle.double_support_percent for c in cycles])),
        "min_toe_clearance_m": float(min(c.min_toe_clearance_m for c in walk.cycles)),
        "plane_cuts_foot_percent": mean("plane_cuts_foot_percent"),
        "plane_cuts_shank_percent": mean("plane_cuts_shank_percent"),
        "heel_above_plane_percent": mean("heel_above_plane_percent"),
        "heel_below_plane_percent": mean("heel_below_plane_percent"),
        "at_events": {
            event: {joint: _event_values(cycles[0].at_events[event][joint]) for joint in COMPARED}
            for event in ("heel_strike", "toe_off", "mid_swing")
        },
    }


def _event_values(values: tuple[float, float, float]) -> dict[str, float]:
    value, mean, sd = values
    return {"value_deg": value, "reference_mean_deg": mean, "reference_sd_deg": sd}


def write_gait_report(
    folder: str | Path,
    walks: list[WalkFigures],
    trajectories: list[GaitTrajectory],
    human: HumanModel,
    normative: Normative,
    before: tuple[WalkFigures, GaitTrajectory] | None = None,
) -> dict[str, Any]:
    """Write ``report.html``, the PNGs and ``metrics.json``; returns the metrics.

    The first walk is the comfortable one the goals are checked on; its laser view is drawn,
    and, with ``before`` (the same subject walked another way, e.g. the plain ballistic
    walker), that walk's angles and laser view beside it.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    main, trajectory = walks[0], trajectories[0]
    view = laser_view(human, trajectory, main)
    plane = trajectory.section_height_m
    earlier = None if before is None else (before[0], laser_view(human, before[1], before[0]))
    plots = {
        "angles.png": _angles_figure(plt, main, normative, None if before is None else before[0]),
        "speeds_heights.png": _walks_figure(plt, walks, normative),
        "laser_plane.png": _laser_figure(plt, main, view, plane, earlier),
    }
    plt.close("all")
    checks = goal_checks(main)
    summaries = [_summary(w) for w in walks]
    before_summary = None if before is None else _summary(before[0])
    metrics: dict[str, Any] = {
        "reference": normative.source,
        "goals": GOALS,
        "checks": [asdict(c) for c in checks],
        "walks": summaries,
        "before": before_summary,
        "laser_plane_m": plane,
        "laser_view": {
            "percent": CYCLE_PERCENT.tolist(),
            "area_cm2": view.area_cm2.tolist(),
            "offset_cm": view.offset_cm.tolist(),
            "lateral_cm": view.lateral_cm.tolist(),
        },
    }
    for name, data in plots.items():
        write_atomic(folder / name, data)
    write_atomic(folder / "metrics.json", strict_json(metrics))
    met = sum(c.met for c in checks)
    check_rows = "".join(
        f"<tr><td>{html.escape(c.name)}</td><td>{html.escape(c.measured)}</td>"
        f"<td>{html.escape(c.goal)}</td><td>{'met' if c.met else '<b>not met</b>'}</td></tr>"
        for c in checks
    )
    walk_rows = "".join(
        f"<tr><td>{html.escape(s['label'])}</td><td>{s['steady_cycles']}/{s['cycles']}</td>"
        f"<td>{s['rms_deg']['thigh']:.1f}</td><td>{s['rms_deg']['knee']:.1f}</td>"
        f"<td>{s['rms_deg']['ankle']:.1f}</td>"
        f"<td>{s['knee_swing_peak_deg']:.0f}° at {s['knee_swing_peak_percent']:.0f} %</td>"
        f"<td>{s['loading_peak_deg']:.0f}° at {s['loading_peak_percent']:.0f} %</td>"
        f"<td>{s['stance_percent']:.0f}</td><td>{s['double_support_percent']:.0f}</td>"
        f"<td>{100 * s['min_toe_clearance_m']:.2f}</td>"
        f"<td>{s['plane_cuts_foot_percent']:.0f} / {s['plane_cuts_shank_percent']:.0f}</td>"
        f"<td>{s['heel_above_plane_percent']:.0f} / {s['heel_below_plane_percent']:.0f}</td></tr>"
        for s in summaries + ([] if before_summary is None else [before_summary])
    )
    before_note = (
        ""
        if before is None
        else f"""<p>The last row, {html.escape(before[0].label)}, is the walk before the
stance was made to flex and push off (a straight stance leg, the stance foot flat until
toe-off, the OCP's own toe-off knee), drawn dotted dark grey in the figures: what the laser saw
before.</p>"""
    )
    images = "".join(f"<h2>{name}</h2>{image_tag(data, name)}" for name, data in plots.items())
    body = f"""<h1>Gait realism</h1>
<p>The walker's sagittal joint angles over the normalised cycle (heel strike to heel strike of
the same foot) against {html.escape(normative.source)}: mean ± 1 SD of typically developing
children at self-selected speed (adult tables, Winter's normal cadence or Perry &amp; Burnfield,
were not at hand as data with a licence to ship them). The
reference's hip angle is the thigh relative to a pelvis tilted about 12° forward, so the
walker's thigh inclination from the vertical is compared with the reference's hip flexion less
its pelvic tilt. Goals ({met} of {len(checks)} met) are checked on the first walk,
{html.escape(main.label)}, over its steady cycles (not the first from standing nor the last to
rest).</p>
<table><tr><th>goal</th><th>measured</th><th>target</th><th></th></tr>{check_rows}</table>
<h2>Walks</h2>
<table><tr><th>walk</th><th>steady / cycles</th><th>hip RMS [°]</th><th>knee RMS [°]</th>
<th>ankle RMS [°]</th><th>knee swing peak</th><th>loading-response peak</th>
<th>stance [%]</th><th>double support [%]</th><th>min toe clearance [cm]</th>
<th>plane cuts foot / shank [% of cycle]</th><th>heel up / down through the plane [%]</th></tr>
{walk_rows}</table>
{before_note}
<p>Normative timing: stance ≈ 60 %, double support ≈ 2 × 10 %, minimum toe clearance
1.3-2 cm near mid-swing. The laser's plane is {100 * plane:.0f} cm above the floor; "plane
cuts foot / shank" is the share of the cycle it crosses each mesh (the foot mesh reaches up to
the ankle), "heel up / down" when the heel rises through it and comes back down (figure
laser_plane.png).</p>
{images}"""
    write_atomic(folder / "report.html", page("pedlab gait realism report", body))
    return metrics
