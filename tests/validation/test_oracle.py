"""The oracle estimator: true legs, stages and landings, from past gait events only."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from biped.gait import GaitEvent, Stage
from biped.section import LegSection
from biped.swing import SwingCache
from validation.compare.metrics import landing_score
from validation.run.oracle import OracleEstimator, WalkerTruth
from validation.run.scenario import scenario
from validation.run.simulation import load_record, run_encounter

EVENTS = (
    GaitEvent(0.10, "right", "toe_off"),
    GaitEvent(0.30, "right", "mid_swing"),
    GaitEvent(0.50, "right", "heel_strike"),
    GaitEvent(0.62, "left", "toe_off"),
    GaitEvent(0.82, "left", "mid_swing"),
    GaitEvent(1.02, "left", "heel_strike"),
)


def _section(side: str, x: float) -> LegSection:
    square = np.array([[x - 0.04, -0.04], [x + 0.04, -0.04], [x + 0.04, 0.04], [x - 0.04, 0.04]])
    segments = np.stack([square, np.roll(square, -1, axis=0)], axis=1)
    return LegSection(side, 0.1, segments, 0.0064, np.array([x, 0.0]))


def _run(delay_s: float, dt: float = 0.04) -> list:  # type: ignore[type-arg]
    oracle = OracleEstimator(delay_s)
    out = []
    for k in range(int(1.3 / dt) + 1):
        t = k * dt
        sections = {"left": _section("left", 0.3), "right": _section("right", min(t, 0.5))}
        (estimate,) = oracle.step(t, [WalkerTruth(7, sections, EVENTS)])
        out.append(estimate)
    return out


@pytest.mark.parametrize("delay_s", [0.0, 0.05])
def test_the_oracle_reports_each_landing_once_after_its_heel_strike_and_its_delay(
    delay_s: float,
) -> None:
    estimates = _run(delay_s)
    landings = [(e.time_s, e.stage.landing) for e in estimates if e.stage.landing is not None]
    assert [(round(x.time_s, 6), x.side) for _, x in landings] == [(0.5, "right"), (1.02, "left")]
    for reported, landing in landings:
        assert landing.time_s + delay_s <= reported + 1e-9 < landing.time_s + delay_s + 0.04
        assert landing.confidence == 1.0
    assert all(e.person_id == 7 and not e.legs["left"].hidden for e in estimates)


def test_the_oracle_stages_follow_the_events_it_knows() -> None:
    estimates = _run(0.0)
    by_time = {round(e.time_s, 2): e.stage for e in estimates}
    assert by_time[0.0].stage == Stage.DOUBLE_SUPPORT
    assert by_time[0.2].stage == Stage.RIGHT_SWING_ACCELERATING and by_time[0.2].idling == "right"
    assert by_time[0.4].stage == Stage.RIGHT_SWING_DECELERATING
    assert by_time[0.56].stage == Stage.DOUBLE_SUPPORT
    assert by_time[0.72].stage == Stage.LEFT_SWING_ACCELERATING
    assert by_time[0.72].liftoff_s == pytest.approx(0.62)
    # T_i learned from the first swing (heel strike minus toe-off), d from the prior until a
    # foot has landed twice.
    assert by_time[0.72].idle_time_s == pytest.approx(0.4)
    assert by_time[0.72].next_landing_s == pytest.approx(1.02)
    # The right leg's velocity by differences between scans: 1 m/s while it moves.
    moving = next(e for e in estimates if round(e.time_s, 2) == 0.2)
    np.testing.assert_allclose(moving.legs["right"].velocity, [1.0, 0.0], atol=1e-9)


def test_the_oracle_refuses_a_delay_out_of_range() -> None:
    with pytest.raises(ValueError, match="delay_s must be in"):
        OracleEstimator(1.5)


def test_an_encounter_with_the_oracle_lands_every_heel_strike(
    swing_cache: SwingCache, tmp_path: Path
) -> None:
    chosen = scenario("head-on", timeout_s=4.0)
    record = run_encounter(chosen, "guidance", seed=1, cache=swing_cache, estimator="oracle")
    assert record.estimator == "oracle"
    strikes = [(e.time_s, e.side) for e in record.events if e.kind == "heel_strike"]
    strikes = [s for s in strikes if s[0] <= record.time_s[-1] - 0.02]
    landings = [(t, side) for t, side, _ in record.estimated_landings]
    score = landing_score(landings, strikes, window_s=1e-6)
    assert score.precision == 1.0 and score.recall == 1.0
    dt = chosen.laser_spec().scan_time_s
    assert all(0.0 <= reported - t < dt + 1e-9 for t, _, reported in record.estimated_landings)
    record.save(tmp_path / "run")
    assert load_record(tmp_path / "run").estimator == "oracle"
    with pytest.raises(ValueError, match="estimator must be one of tracker, oracle"):
        run_encounter(chosen, "guidance", estimator="truth")
