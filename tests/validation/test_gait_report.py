"""The gait-realism report: the shipped reference, the scoring, and `pedlab report gait`."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from biped.kinematics import CYCLE_PERCENT
from biped.model import HumanModel
from biped.trajectory import GaitTrajectory
from validation.cli import main
from validation.compare.gait import (
    NORMATIVE_FILE,
    goal_checks,
    load_normative,
    measure_walk,
)


def test_the_shipped_reference_is_schwartz_2008_as_published() -> None:
    """The curve's landmarks as DESIGN.md quotes the paper (knee) and the cited bands."""
    normative = load_normative()
    knee = normative.mean_deg["knee"]
    assert normative.percent.tolist() == CYCLE_PERCENT.tolist()
    assert knee[0] == pytest.approx(5.5, abs=1.0)  # ~5° at heel strike
    loading = int(np.argmax(knee[:20]))
    assert 2 * loading == pytest.approx(12, abs=2) and knee[loading] == pytest.approx(20, abs=2)
    assert knee[20] == pytest.approx(7.0, abs=1.0)  # ~7° at 40 %
    assert knee[30] == pytest.approx(34.1, abs=2.0)  # the issue quotes 34.1° at 60 %
    peak = int(np.argmax(knee))
    assert 2 * peak == pytest.approx(72, abs=2) and knee[peak] == pytest.approx(60, abs=2)
    assert knee[-1] == pytest.approx(5.0, abs=1.0)
    assert (np.array([normative.sd_deg[j] for j in ("hip", "knee", "ankle")]) > 2.0).all()
    # The thigh is the hip less the pelvis' ~12° forward tilt.
    np.testing.assert_allclose(
        normative.mean_deg["thigh"], normative.mean_deg["hip"] - normative.mean_deg["pelvis_tilt"]
    )
    text = NORMATIVE_FILE.read_text()
    assert "Schwartz" in text and "CC BY-SA 4.0" in text
    assert (NORMATIVE_FILE.parent / "README.md").is_file()


def test_a_reference_file_without_a_column_is_refused_naming_it(tmp_path: Path) -> None:
    lines = NORMATIVE_FILE.read_text().splitlines()
    broken = tmp_path / "n.csv"
    header = next(line for line in lines if not line.startswith("#"))
    broken.write_text("\n".join(line.replace("knee_flexion_sd_deg", "x") for line in lines))
    assert "knee_flexion_sd_deg" in header
    with pytest.raises(ValueError, match="knee_flexion_sd_deg"):
        load_normative(broken)


def test_a_walk_that_walks_the_reference_meets_the_goals_and_todays_does_not(
    human: HumanModel, walk: GaitTrajectory
) -> None:
    normative = load_normative()
    figures = measure_walk(human, walk, normative)
    assert len(figures.steady) == 2 and len(figures.transitions) == 2
    # Today's walker: the measure (knee RMS 16° against the mean, 14° with the
    # push-off), checked as failed; its knee now peaks in mid-swing, as the goal asks.
    checks = {c.name: c for c in goal_checks(figures)}
    assert not checks["knee RMS vs the mean, every steady cycle"].met
    assert 10.0 < figures.steady[0].rms_deg["knee"] < 18.0
    assert checks["knee swing peak at"].met
    # The same cycles with the reference's own curves and landmarks meet every angle goal.
    ideal = []
    for cycle in figures.cycles:
        events = {
            event: {j: (m, m, s) for j, (_, m, s) in joints.items()}
            for event, joints in cycle.at_events.items()
        }
        ideal.append(
            dataclasses.replace(
                cycle,
                curves_deg={j: normative.mean_deg[j].copy() for j in cycle.curves_deg},
                rms_deg={j: 0.0 for j in cycle.rms_deg},
                knee_swing_peak_deg=60.0,
                knee_swing_peak_percent=72.0,
                loading_peak_deg=19.3,
                loading_peak_percent=12.0,
                at_events=events,
                min_toe_clearance_m=0.015,
            )
        )
    perfect = dataclasses.replace(figures, cycles=ideal)
    unmet = [c.name for c in goal_checks(perfect) if not c.met]
    assert unmet == []


def test_pedlab_report_gait_writes_the_report_and_names_each_goal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "gait"
    argv = ["report", "gait", "--steps", "6", "--speeds", "1.3", "--heights", "1.6", "-o", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "knee RMS vs the mean" in printed and "NOT met" in printed
    names = {p.name for p in out.iterdir()}
    assert {"report.html", "metrics.json", "angles.png", "laser_plane.png"} <= names
    metrics = json.loads((out / "metrics.json").read_text())
    assert [w["label"] for w in metrics["walks"]] == ["1.75 m at 1.3 m/s", "1.60 m at 1.3 m/s"]
    comfortable, before = metrics["walks"][0], metrics["before"]
    # Before: the plain ballistic walker, whose knee peaks at toe-off, not in mid-swing.
    assert before["label"] == "plain ballistic walker"
    assert before["knee_swing_peak_percent"] < 64.0 < comfortable["knee_swing_peak_percent"]
    assert comfortable["stance_percent"] == pytest.approx(60.0, abs=1.0)
    assert comfortable["double_support_percent"] == pytest.approx(20.0, abs=1.0)
    # The laser's plane at 0.1 m cuts the foot at heel strike and misses the leg in swing.
    area = np.array(metrics["laser_view"]["area_cm2"], dtype=float)
    assert area[0] > 100.0 and np.nanmin(area) < area[0]
    assert "Schwartz" in (out / "report.html").read_text()
