"""The estimator report's crowd section: multi-object figures per scanner and robot motion.

:func:`crowd_plots` draws one run from above (the scene, each walker's path, each tracked
person's path); :func:`crowd_section` is the section's HTML.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from biped.swing import SwingCache
from common.checks import check_integer
from robot.laser import LaserSpec
from validation.compare.crowd import CONDITIONS, CrowdRun, pool_scores, run_crowd
from validation.reports.html import figure_png, image_tag
from validation.run.crowd import check_crowd
from world.scene import Scene

__all__ = ["CrowdReport", "build_crowd_report", "crowd_plots", "crowd_section"]

_COLUMNS = (
    ("runs", "runs", "{:d}"),
    ("scans", "scans", "{:d}"),
    ("truths", "walker-scans in view", "{:d}"),
    ("mota", "MOTA", "{:.3f}"),
    ("motp_m", "MOTP [m]", "{:.3f}"),
    ("misses", "misses", "{:d}"),
    ("false_positives", "false positives", "{:d}"),
    ("id_switches", "ID switches", "{:d}"),
    ("id_switches_per_1000_scans", "ID switches / 1000 scans", "{:.1f}"),
    ("fragmentations", "fragmentations", "{:d}"),
    ("false_persons", "false persons", "{:d}"),
    ("false_persons_on_furniture", "false persons on furniture", "{:d}"),
)


def crowd_plots(run: CrowdRun, scene: Scene, title: str) -> bytes:
    """One run from above, as PNG bytes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(9, 6.5))
    _draw_scene(plt, axis, scene)
    for k, placed in enumerate(run.walks):
        times = np.arange(placed.start_s, placed.end_s, 0.05)
        path = np.array([placed.centre_at(float(t)) for t in times])
        axis.plot(path[:, 0], path[:, 1], "-", color="0.55", linewidth=5, alpha=0.5,
                  label="walkers (truth)" if k == 0 else None)  # fmt: skip
    tracks: dict[int, list[np.ndarray]] = {}
    for persons in run.estimates:
        for person in persons:
            tracks.setdefault(person.person_id, []).append(person.body_position)
    colours = plt.get_cmap("tab10")
    for k, (person_id, rows) in enumerate(sorted(tracks.items())):
        points = np.array(rows)
        axis.plot(points[:, 0], points[:, 1], ".", markersize=2.5, color=colours(k % 10),
                  label=f"tracked person {person_id}")  # fmt: skip
    base = [crowd_scan.true_base for crowd_scan in run.scans]
    axis.plot([b.x_m for b in base], [b.y_m for b in base], "k-", linewidth=2, label="robot")
    axis.set_aspect("equal")
    axis.set_xlim(-2.5, 9.5)
    axis.set_ylim(-4.5, 4.5)
    axis.set_xlabel("x [m]")
    axis.set_ylabel("y [m]")
    axis.set_title(title)
    axis.legend(fontsize=7, loc="upper right")
    axis.grid(alpha=0.3)
    data = figure_png(figure)
    plt.close(figure)
    return data


def _draw_scene(plt: Any, axis: Any, scene: Scene) -> None:
    for k, segment in enumerate(scene.segments):
        axis.plot(segment[:, 0], segment[:, 1], "-", color="saddlebrown", linewidth=1.2,
                  label="walls and furniture" if k == 0 else None)  # fmt: skip
    for x, y, r in scene.circles:
        axis.add_patch(plt.Circle((x, y), r, color="saddlebrown", fill=False, linewidth=1.0))


def crowd_section(
    scene: str, walkers: int, pooled: dict[str, dict[str, dict[str, float | int]]],
    plots: dict[str, bytes],
) -> str:  # fmt: skip
    """The section's HTML: one row per scanner and robot motion, then the pictures."""
    header = "".join(f"<th>{label}</th>" for _, label, _ in _COLUMNS)
    rows = []
    for spec, conditions in pooled.items():
        for condition, figures in conditions.items():
            cells = "".join(f"<td>{fmt.format(figures[key])}</td>" for key, _, fmt in _COLUMNS)
            rows.append(
                f"<tr><th>{html.escape(spec)}</th><th>{html.escape(condition)}</th>{cells}</tr>"
            )
    images = "".join(
        f"<h3>{html.escape(name)}</h3>{image_tag(data, name)}" for name, data in plots.items()
    )
    return f"""<h2>Many walkers: {walkers} in the {html.escape(scene)} scene</h2>
<p>Multi-object figures (CLEAR MOT, <code>motmetrics</code>) of the multi-person tracker with
retrodiction: a tracked person matches a walker within 0.5 m of its centre; walkers count while
they walk, in view and seen within the last second. Counts are summed over the runs; the robot
stands for a 2 s lead-in, then stands or drives at 0.2 m/s with odometry noise.</p>
<table><tr><th>scanner</th><th>robot</th>{header}</tr>{"".join(rows)}</table>{images}"""


@dataclass(frozen=True)
class CrowdReport:
    """What the estimator report shows of crowds.

    Attributes:
        scene: The scene's name.
        walkers: Walkers per run.
        pooled: Per scanner, per robot motion, the pooled figures
            (:func:`validation.compare.crowd.pool_scores`).
        plots: PNG bytes by file name.
    """

    scene: str
    walkers: int
    pooled: dict[str, dict[str, dict[str, float | int]]]
    plots: dict[str, bytes]

    def html(self) -> str:
        """The report's section."""
        return crowd_section(self.scene, self.walkers, self.pooled, self.plots)

    def metrics(self) -> dict[str, object]:
        """The section's figures for ``metrics.json``."""
        return {"scene": self.scene, "walkers": self.walkers, "results": self.pooled}


def build_crowd_report(
    scene: str,
    walkers: int,
    runs: int,
    specs: list[str],
    *,
    cache: SwingCache | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    dry_run: bool = False,
) -> CrowdReport:
    """Run ``runs`` crowds per scanner and robot motion (seeds 0…runs-1) and pool them.

    With ``dry_run`` only the arguments are checked (an empty report is returned).

    Raises:
        ValueError: For an unknown scene, scanner or a number of walkers or runs out of range.
    """
    check_integer("crowd runs", runs, 1, 1000)
    check_crowd(scene, walkers)
    if not specs:
        raise ValueError("give at least one laser preset for the crowd runs")
    for spec in specs:
        LaserSpec.preset(spec)
    if dry_run:
        return CrowdReport(scene, walkers, {}, {})
    pooled: dict[str, dict[str, dict[str, float | int]]] = {}
    plots: dict[str, bytes] = {}
    total, done = len(specs) * len(CONDITIONS) * runs, 0
    for spec in specs:
        pooled[spec] = {}
        for number, condition in enumerate(CONDITIONS):
            scores = []
            for seed in range(runs):
                if progress is not None:
                    progress("crowd run", done, total)
                run = run_crowd(scene, walkers, spec, condition, seed, cache=cache)
                scores.append(run.score)
                done += 1
                if seed == 0:
                    name = f"crowd_{spec}_{'still' if number == 0 else 'driving'}.png"
                    title = f"{scene}, {walkers} walkers, {spec}, {condition} (seed 0)"
                    plots[name] = crowd_plots(run, Scene.preset(scene), title)
            pooled[spec][condition] = pool_scores(scores)
    if progress is not None:
        progress("crowd run", total, total)
    return CrowdReport(scene, walkers, pooled, plots)
