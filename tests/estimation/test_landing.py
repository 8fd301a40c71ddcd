"""The landing detectors on their own: what ends a swing, when and where."""

from __future__ import annotations

import numpy as np
import pytest

from estimation.landing import (
    ChangeLandingDetector,
    FootprintLandingDetector,
    LandingRule,
    SpeedLandingDetector,
    Swing,
    landing_detector,
)
from estimation.stage import StageParameters

RATE_HZ = 75.0
FORWARD = np.array([1.0, 0.0])


@pytest.mark.parametrize(
    ("rule", "kind"),
    [
        (LandingRule.SPEED, SpeedLandingDetector),
        (LandingRule.FOOTPRINT, FootprintLandingDetector),
        (LandingRule.CHANGE, ChangeLandingDetector),
    ],
)
def test_the_rule_chooses_the_detector(rule: LandingRule, kind: type) -> None:
    assert isinstance(landing_detector(StageParameters(landing_rule=rule)), kind)


def test_the_seed_rule_calls_a_slow_swing_shorter_than_the_shortest_noise() -> None:
    detector = SpeedLandingDetector(StageParameters())
    swing = Swing("left", 0.0)
    positions = {"left": np.zeros(2), "right": np.array([0.3, 0.0])}
    t = 0.1  # 0.1 s after the lift-off, shorter than the shortest swing (0.2 s)
    detector.observe(t, positions, dict.fromkeys(("left", "right"), True), None)
    decision = detector.decide(swing, t, positions, {"left": 0.1, "right": 0.0}, 0.6, FORWARD)
    assert decision is not None and decision.noise and decision.landing is None


def test_the_seed_rule_lands_a_leg_when_its_speed_falls_below_v_min() -> None:
    detector = SpeedLandingDetector(StageParameters())
    swing = Swing("left", 0.0)
    measured = dict.fromkeys(("left", "right"), True)
    for k, speed in enumerate([2.0] * 30 + [0.3]):
        t = (k + 1) / RATE_HZ
        positions = {"left": np.array([min(t, 0.4) * 2.0, 0.1]), "right": np.array([0.5, -0.1])}
        detector.observe(t, positions, measured, None)
        decision = detector.decide(swing, t, positions, {"left": speed, "right": 0.0}, 0.6, FORWARD)
    assert decision is not None and decision.landing is not None
    assert decision.landing.time_s == pytest.approx(31 / RATE_HZ)
    assert decision.idle_time_s == pytest.approx(31 / RATE_HZ)


def test_the_footprint_rule_dates_the_landing_back_to_the_heel_strike() -> None:
    # A swing forward at 2 m/s that stops dead at x = 0.6 at t = 0.3 s; its measured centres
    # then stay put. The footprint is confirmed 65 ms later and dated back to 0.3 s.
    detector = FootprintLandingDetector(StageParameters(landing_rule=LandingRule.FOOTPRINT))
    swing = Swing("left", 0.0)
    measured = dict.fromkeys(("left", "right"), True)
    decision = None
    for k in range(1, 40):
        t = k / RATE_HZ
        x = min(2.0 * t, 0.6)
        positions = {"left": np.array([x, 0.1]), "right": np.array([0.0, -0.1])}
        observed: dict[str, np.ndarray | None] = {"left": positions["left"], "right": None}
        detector.observe(t, positions, measured, observed)
        decision = detector.decide(swing, t, positions, {"left": 2.0, "right": 0.0}, 0.6, FORWARD)
        if decision is not None:
            break
    assert decision is not None and decision.landing is not None
    assert decision.landing.time_s == pytest.approx(0.3, abs=1.5 / RATE_HZ)
    assert t - decision.landing.time_s == pytest.approx(0.065, abs=1.5 / RATE_HZ)
    np.testing.assert_allclose(decision.landing.position, [0.6, 0.1], atol=0.01)


SIDES = ("left", "right")
CHANGE = StageParameters(landing_rule=LandingRule.CHANGE)


def _swing_then_stand(
    rate_hz: float,
    *,
    landing_s: float = 0.4,
    speed_mps: float = 1.5,
    stall: tuple[float, float] | None = None,
    noise_m: float = 0.005,
    until_s: float = 0.9,
    seed: int = 0,
    stride_m: float | None = None,
) -> tuple[ChangeLandingDetector, list[tuple[float, object]]]:
    """A left foot's swing and landing, scanned at ``rate_hz``; the detector's decisions.

    The foot swings from x = 0 (lift-off at 0) at constant speed for ``landing_s``, then
    stands; the right foot stands at the stride's middle. ``stall`` (start, end) stops the
    measured centre for a while mid-swing (the cut passing from foot to shank), which delays
    the landing as long. The centres are measured with Gaussian noise, from one scan before
    the lift-off.
    """
    rng = np.random.default_rng(seed)
    detector = ChangeLandingDetector(CHANGE)
    stride = speed_mps * landing_s if stride_m is None else stride_m
    swing = Swing("left", 0.0, idle_time_s=landing_s, stride_m=stride, step_m=stride / 2)
    decisions = []
    for k in range(-1, int(until_s * rate_hz) + 1):
        t = k / rate_hz
        paused = 0.0 if stall is None else min(max(t - stall[0], 0.0), stall[1] - stall[0])
        moving = min(max(t - paused, 0.0), landing_s)
        x = speed_mps * moving
        positions = {"left": np.array([x, 0.1]), "right": np.array([stride / 2, -0.1])}
        seen = positions["left"] + rng.normal(0.0, noise_m, 2)
        detector.observe(t, positions, dict.fromkeys(SIDES, True), {"left": seen, "right": None})
        if t <= 0.0:
            continue
        decision = detector.decide(
            swing, t, positions, {"left": speed_mps, "right": 0.0}, 0.6, FORWARD
        )
        if decision is not None:
            decisions.append((t, decision))
            break
    return detector, decisions


