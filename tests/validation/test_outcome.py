"""Outcomes: exact binomial intervals, the Fig. 5 taxonomy, the figures of a run."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.stats import binomtest

from biped.pedestrian import PedestrianDecision
from biped.swing import SwingCache
from validation.run.outcome import (
    INTIMATE_M,
    OUTCOMES,
    clopper_pearson,
    encounter_outcome,
    passing_side,
    same_way_dodge,
)
from validation.run.scenario import scenario
from validation.run.simulation import EncounterRecord, empty_run_time_s, run_encounter


@pytest.mark.parametrize(("k", "n"), [(0, 300), (1, 300), (7, 50), (50, 50), (3, 10)])
def test_clopper_pearson_matches_scipys_exact_interval(k: int, n: int) -> None:
    reference = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    low, high = clopper_pearson(k, n)
    assert low == pytest.approx(reference.low, abs=1e-12)
    assert high == pytest.approx(reference.high, abs=1e-12)


def test_zero_events_in_300_runs_bound_the_rate_near_one_percent() -> None:
    low, high = clopper_pearson(0, 300)
    assert low == 0.0
    assert high == pytest.approx(1 - 0.025 ** (1 / 300))  # the closed form at k = 0
    assert 0.012 < high < 0.0125


@pytest.mark.parametrize(("k", "n"), [(-1, 10), (11, 10), (0, 0)])
def test_impossible_counts_are_refused(k: int, n: int) -> None:
    with pytest.raises(ValueError, match="events <= trials"):
        clopper_pearson(k, n)


def test_a_runs_figures_agree_with_its_record(encounter: EncounterRecord) -> None:
    outcome = encounter_outcome(encounter)
    assert outcome.outcome in OUTCOMES
    assert outcome.collision == (encounter.end == "collision")
    assert outcome.min_separation_m == pytest.approx(float(np.min(encounter.separation_m)))
    dt = float(np.median(np.diff(encounter.time_s)))
    close = np.count_nonzero(encounter.separation_m < INTIMATE_M)
    assert outcome.intimate_s == pytest.approx(close * dt)
    if encounter.end == "goal":
        assert outcome.time_to_goal_s == pytest.approx(encounter.time_s[-1])
        assert outcome.path_length_ratio >= 1.0 - 1e-3
        # The walker's cost to the robot: over the same controller's run with no one about.
        empty = empty_run_time_s(encounter.scenario, encounter.controller)
        assert outcome.robot_delay_s == pytest.approx(outcome.time_to_goal_s - empty)
        assert outcome.robot_delay_s >= 0.0
    assert outcome.blocking == (outcome.outcome in ("b-3", "b-4"))
    assert outcome.passed == (encounter.end == "goal" and not outcome.blocking)
    assert outcome.success == (outcome.passed and outcome.min_body_separation_m >= INTIMATE_M)
    assert outcome.success_cut == (outcome.passed and outcome.min_separation_m >= INTIMATE_M)
    assert outcome.near_miss == (not outcome.collision and outcome.min_separation_m < 0.2)
    assert outcome.dances == sum(d.changed for d in encounter.decisions) - 1
    # The walker's side: an MPD is never more than the distance now (t* = 0 is a candidate).
    from validation.run.outcome import walker_motion

    motion = walker_motion(encounter)
    distance = np.hypot(*(encounter.robot[:, :2] - motion.body).T)
    assert np.all(motion.mpd_m <= distance + 1e-9)
    assert outcome.mpd_cross_m == pytest.approx(float(motion.mpd_m[motion.crossing]))
    assert 0.0 <= outcome.walker_deviation_m <= 1.5 and outcome.walker_delay_s >= 0.0


def _with_decisions(record: EncounterRecord, *sides: tuple[int, bool]) -> EncounterRecord:
    decisions = [
        PedestrianDecision(1.0 + i, True, side, True, blocked, "prefer", 0.0, 0.0, 0.0)
        for i, (side, blocked) in enumerate(sides)
    ]
    return dataclasses.replace(record, decisions=decisions, end="goal")


def test_blocking_is_b3_when_the_walker_first_took_its_right(encounter: EncounterRecord) -> None:
    assert encounter_outcome(_with_decisions(encounter, (-1, False), (1, True))).outcome == "b-3"
    assert encounter_outcome(_with_decisions(encounter, (1, False), (-1, True))).outcome == "b-4"
    passed = encounter_outcome(_with_decisions(encounter, (-1, False)))
    assert passed.outcome in ("b-1", "b-2") and passed.passed
    assert passed.success == (passed.min_body_separation_m >= INTIMATE_M)


def test_the_passing_side_is_where_the_robot_was_as_the_walker_went_by(
    swing_cache: SwingCache,
) -> None:
    # A run in which the walker goes by (seed 0 of the same encounter ends in a collision).
    encounter = run_encounter(scenario("head-on"), "guidance", seed=1, cache=swing_cache)
    assert encounter.end == "goal"
    side = passing_side(encounter)
    body = np.nanmean(encounter.section_centroid, axis=1)
    # The walker faces -x: the robot on its left is at smaller y at the passing instant.
    along = body[:, 0] - encounter.robot[:, 0]
    k = int(np.nonzero(np.isfinite(along) & (along < 0))[0][0])
    expected = 1 if encounter.robot[k, 1] < body[k, 1] else -1
    if math.isfinite(body[k, 1]):
        assert side == expected


def _sliding(record: EncounterRecord, robot_mps: float, walker_mps: float) -> EncounterRecord:
    """The run with robot and walker sliding across the path at set speeds, 1 m apart."""
    time = record.time_s
    robot = record.robot.copy()
    robot[:, 1] = robot_mps * time
    centroids = record.section_centroid.copy()
    centroids[..., 1] = walker_mps * time[:, None]
    return dataclasses.replace(
        record, robot=robot, section_centroid=centroids, separation_m=np.ones(len(time))
    )


def test_same_way_dodging_is_read_from_the_motion(encounter: EncounterRecord) -> None:
    assert same_way_dodge(_sliding(encounter, 0.3, 0.4))
    assert same_way_dodge(_sliding(encounter, -0.3, -0.4))
    assert not same_way_dodge(_sliding(encounter, 0.3, -0.4))  # opposite ways: they pass
    assert not same_way_dodge(_sliding(encounter, 0.05, 0.4))  # the robot hardly moves
    far = dataclasses.replace(
        _sliding(encounter, 0.3, 0.4), separation_m=np.full(len(encounter.time_s), 3.0)
    )
    assert not same_way_dodge(far)


def _head_on(n: int = 60) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A walker at +x 1.3 m/s and a robot 6 m ahead at -x 0.5 m/s, sampled every 0.05 s."""
    t = np.arange(n) * 0.05
    walker = np.stack([1.3 * np.ones(n), np.zeros(n)], axis=1)
    robot = np.stack([-0.5 * np.ones(n), np.zeros(n)], axis=1)
    return t, walker, robot, np.array([6.0, 0.0])


