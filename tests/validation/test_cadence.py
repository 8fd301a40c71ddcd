"""The cadence check: steps counted from the scans, against the simulator's heel strikes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.swing import SwingCache
from biped.walk import Walker
from estimation.tracker import MultiPersonTracker
from robot.base import BaseState
from robot.laser import LaserSpec
from robot.survey import scan_walk
from validation.compare.cadence import (
    RULES,
    count_steps,
    foreground_mask,
    real_log_cadence,
    step_crests,
    walking_stretches,
)

REAL_LOG = Path(__file__).parents[1] / "data" / "real-logs" / "positive_4.bag"


def test_count_steps_counts_each_crest_once_through_jitter() -> None:
    # Ten crests 0.55 s apart (a 1.8 steps/s cadence) between 0.1 and 0.8 m, sampled at
    # 75 Hz with 2 cm jitter and a few lost scans: nine steps between them.
    rng = np.random.default_rng(0)
    times = np.arange(0.0, 5.5, 1 / 75)
    extent = 0.45 - 0.35 * np.cos(2 * math.pi * times / 0.55) + rng.normal(0, 0.02, len(times))
    extent[rng.random(len(times)) < 0.1] = np.nan
    np.testing.assert_allclose(step_crests(times, extent), 0.275 + 0.55 * np.arange(10), atol=0.05)
    assert count_steps(times, extent) == 9


def test_count_steps_ignores_a_still_persons_jitter() -> None:
    rng = np.random.default_rng(1)
    times = np.arange(0.0, 5.0, 0.1)
    assert count_steps(times, 0.3 + rng.normal(0, 0.02, len(times))) == 0


def test_walking_stretches_keep_the_walk_and_drop_the_standing() -> None:
    times = np.arange(0.0, 6.0, 0.1)
    x = np.where(times < 3.0, 1.2 * times, 3.6)  # walks 3 s at 1.2 m/s, then stands
    body = np.column_stack([x, np.zeros_like(x)])
    (stretch,) = walking_stretches(times, body)
    assert times[stretch[0]] == pytest.approx(0.0)
    assert times[stretch[1] - 1] == pytest.approx(3.0, abs=0.3)


def test_foreground_is_what_is_rare_at_its_beam_and_in_front_of_it() -> None:
    ranges = np.full((50, 4), 5.0)
    ranges[10:15, 2] = 2.0  # a person passes beam 2
    ranges[:, 3] = np.nan  # beam 3 never returns
    mask = foreground_mask(ranges)
    expected = np.zeros_like(mask)
    expected[10:15, 2] = True
    np.testing.assert_array_equal(mask, expected)


@pytest.mark.parametrize("spec", ["sick-lms200-1deg", "hokuyo-urg-04lx"])
def test_the_steps_counted_from_the_scans_are_the_walks_heel_strikes(
    human: HumanModel, swing_cache: SwingCache, spec: str
) -> None:
    # The simulator knows the heel strikes: the extent crests within 100 ms of each of them
    # (the feet farthest apart; a median 17 ms at 75 Hz, the first crest 72 ms off as the
    # walk starts), so the steps counted crest to crest are the heel strikes'. Ten steps: on
    # a shorter log the standing at its ends is no longer rare at its beams.
    from validation.compare.cadence import cadence_of_log

    walk = Walker(human, GaitParameters.normal(), cache=swing_cache).walk(10)
    spec_rate = LaserSpec.preset(spec).rate_hz
    scans = [
        s.scan
        for s in scan_walk(
            walk, LaserSpec.preset(spec), BaseState(5.0, 0.0, math.pi), np.random.default_rng(0)
        )
    ]
    tracker = MultiPersonTracker()
    estimates = [[e for e in tracker.step(scan) if e.seen] for scan in scans]
    result = cadence_of_log(scans, estimates)
    assert result.persons == 1
    strikes = np.array([e.time_s for e in walk.events_of("heel_strike")])
    first = strikes[np.argmin(np.abs(strikes - (strikes[0] + 0.0)))]
    rows = [e for at_scan in estimates for e in at_scan]
    times = np.array([e.time_s for e in rows])
    body = np.array([e.body_position for e in rows])
    ((start, stop),) = walking_stretches(times, body)
    from validation.compare.cadence import _world_points, foreground_mask, person_extent

    ranges = np.array([s.ranges for s in scans], dtype=float)
    mask = foreground_mask(ranges)
    index = {round(s.stamp_s, 6): k for k, s in enumerate(scans)}
    extents = [
        person_extent(
            _world_points(scans[index[round(e.time_s, 6)]], mask[index[round(e.time_s, 6)]]),
            e.body_position,
            e.body_velocity / np.hypot(*e.body_velocity),
        )
        for e in rows[start:stop]
    ]
    crests = step_crests(times[start:stop], np.array(extents))
    assert len(crests) >= 3
    assert first <= crests[0] + 0.6
    gaps = np.array([np.min(np.abs(strikes - c)) for c in crests])
    assert np.all(gaps <= 0.1), gaps  # the landing score's window
    assert np.median(gaps) <= max(0.02, 0.5 / spec_rate), gaps
    assert result.steps == len(crests) - 1
    assert result.walking_s == pytest.approx(crests[-1] - crests[0])


def test_real_log_cadence_checks_every_rule_on_a_real_log() -> None:
    # positive_4 (tests/data/real-logs): one person walks past a still Hokuyo at 7.5 Hz.
    rows = real_log_cadence([(str(REAL_LOG), None)])
    assert [r.rule for r in rows] == list(RULES)
    for row in rows:
        assert row.log == "positive_4.bag"
        assert row.result.steps > 0
        assert 1.0 <= row.result.steps_per_s <= 2.5
        assert 0 <= row.result.on_crest <= min(row.result.landings, row.result.steps)
