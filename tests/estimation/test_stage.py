"""Stage rules: eq. 19 as written and in general, idling, landings, learned T_i and d."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest

from biped.gait import AccelerationForm, seed_acceleration_magnitude
from estimation.kalman import LegPhase
from estimation.stage import (
    LandingRule,
    StageEstimator,
    StageParameters,
    side_by_eq19,
    side_by_walking_direction,
)

FOOTPRINT = StageParameters(landing_rule=LandingRule.FOOTPRINT)


def test_eq19_reads_right_and_left_from_the_robot_for_a_pedestrian_facing_it() -> None:
    # Robot at the origin heading +x; pedestrian ahead walking towards it (-x); its right is +y.
    support = np.array([3.0, 0.0])
    assert side_by_eq19(np.array([3.3, 0.1]), support, robot_yaw_rad=0.0) == "right"
    assert side_by_eq19(np.array([2.7, -0.1]), support, robot_yaw_rad=0.0) == "left"
    walking = np.array([-1.0, 0.0])
    assert side_by_walking_direction(np.array([3.3, 0.1]), support, walking) == "right"
    assert side_by_walking_direction(np.array([2.7, -0.1]), support, walking) == "left"
    # The general form also holds for a pedestrian walking away, where eq. 19 flips.
    away = np.array([1.0, 0.0])
    assert side_by_walking_direction(np.array([3.3, 0.1]), support, away) == "left"
    assert side_by_eq19(np.array([3.3, 0.1]), support, robot_yaw_rad=0.0) == "right"


def _walk_states(
    estimator: StageEstimator,
    period: float = 1.2,
    stride: float = 1.2,
    dt: float = 1 / 75,
    seen: list[dict[str, np.ndarray]] | None = None,
) -> list:
    """A synthetic walk: each foot swings for 0.45 s with a sine speed profile, in turn."""
    swing = 0.45
    positions = {"left": np.array([0.0, 0.05]), "right": np.array([-stride / 2, -0.05])}
    states = []
    for k in range(int(4 * period / dt)):
        t = k * dt
        phase = (t % period) / period
        moving, start = ("right", 0.0) if phase < 0.5 else ("left", 0.5)
        local = (phase - start) * period
        velocities = {side: np.zeros(2) for side in positions}
        if local < swing:
            speed = stride / swing * (math.pi / 2) * math.sin(math.pi * local / swing)
            velocities[moving] = np.array([speed, 0.0])
            positions[moving] = positions[moving] + velocities[moving] * dt
        if seen is not None:
            seen.append({side: p.copy() for side, p in positions.items()})
        states.append(
            estimator.update(
                t, dict(positions), velocities, np.array([1.0, 0.0]), observed=dict(positions)
            )
        )
    return states


@pytest.mark.parametrize("rule", list(LandingRule))
def test_landings_are_found_and_the_gait_is_learned(rule: LandingRule) -> None:
    estimator = StageEstimator(StageParameters(v_min_mps=0.6, landing_rule=rule))
    states = _walk_states(estimator)
    landings = [s.landing for s in states if s.landing is not None]
    assert [landing.side for landing in landings[:4]] == ["right", "left", "right", "left"]
    idle, stride, cycle = estimator.learned()
    assert idle == pytest.approx(0.45, abs=0.08)  # speed above 0.6 m/s: most of the swing
    assert stride == pytest.approx(1.2, rel=0.05)
    assert cycle == pytest.approx(1.2, rel=0.02)
    final = states[-1]
    assert final.a_ave_mps2 == pytest.approx(
        seed_acceleration_magnitude(stride, idle, AccelerationForm.SEED)
    )


def test_stages_follow_the_seeds_numbering() -> None:
    """Stage 1/3: the idling foot behind the supporting one; 2/4: past it (right, then left)."""
    seen: list[dict[str, np.ndarray]] = []
    states = _walk_states(StageEstimator(), seen=seen)
    assert {1, 2, 3, 4, 0} <= {s.stage for s in states}
    for state, positions in zip(states, seen, strict=True):
        if state.idling is None:
            continue
        other = "left" if state.idling == "right" else "right"
        behind = positions[state.idling][0] < positions[other][0]
        first = 1 if state.idling == "right" else 3
        assert state.stage == (first if behind else first + 1)
    assert all(s.seed_stage in (1, 2, 3, 4) for s in states)


def test_phase_switches_from_accelerating_to_decelerating_halfway_through_the_swing() -> None:
    estimator = StageEstimator()
    states = _walk_states(estimator)
    state = next(s for s in states if s.idling == "right" and s.liftoff_s is not None)
    t0 = state.liftoff_s
    assert state.phase("right", t0 + 0.1 * state.idle_time_s) is LegPhase.ACCELERATING
    assert state.phase("right", t0 + 0.7 * state.idle_time_s) is LegPhase.DECELERATING
    assert state.phase("right", t0 + 1.5 * state.idle_time_s) is LegPhase.SUPPORTING
    assert state.phase("left", t0) is LegPhase.SUPPORTING


def _paused_swing(
    parameters: StageParameters, *, pause: int = 1, overshoot_m: float = 0.0
) -> list[tuple[int, int]]:
    """A right swing at 1.5 m/s that pauses for ``pause`` scans at 0.3 m/s from scan 22.

    The foot stops at scan 40; with ``overshoot_m``, its measured centre runs on that far for
    three scans and then steps back (the 0.1 m section of a dorsiflexed foot at heel strike).
    Returns (scan the landing is dated to, scan it was reported at) for each landing.
    """
    estimator = StageEstimator(parameters)
    dt = 1 / 75
    positions = {"left": np.array([0.3, 0.05]), "right": np.array([-0.3, -0.05])}
    landings = []
    for k in range(75):
        t = k * dt
        speed = 0.0 if k < 5 or k >= 40 else (0.3 if 22 <= k < 22 + pause else 1.5)
        velocities = {"left": np.zeros(2), "right": np.array([speed, 0.0])}
        positions["right"] = positions["right"] + velocities["right"] * dt
        seen = dict(positions)
        if 40 <= k < 43:
            seen["right"] = positions["right"] + np.array([overshoot_m * (k - 39) / 3, 0.0])
        state = estimator.update(
            t, dict(positions), velocities, np.array([1.0, 0.0]), observed=seen
        )
        if state.landing is not None:
            landings.append((round(state.landing.time_s / dt), k))
    return landings


def test_the_seeds_rule_lands_at_the_first_slow_scan_and_a_longer_rule_waits() -> None:
    # The seed's rule (one scan below v_min) takes the mid-swing dip at scan 22 for the
    # landing; three scans ride it out and land once, at the real stop: scan 39, where the
    # foot's position last changed (the stillness rule dates it there).
    speed = StageParameters(landing_rule=LandingRule.SPEED)
    assert _paused_swing(speed)[0] == (22, 22)
    assert _paused_swing(StageParameters(landing_rule=LandingRule.SPEED, slow_scans=3)) == [
        (39, 41)
    ]


def test_the_footprint_rule_rides_out_pauses_and_dates_the_landing_before_the_overshoot() -> None:
    parameters = FOOTPRINT  # 65 ms within 2 cm
    assert parameters.footprint_s == 0.065
    # A pause of three scans (40 ms) mid-swing is not a footprint: one landing, at the stop
    # (scan 39 is the last step of 2 cm; the dating goes back to the first centre within 2 cm
    # of the footprint: scan 38 or 39), reported a footprint's time (5 scans) later.
    ((dated, reported),) = _paused_swing(parameters, pause=3)
    assert dated in (38, 39)
    assert reported - dated == pytest.approx(parameters.footprint_s * 75, abs=1.5)
    # The measured centre runs 6 cm past the stop, then steps back: the landing is still
    # dated to the stop, not to the end of the overshoot.
    ((dated, reported),) = _paused_swing(parameters, pause=3, overshoot_m=0.06)
    assert dated in (38, 39)
    assert reported > 43
    # The seed's rule takes the same pause for a landing.
    assert _paused_swing(StageParameters(landing_rule=LandingRule.SPEED), pause=3)[0][0] == 22


@pytest.mark.parametrize("rate_hz", [18.75, 75.0, 100.0])
def test_a_standing_leg_with_one_fast_scan_is_noise_not_a_landing(rate_hz: float) -> None:
    # One scan of 0.8 m/s on a standing right leg (behind): a lift-off by the speed, but its
    # measured centre never leaves its footprint. No landing, and the machine lets go of it
    # once the longest swing has passed.
    estimator = StageEstimator(FOOTPRINT)
    dt = 1 / rate_hz
    positions = {"left": np.array([0.3, 0.05]), "right": np.array([-0.3, -0.05])}
    states = []
    for k in range(int(2.0 * rate_hz)):
        velocities = {"left": np.zeros(2), "right": np.array([0.8 if k == 10 else 0.0, 0.0])}
        states.append(
            estimator.update(
                k * dt, dict(positions), velocities, np.array([1.0, 0.0]), observed=positions
            )
        )
    assert states[10].idling == "right"
    assert all(s.landing is None for s in states)
    assert states[-1].idling is None and states[-1].last_landing is None


def _swing_seen_late(unseen_s: float) -> list:
    """The states of a right leg that lifts off at scan 5, unseen for ``unseen_s``.

    Then it is measured standing where it landed.
    """
    estimator = StageEstimator(FOOTPRINT)
    dt = 1 / 75
    positions = {"left": np.array([0.3, 0.05]), "right": np.array([-0.3, -0.05])}
    landed = np.array([0.6, -0.05])
    states = []
    for k in range(120):
        t = k * dt
        velocities = {"left": np.zeros(2), "right": np.array([3.0 if k == 5 else 0.0, 0.0])}
        seen = {"left": positions["left"], "right": None}
        if k < 5:
            seen["right"] = positions["right"]
        elif t >= 5 * dt + unseen_s:
            seen["right"] = landed
        states.append(
            estimator.update(t, dict(positions), velocities, np.array([1.0, 0.0]), observed=seen)
        )
    return states


def test_a_leg_unseen_after_its_lift_off_lands_where_it_is_next_seen() -> None:
    # Unseen for 0.1 s, then standing 0.9 m ahead: it swung unseen. Its footprint is younger
    # than the shortest swing, so it counts as a pause until the longest swing has passed;
    # then it lands once, dated to the first sighting, and its idle time is not learned.
    states = _swing_seen_late(0.1)
    landings = [s.landing for s in states if s.landing is not None]
    assert len(landings) == 1
    assert landings[0].time_s == pytest.approx(5 / 75 + 0.1, abs=1 / 75)
    np.testing.assert_allclose(landings[0].position, [0.6, -0.05])
    assert states.index(next(s for s in states if s.landing is not None)) == 5 + 75 + 1
    assert all(not s.settling for s in states[6 : 5 + 8])  # unseen: not settling


def _right_swing(
    scans: int,
    speed: Callable[[float], float],
    *,
    rate_hz: float = 75.0,
    seen_until: int | None = None,
) -> list:
    """The footprint rule's states for a right foot moving at ``speed(t)`` along +x.

    The left foot stands; both are measured where they are, the right one only before scan
    ``seen_until`` when it is given.
    """
    estimator = StageEstimator(FOOTPRINT)
    dt = 1 / rate_hz
    positions = {"left": np.array([0.3, 0.05]), "right": np.array([-0.3, -0.05])}
    states = []
    for k in range(scans):
        velocities = {"left": np.zeros(2), "right": np.array([speed(k * dt), 0.0])}
        positions["right"] = positions["right"] + velocities["right"] * dt
        seen: dict[str, np.ndarray | None] = dict(positions)
        if seen_until is not None and k >= seen_until:
            seen["right"] = None
        states.append(
            estimator.update(
                k * dt, dict(positions), velocities, np.array([1.0, 0.0]), observed=seen
            )
        )
    return states


def test_settling_needs_a_measurement_at_this_scan() -> None:
    dt = 1 / 75
    states = _right_swing(20, lambda t: 3.0 if 5 * dt <= t < 8.5 * dt else 0.0, seen_until=13)
    settling = [s.settling for s in states]
    assert settling[11] and settling[12]  # three still centres: 8, 9, 10 ... 12
    assert not any(settling[13:])  # no measurement: not settling on old ones


@pytest.mark.parametrize("rate_hz", [18.75, 37.5, 40.0, 75.0])
def test_the_footprint_rule_lands_once_at_every_scan_rate(rate_hz: float) -> None:
    # A right swing at 1.5 m/s from 0.1 s to 0.5 s, then standing: one landing, dated within a
    # scan of the stop and reported a footprint's time (or up to a scan more) after it.
    dt = 1 / rate_hz
    states = _right_swing(
        int(1.2 * rate_hz), lambda t: 1.5 if 0.1 <= t < 0.5 else 0.0, rate_hz=rate_hz
    )
    landings = [(s.landing.time_s, k * dt) for k, s in enumerate(states) if s.landing is not None]
    assert len(landings) == 1
    dated, reported = landings[0]
    assert abs(dated - 0.5) <= 1.5 * dt
    footprint = FOOTPRINT.footprint_s
    assert footprint <= reported - dated <= footprint + 2 * dt


def test_a_settling_leg_stops_its_swing_input_before_its_footprint_is_confirmed() -> None:
    dt = 1 / 75
    states = _right_swing(60, lambda t: 3.0 if 5 * dt <= t < 24.5 * dt else 0.0)
    landed = next(k for k, s in enumerate(states) if s.landing is not None)
    settled = next(k for k, s in enumerate(states) if s.settling)
    # Still from scan 24; three still centres at scan 26; the footprint confirmed at 29.
    assert settled == 26 and landed == 29
    assert all(s.idling == "right" for s in states[settled:landed])
    assert states[settled].phase("right", settled * dt) is LegPhase.SUPPORTING
    assert states[settled - 1].phase("right", (settled - 1) * dt) is not LegPhase.SUPPORTING


def test_without_measurements_the_footprint_rule_falls_back_on_the_longest_swing() -> None:
    estimator = StageEstimator(replace(FOOTPRINT, idle_time_range_s=(0.2, 0.6)))
    dt = 1 / 75
    positions = {"left": np.array([0.3, 0.05]), "right": np.array([-0.3, -0.05])}
    landings = []
    for k in range(75):
        velocities = {"left": np.zeros(2), "right": np.array([1.5 if k >= 5 else 0.0, 0.0])}
        state = estimator.update(k * dt, dict(positions), velocities, np.array([1.0, 0.0]))
        if state.landing is not None:
            landings.append(k)
    # Lift-off at scan 5, overdue 0.6 s (45 scans) later: one landing, at scan 50 or 51.
    assert len(landings) == 1
    assert landings[0] - 5 == pytest.approx(0.6 * 75, abs=1)


@pytest.mark.parametrize("rate_hz", [7.5, 10.0, 37.5, 75.0])
def test_the_change_rule_lands_every_step_at_every_scan_rate(rate_hz: float) -> None:
    # The synthetic walk (swings of 0.45 s, a 1.2 m stride) scanned at 7.5-75 Hz with one
    # setting: every landing in turn, dated where the foot has come within a few millimetres
    # of its stop (its sine speed profile ends slowly: 46 ms before the stop at 75 Hz, up to
    # 170 ms at 7.5 Hz, whose lift-off is found a scan late), and the gait learned from them.
    estimator = StageEstimator(StageParameters(landing_rule=LandingRule.CHANGE))
    dt = 1 / rate_hz
    states = _walk_states(estimator, dt=dt)
    landings = [s.landing for s in states if s.landing is not None]
    assert len(landings) >= 7
    assert [landing.side for landing in landings] == (["right", "left"] * 4)[: len(landings)]
    stops = 0.45 + 0.6 * np.arange(len(landings))  # each swing starts on the half cycle
    early = stops - np.array([landing.time_s for landing in landings])
    assert np.all((early >= 0.0) & (early <= 0.06 + dt)), early
    assert all(landing.confidence is not None and landing.confidence > 0.99 for landing in landings)
    _, stride, cycle = estimator.learned()
    assert stride == pytest.approx(1.2, rel=0.05)
    assert cycle == pytest.approx(1.2, rel=0.05)


def test_a_leg_that_swung_past_the_foot_that_landed_lifts_off_dated_back() -> None:
    # At 10 Hz: the right foot swings and lands at 0.6 m (the seed's rule, at its first slow
    # scan), the left stands at 0. By the next scan the left foot has swung past the landed
    # one (0.9 m, 3 m/s), a lift-off never seen while it was behind. It is the idling leg now,
    # lifted off at the end of the double support that followed the right foot's landing.
    estimator = StageEstimator(StageParameters(v_min_mps=0.6))
    ahead = np.array([1.0, 0.0])
    left, right = np.array([0.0, 0.05]), np.array([-0.6, -0.05])
    still, landing = np.zeros(2), None
    for k in range(1, 7):
        t = 0.1 * k
        right = np.array([-0.6 + 0.2 * min(k, 6), -0.05])
        v_right = np.array([2.0 if k < 6 else 0.0, 0.0])
        state = estimator.update(
            t, {"left": left, "right": right}, {"left": still, "right": v_right}, ahead
        )
        landing = state.landing or landing
    assert landing is not None and landing.side == "right"
    assert state.idling is None
    state = estimator.update(
        0.7,
        {"left": np.array([0.9, 0.05]), "right": right},
        {"left": np.array([3.0, 0.0]), "right": still},
        ahead,
    )
    idle, _, cycle = estimator.learned()
    assert state.idling == "left"
    assert state.liftoff_s == pytest.approx(landing.time_s + 0.5 * cycle - idle)
    assert state.stage == 4  # the left foot past the right one: the seed's Stage 4