def _positions(t: np.ndarray, velocity: np.ndarray, start: np.ndarray) -> np.ndarray:
    steps = np.vstack([np.zeros(2), np.cumsum(velocity[:-1] * np.diff(t)[:, None], axis=0)])
    return start + steps


@pytest.mark.parametrize("who", ["walker", "robot", "both"])
def test_the_mpd_change_is_split_between_the_agents_who_made_it(who: str) -> None:
    from common.motion import minimal_predicted_distance
    from validation.run.outcome import mpd_shares

    t, walker, robot, start = _head_on()
    dodge = np.clip((t - 0.5) / 1.0, 0.0, 1.0) * 0.4  # a lateral speed reached over 1 s
    if who in ("walker", "both"):
        walker[:, 1] = -dodge
    if who in ("robot", "both"):
        robot[:, 1] = dodge
    relative = _positions(t, robot, start) - _positions(t, walker, np.zeros(2))
    own, other = mpd_shares(relative, walker, robot)
    mpd, _ = minimal_predicted_distance(relative, robot - walker)
    # The parts add up to the change (at constant velocity the positions keep the MPD).
    assert own + other == pytest.approx(float(mpd[-1] - mpd[0]), abs=1e-9)
    assert own + other > 0.5
    share = own / (own + other)
    expected = {"walker": 1.0, "robot": 0.0, "both": 0.5}[who]
    assert share == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize(("controller", "scene"), [("guidance", "empty"), ("none", "office")])
def test_an_empty_run_takes_the_cruises_time_to_the_goal(controller: str, scene: str) -> None:
    from control import CruiseParameters

    chosen = scenario("head-on", scene=scene)
    cruise = CruiseParameters()
    # Up to the cruise speed at the acceleration limit, then on at it to the goal's tolerance.
    v, a = cruise.speed_mps, cruise.limits.max_acceleration_mps2
    distance = float(np.hypot(*chosen.goal_xy)) - cruise.goal_tolerance_m
    ideal = v / a + (distance - v * v / (2 * a)) / v
    took = empty_run_time_s(chosen, controller)
    assert ideal <= took <= ideal + 0.2  # the drive's response to its commands adds a little
    assert empty_run_time_s(chosen, controller) == took  # kept: the same number


def test_the_bodys_separation_is_the_legs_nearest_at_every_chassis_height(
    encounter: EncounterRecord,
) -> None:
    from shapely.geometry import Polygon

    from common.planar import to_world
    from validation.run.outcome import CHASSIS_HEIGHTS_M, body_separation_m
    from validation.run.simulation import subject

    body = body_separation_m(encounter)
    assert np.all(body <= encounter.separation_m + 1e-12)  # the 0.1 m cut is one of them
    k = int(np.argmin(body))
    _, sectioner = subject(encounter.scenario.height_m, encounter.scenario.mass_kg)
    footprint = Polygon(to_world(tuple(encounter.robot[k, :3]), encounter.footprint_m))
    distances = []
    for height in (*CHASSIS_HEIGHTS_M, 0.1):  # and the laser's
        for section in sectioner.sections(encounter.q[k], height).values():
            distances += [footprint.distance(Polygon(loop)) for loop in section.polygons()]
    assert body[k] == pytest.approx(min(distances), abs=2e-3)  # outline points vs edges
    outcome = encounter_outcome(encounter)
    assert outcome.min_body_separation_m == pytest.approx(float(body.min()))
    assert outcome.success == (outcome.passed and outcome.min_body_separation_m >= 0.45)
    assert outcome.success_cut == (outcome.passed and outcome.min_separation_m >= 0.45)
    assert outcome.min_body_separation_m <= outcome.min_separation_m
