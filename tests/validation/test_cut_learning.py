"""Learning the cut model from simulated scans: ``pedlab learn cut-model``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from biped.gait import GaitEvent
from estimation.cut import CutModel
from validation.compare.cut import leg_phase


def test_a_legs_phase_runs_from_its_own_events() -> None:
    events = [
        GaitEvent(0.0, "left", "heel_strike"),
        GaitEvent(0.6, "left", "toe_off"),
        GaitEvent(1.0, "left", "heel_strike"),
    ]
    assert leg_phase(0.3, events) == (True, pytest.approx(0.5))
    assert leg_phase(0.9, events) == (False, pytest.approx(0.75))
    assert leg_phase(-0.1, events) is None and leg_phase(1.2, events) is None
    twice = [GaitEvent(0.0, "left", "toe_off"), GaitEvent(0.5, "left", "toe_off")]
    assert leg_phase(0.2, twice) is None


def test_learn_writes_a_table_that_matches_the_geometry_and_the_shipped_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from validation.cli import main

    out = tmp_path / "cut"
    command = ["learn", "cut-model", "--walkers", "2", "-o", str(out)]
    assert main([*command, "--laser-heights", "0.1,0.1"]) == 2
    assert "distinct" in capsys.readouterr().err
    assert main([*command, "--laser-heights", "0.1,0.9"]) == 2
    assert "--laser-heights must be in [0.03, 0.5] m, each, got 0.9" in capsys.readouterr().err
    assert not out.exists()
    assert main([*command, "--laser-heights", "0.1,0.2"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["cut_model.json", "cut_model.png"]
    assert "0.1 m: at the heel strike" in capsys.readouterr().out
    model = CutModel.from_json((out / "cut_model.json").read_text())
    assert model.laser_heights_m == (0.1, 0.2) and model.bins == 20
    assert "2 walkers" in model.source
    # The geometry: at 0.1 m the heel strike's plane cuts the forefoot ahead of the ankle, and
    # mid-stance's the upright shank just above it.
    assert model.offset(True, 0.02, 0.1).along_m > 0.06
    assert abs(model.offset(True, 0.35, 0.1).along_m) < 0.02
    # At 0.2 m the plane cuts the shank, which turns forward over the standing foot: its
    # centre goes from behind the ankle to ahead of it through stance.
    early, late = model.offset(True, 0.15, 0.2).along_m, model.offset(True, 0.75, 0.2).along_m
    assert early < 0.0 < late
    # Two walkers against the shipped eight: the same table within the spread.
    shipped = CutModel.load()
    for stance in (True, False):
        for fraction in np.linspace(0.05, 0.95, 10):
            mine, theirs = model.offset(stance, fraction), shipped.offset(stance, fraction)
            assert abs(mine.along_m - theirs.along_m) < 2 * theirs.along_sd_m + 0.01
