"""Two walkers who see each other: the pair run, its measures and the targets between walkers."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from biped.pedestrian import PedestrianDecision
from biped.swing import SwingCache
from validation.compare.pedestrian import pair_targets
from validation.run.pair import CONTACT_M, PairRecord, measure_pair, run_pair
from validation.run.scenario import Scenario, scenario

RATE = 50.0


def _straight(start_b: tuple[float, float, float], velocity_b: tuple[float, float]) -> PairRecord:
    """Walker 0 from the origin along +x at 1 m/s; walker 1 from ``start_b`` at ``velocity_b``."""
    time = np.arange(0.0, 8.0, 1 / RATE)
    a = np.stack([time, np.zeros_like(time)], 1)
    b = np.array(start_b[:2]) + np.outer(time, velocity_b)
    velocity = np.stack([np.tile([1.0, 0.0], (len(time), 1)), np.tile(velocity_b, (len(time), 1))])
    walker = scenario("head-on")
    decision = PedestrianDecision(1.0, True, -1, True, False, "avoid", 0.0, 0.0, 0.0, 0.1)
    return PairRecord(
        time,
        np.stack([a, b]),
        velocity,
        ([decision], []),
        (walker, walker),
        ((0.0, 0.0, 0.0), start_b),
    )


def test_a_pass_is_measured_as_drawn() -> None:
    # Head-on, 0.6 m apart, the other on walker 0's left: it passed on its right.
    row = measure_pair(_straight((8.0, 0.6, math.pi), (-1.0, 0.0)))
    assert row["min_distance_m"] == pytest.approx(0.6, abs=1e-9)
    assert row["mpd_cross_m"] == pytest.approx(0.6, abs=1e-9)
    assert row["mpd_before_m"] == pytest.approx(0.6, abs=1e-9)
    assert row["passed_right"] is True and row["contact"] is False
    assert row["first_passer"] == -1  # head-on: no crossing point
    assert row["crossing_xy"] == pytest.approx([4.0, 0.3], abs=0.02)  # midway, at t = 4 s
    assert row["adapted_0"] is True and row["adapted_1"] is False
    assert row["mpd_onset_m"] == pytest.approx(0.6, abs=1e-9)
    # Crossing at (4, 0): walker 1 from (4, -5) up at 1 m/s comes a second after walker 0.
    row = measure_pair(_straight((4.0, -5.0, math.pi / 2), (0.0, 1.0)))
    assert row["first_passer"] == 0
    assert row["passed_right"] is False  # walker 1 passed behind it, on its right
    expected = min(math.hypot(t - 4.0, t - 5.0) for t in np.arange(0.0, 8.0, 1 / RATE))
    assert row["min_distance_m"] == pytest.approx(expected, abs=1e-9)
    assert row["contact"] is (expected < CONTACT_M)
    assert len(row["path_0"]) == 40  # every 0.2 s over 8 s


def _mpd_walker(p_right: float, height_m: float = 1.75, mass_kg: float = 70.0) -> Scenario:
    """The head-on scenario's subject as an MPD walker preferring its right with ``p_right``."""
    base = scenario("head-on")
    pedestrian = dataclasses.replace(base.pedestrian, model="mpd", p_right=p_right)
    return dataclasses.replace(base, height_m=height_m, mass_kg=mass_kg, pedestrian=pedestrian)


def test_two_mpd_walkers_head_on_pass_each_other_on_opposite_sides_without_contact(
    swing_cache: SwingCache,
) -> None:
    walkers = (_mpd_walker(1.0, 1.75, 70.0), _mpd_walker(1.0, 1.65, 60.0))
    record = run_pair(
        walkers, ((0.0, 0.0, 0.0), (8.0, 0.05, math.pi)), seed=1, cache=swing_cache, duration_s=7.0
    )
    row = measure_pair(record)
    assert row["contact"] is False and row["min_distance_m"] > 0.8
    assert row["adapted_0"] and row["adapted_1"]
    assert row["passed_right"] is True  # both keep to their right
    # Each dodged to its own right: walker 0 (heading +x) to −y, walker 1 (heading −x) to +y.
    assert min(record.xy[0][:, 1]) < -0.2 and max(record.xy[1][:, 1]) > 0.25
    assert row["reversals_0"] == 0 and row["reversals_1"] == 0