@pytest.mark.parametrize("rate_hz", [7.5, 10.0, 20.0, 37.5, 75.0])
def test_the_change_rule_lands_a_stopping_leg_at_any_rate_within_a_scan(rate_hz: float) -> None:
    # The same walk scanned at every rate: one landing, dated within one scan interval of the
    # heel strike (0.4 s), where the foot stands, reported once the standing centres span
    # change_span_s (two scans at least): at 75 Hz within 70 ms.
    _, decisions = _swing_then_stand(rate_hz)
    assert len(decisions) == 1
    reported, decision = decisions[0]
    landing = decision.landing
    assert landing is not None and landing.side == "left"
    assert landing.time_s == pytest.approx(0.4, abs=1.0 / rate_hz)
    np.testing.assert_allclose(landing.position, [0.6, 0.1], atol=0.01)
    assert landing.confidence is not None and 0.99 < landing.confidence <= 1.0
    assert decision.idle_time_s == pytest.approx(landing.time_s)
    delay = reported - 0.4
    assert delay <= max(CHANGE.change_span_s, 1.0 / rate_hz) + 3.0 / rate_hz
    if rate_hz == 75.0:
        assert delay <= 0.07


def test_the_change_rule_waits_out_a_stall_behind_the_step() -> None:
    # The measured centre stands still for 80 ms at 0.6 of the stride (a fifth of a step
    # ahead of the supporting foot, less than change_ahead): no landing until the real one,
    # 80 ms later than without the stall.
    _, decisions = _swing_then_stand(75.0, stall=(0.24, 0.32))
    assert len(decisions) == 1
    landing = decisions[0][1].landing
    assert landing is not None and landing.time_s == pytest.approx(0.48, abs=1.0 / 75.0)


def test_the_change_rule_lands_a_stall_ahead_of_the_step_that_outlasts_the_span() -> None:
    # A stall late in the swing (from 0.7 of a step ahead of the supporting foot) for 70 ms:
    # the centres cannot tell it from a landing, and the rule lands the leg there (the price
    # of its speed, counted on the accuracy report); the change_ahead gate, not the span,
    # is what keeps the stalls of the section's centroid from landing a leg.
    _, decisions = _swing_then_stand(75.0, stall=(0.35, 0.42))
    landing = decisions[0][1].landing
    assert landing is not None and landing.time_s == pytest.approx(0.35, abs=1.5 / 75.0)


def test_the_change_rule_calls_a_leg_that_never_left_its_footprint_noise() -> None:
    # Lift-off declared on a standing leg: once the shortest swing (0.2 s) has passed, noise.
    _, decisions = _swing_then_stand(75.0, speed_mps=0.0, until_s=1.2, stride_m=0.6)
    assert len(decisions) == 1
    t, decision = decisions[0]
    assert decision.noise and decision.landing is None
    assert t == pytest.approx(CHANGE.idle_time_range_s[0], abs=1.5 / 75.0)


def test_the_change_rule_does_not_land_a_swing_still_moving() -> None:
    # A foot that swings on at 1.5 m/s for 0.8 s: nothing stands still, no landing before the
    # longest swing, at any noise drawn.
    for seed in range(5):
        _, decisions = _swing_then_stand(75.0, landing_s=0.95, until_s=0.9, seed=seed)
        assert decisions == []


def test_the_change_rule_learns_the_swing_speed_from_its_centres() -> None:
    # Hidden for its whole swing (no centre between the lift-off and the landing) the landing
    # is dated by the walker's mean swing speed d / T_i from the footprint it left: within
    # 1.5 scans at 10 Hz.
    detector = ChangeLandingDetector(CHANGE)
    swing = Swing("left", 0.0, idle_time_s=0.4, stride_m=0.6, step_m=0.3)
    decision = None
    for k in range(-1, 12):
        t = k / 10.0
        x = 1.5 * min(max(t, 0.0), 0.4)
        positions = {"left": np.array([x, 0.1]), "right": np.array([0.3, -0.1])}
        seen = positions["left"] if t <= 0.0 or t >= 0.4 else None
        detector.observe(t, positions, dict.fromkeys(SIDES, True), {"left": seen, "right": None})
        if t > 0.0:
            decision = detector.decide(swing, t, positions, {"left": 1.5, "right": 0}, 0.6, FORWARD)
            if decision is not None:
                break
    assert decision is not None and decision.landing is not None
    assert decision.landing.time_s == pytest.approx(0.4, abs=0.15)


@pytest.mark.parametrize(
    ("field", "value"),
    [("change_sigma_m", 0.0), ("change_threshold", -1.0), ("change_span_s", 0.6)],
)
def test_the_change_rule_refuses_parameters_out_of_range(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        StageParameters(**{field: value})
