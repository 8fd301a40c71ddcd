"""The decision models against V1-V8: the targets' logic, the measures of a run, the report."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from biped.swing import SwingCache
from validation.compare.pedestrian import (
    MPD_GRID_S,
    PEDESTRIAN_SCENARIOS,
    Standing,
    measure_run,
    pedestrian_targets,
    sample_runs,
)
from validation.run.simulation import run_encounter


def _row(scenario: str, **values: object) -> dict[str, object]:
    row: dict[str, object] = {
        "model": "m",
        "scenario": scenario,
        "run": 0,
        "collision": False,
        "min_separation_m": 0.5,
        "mpd_plateau_gap_m": 0.02,
        "mpd_onset_m": 0.4,
        "adapted": scenario != "clear",
        "onset_s": 1.2,
        "cue_s": 1.0,
        "reaction_s": 1.3,
        "max_trim_m": 0.03,
        "path_deviation_m": 0.6,
        "speed_drop": 0.05,
        "passed_right": True,
        "reversals": 0,
        "hesitations": 0,
        "gave_way": scenario == "crossing",
    }
    row.update(values)
    return row


def _rows(**changes: dict[str, object]) -> list[dict[str, object]]:
    rows = []
    for name in PEDESTRIAN_SCENARIOS:
        for k in range(10):
            row = _row(name, run=k)
            row.update(changes.get(name, {}) if k == 0 else {})
            rows.append(row)
    return rows


def test_a_model_that_behaves_as_people_meets_the_counted_targets_but_v8() -> None:
    targets = pedestrian_targets(_rows(), latency_s=0.15)["m"]
    met = {t.name: t.met for t in targets}
    assert met == {
        "V1": True, "V2": True, "V3": None, "V4": True, "V5": True, "V6": True, "V7": True,
        "V8": False,  # no hesitation at all: not more when undetermined
    }  # fmt: skip
    hesitant = _rows(**{"head-on": {"hesitations": 1}})
    assert {t.name: t.met for t in pedestrian_targets(hesitant, 0.15)["m"]}["V8"] is True


@pytest.mark.parametrize(
    ("scenario", "change", "target"),
    [
        ("clear", {"adapted": True}, "V1"),  # 2 of 10 conflict-free runs adapted: > 10 %
        ("head-on", {"reversals": 2}, "V2"),
        ("head-on", {"speed_drop": 0.5}, "V4"),
        ("offset", {"reaction_s": 1.05}, "V5"),  # 0.05 s after the cue, τ = 0.15 s
        ("standing", {"max_trim_m": 0.08}, "V5"),
        ("crossing", {"collision": True}, "V6"),
        ("standing", {"collision": True}, "V7"),
    ],
)
def test_each_target_fails_for_its_own_reason(
    scenario: str, change: dict[str, object], target: str
) -> None:
    rows = _rows(**{scenario: change})
    if target == "V1":  # one more conflict-free run adapted
        rows[[r["scenario"] for r in rows].index("clear") + 1]["adapted"] = True
    if target == "V2":  # two more: 3 of 20 passes
        for k in (1, 2):
            rows[[r["scenario"] for r in rows].index("head-on") + k]["reversals"] = 1
    if target == "V4":  # the median: half the head-on runs slow down
        for r in [r for r in rows if r["scenario"] == "head-on"][:6]:
            r["speed_drop"] = 0.5
    met = {t.name: t.met for t in pedestrian_targets(rows, latency_s=0.15)["m"]}
    assert met[target] is False
    assert all(v is not False for k, v in met.items() if k not in (target, "V8"))


def test_the_runs_are_the_same_walkers_for_every_model() -> None:
    jobs = sample_runs(3, 0, ["seed", "mpd"], 0.15)
    assert len(jobs) == 3 * 2 * len(PEDESTRIAN_SCENARIOS)
    by_key: dict[tuple[str, int], list[dict[str, object]]] = {}
    for model, name, k, values, run_seed in jobs:
        pedestrian = values["pedestrian"]
        assert isinstance(pedestrian, dict)
        assert pedestrian["model"] == model and pedestrian["latency_s"] == 0.15
        by_key.setdefault((name, k), []).append({**values, "pedestrian": None, "seed": run_seed})
    for runs in by_key.values():
        assert runs[0] == runs[1]
    offsets = [v["lateral_offset_m"] for m, n, _, v, _ in jobs if n == "head-on" and m == "seed"]
    assert all(abs(float(o)) <= 0.1 for o in offsets)  # type: ignore[arg-type]
    assert jobs == sample_runs(3, 0, ["seed", "mpd"], 0.15)


def test_a_walker_passing_a_standing_robot_is_measured(swing_cache: SwingCache) -> None:
    base = PEDESTRIAN_SCENARIOS["standing"].base
    chosen = dataclasses.replace(base, pedestrian=dataclasses.replace(base.pedestrian, model="mpd"))
    record = run_encounter(chosen, Standing(), seed=3, cache=swing_cache, estimator="oracle")
    assert np.allclose(record.robot[:, :2], 0.0)  # it stood
    row = measure_run(record)
    assert row["adapted"] and not row["collision"]
    # The robot stands on the walker's line: the walker passed it about the MPD threshold
    # apart (1.1 m centre to centre), and its path bent by about that much.
    assert 0.9 <= float(row["crossing_distance_m"]) <= 1.4  # type: ignore[arg-type]
    assert 0.8 <= float(row["path_deviation_m"]) <= 1.5  # type: ignore[arg-type]
    assert 0.3 <= float(row["min_separation_m"]) <= 1.2  # type: ignore[arg-type]
    curve = row["mpd_curve"]
    assert isinstance(curve, list) and len(curve) == len(MPD_GRID_S)
    at_crossing = curve[MPD_GRID_S.index(0.0)]
    assert at_crossing == pytest.approx(float(row["mpd_cross_m"]), abs=1e-9)  # type: ignore[arg-type]
    assert math.isfinite(float(row["cue_s"])) and float(row["reaction_s"]) >= float(row["cue_s"])  # type: ignore[arg-type]


def test_pedlab_report_pedestrian_writes_the_table_and_refuses_unknown_models(
    tmp_path: Path,
) -> None:
    script = str(Path(sys.executable).with_name("pedlab"))
    bad = subprocess.run(
        [script, "report", "pedestrian", "--models", "mpd,rvo2", "-o", str(tmp_path / "bad")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and "rvo2" in bad.stderr and not (tmp_path / "bad").exists()
    out = tmp_path / "p"
    done = subprocess.run(
        [script, "report", "pedestrian", "--models", "social-force", "--trials", "1",
         "--workers", "1", "-o", str(out)],
        capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    written = {p.name for p in out.iterdir()}
    assert {"runs.parquet", "targets.json", "table.md", "mpd.png", "paths.png", "report.html"} <= (
        written
    )
    assert {"pairs.parquet", "pairs.png"} <= written  # the walker–walker runs
    document = json.loads((out / "targets.json").read_text())
    targets = document["targets"]["social-force"]
    assert [t["name"] for t in targets] == [f"V{k}" for k in range(1, 9)]
    between = document["between_walkers"]["social-force"]
    assert [t["name"] for t in between] == ["V1", "V2", "V3", "V6", "roles"]
    table = (out / "table.md").read_text()
    assert "| V1 " in table and "Between walkers (not counted)" in table
    assert "Between walkers" in (out / "report.html").read_text()