def test_two_walkers_who_took_the_same_side_settle_it_by_keeping_right(
    swing_cache: SwingCache,
) -> None:
    # Two walkers alike, dead head-on, setting off together: they decide at the same
    # instants, neither seeing the other's choice. Walker 0 prefers its left (+y), walker 1
    # its right (+y too): both dodge the same way. The one on its left gives it up; the other
    # keeps its side (were both to reverse, they would meet again).
    walkers = (_mpd_walker(0.0), _mpd_walker(1.0))
    record = run_pair(
        walkers, ((0.0, 0.0, 0.0), (8.0, 0.0, math.pi)), seed=1, cache=swing_cache, duration_s=7.0
    )
    row = measure_pair(record)
    assert row["reversals_0"] == 1 and row["reversals_1"] == 0
    assert row["contact"] is False and row["min_distance_m"] > 0.6
    assert row["passed_right"] is True  # both on their right in the end


def test_a_walker_that_sets_off_later_stands_until_then_and_decides_on_its_own_clock(
    swing_cache: SwingCache,
) -> None:
    base = _mpd_walker(0.5)
    starts = ((0.0, 0.0, 0.0), (8.0, 0.3, math.pi))
    record = run_pair(
        (base, base), starts, cache=swing_cache, duration_s=2.0, start_delays_s=(0.0, 0.6)
    )
    assert record.start_delays_s == (0.0, 0.6)
    standing = record.time_s < 0.6
    assert np.ptp(record.xy[1][standing], axis=0).max() < 1e-9  # it stands where it starts
    assert np.all(record.velocity[1][standing] == 0.0)
    assert np.ptp(record.xy[1][~standing], axis=0).max() > 0.3  # then it walks
    # Its decisions are on its own clock: the two walk alike, and its first step lands when
    # the other's did, counted from when each set off.
    first, delayed = record.decisions[0][0], record.decisions[1][0]
    assert delayed.time_s == pytest.approx(first.time_s, abs=0.02)
    with pytest.raises(ValueError, match=r"start_delays_s.*\[0, 5\]"):
        run_pair((base, base), starts, cache=swing_cache, start_delays_s=(0.0, -0.1))


def _row(model: str, name: str, **values: object) -> dict[str, object]:
    row: dict[str, object] = {
        "model": model,
        "scenario": name,
        "mpd_onset_m": 0.7,
        "mpd_before_m": 1.0,
        "mpd_cross_m": 1.05,
        "min_distance_m": 1.0,
        "contact": False,
        "passed_right": True,
        "first_passer": -1,
        "reversals_0": 0,
        "reversals_1": 0,
        "mpd_share_0": math.nan,
        "mpd_share_1": math.nan,
    }
    row.update(values)
    return row


def test_the_targets_between_walkers_read_their_rows() -> None:
    rows = [_row("mpd", "walkers-head-on") for _ in range(9)]
    rows.append(_row("mpd", "walkers-head-on", reversals_1=1, passed_right=False))
    rows += [
        _row("mpd", "walkers-crossing", first_passer=0, mpd_share_0=0.3, mpd_share_1=0.7),
        _row("mpd", "walkers-crossing", first_passer=1, mpd_share_0=0.6, mpd_share_1=0.4),
        _row("mpd", "walkers-crossing", first_passer=1, mpd_share_0=0.2, mpd_share_1=0.8),
    ]
    targets = {t.name: t for t in pair_targets(rows)["mpd"]}
    assert targets["V1"].met  # plateau in 10/10, onset at 0.7 m
    assert targets["V2"].met and "1/10" in targets["V2"].value
    assert targets["V3"].met is None and "9/10" in targets["V3"].value
    assert targets["V6"].met and "0/13" in targets["V6"].value
    # The second to pass: 0.7, 0.6, 0.2 — median 0.6, more than half in 2 of 3.
    assert targets["roles"].met and "median 0.60" in targets["roles"].value
    rows.append(_row("mpd", "walkers-head-on", contact=True))
    assert not {t.name: t for t in pair_targets(rows)["mpd"]}["V6"].met
