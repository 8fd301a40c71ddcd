"""The walker's perception with latency, the MPD decision model, and the steps that carry it."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.pedestrian import (
    Intent,
    MpdModel,
    MpdParameters,
    PedestrianParameters,
    Percept,
    Perception,
    RobotSighting,
    SteeringPedestrian,
    StepAdapter,
    WalkerView,
    Yielding,
    closest_approach,
    make_pedestrian,
    minimal_predicted_distance,
    time_to_collision,
)
from biped.pedestrian.reactive import ReactivePedestrian
from biped.swing import SwingCache
from biped.walk import Walker

DT = 1 / 75
SPEED = 1.3


def _sighting(
    t: float, xy: tuple[float, float], v: tuple[float, float] = (0.0, 0.0)
) -> RobotSighting:
    return RobotSighting(t, np.array(xy, dtype=float), np.array(v, dtype=float))


# --- Perception ------------------------------------------------------------------------------


def test_perception_reads_the_robot_as_it_was_latency_ago() -> None:
    perception = Perception(0.15)
    for k in range(100):
        t = k * 0.01
        perception.see(_sighting(t, (t, 0.0)))  # the robot at x = t
    assert perception.at(0.1) is None  # nothing seen 0.15 s before 0.1 s
    seen = perception.at(0.9)
    assert seen is not None
    assert seen.seen.time_s == pytest.approx(0.75)
    assert seen.xy[0] == pytest.approx(0.75) and seen.age_s == pytest.approx(0.15)
    # Without latency, the latest sighting.
    now = Perception(0.0)
    now.see(_sighting(0.0, (0.0, 0.0)))
    now.see(_sighting(0.5, (1.0, 0.0)))
    percept = now.at(0.5)
    assert percept is not None and percept.xy[0] == 1.0


def test_perception_sees_slowing_and_heading() -> None:
    perception = Perception(0.1)
    for k in range(60):
        t = k * 0.01
        perception.see(_sighting(t, (0.0, 0.0), (0.0, 1.0 - t)))  # slowing at 1 m/s²
    percept = perception.at(0.59)
    assert percept is not None
    assert percept.slowing_mps2 == pytest.approx(1.0, rel=1e-9)
    assert percept.heading_rad == pytest.approx(math.pi / 2)
    standing = Percept(0.0, _sighting(0.0, (0.0, 0.0)))
    assert math.isnan(standing.heading_rad)


def test_perception_refuses_a_latency_out_of_range_and_sightings_out_of_order() -> None:
    with pytest.raises(ValueError, match=r"latency_s.*1\.5"):
        Perception(1.5)
    perception = Perception(0.1)
    perception.see(_sighting(1.0, (0.0, 0.0)))
    with pytest.raises(ValueError, match="time order"):
        perception.see(_sighting(0.5, (0.0, 0.0)))
    with pytest.raises(ValueError, match="latency_s"):
        PedestrianParameters(latency_s=-0.1)
    with pytest.raises(ValueError, match="model must be one of seed, mpd, social-force, orca"):
        PedestrianParameters(model="rvo")


def test_perception_keeps_only_what_a_late_read_needs() -> None:
    perception = Perception(0.2)
    for k in range(10_000):
        perception.see(_sighting(k * DT, (0.0, 0.0)))
    assert len(perception._seen) <= round((0.2 + 0.3) / DT) + 3


# --- The minimal predicted distance ----------------------------------------------------------


def test_mpd_is_the_closest_approach_of_the_straight_motions() -> None:
    rng = np.random.default_rng(4)
    relative = np.array([4.0, 0.5])
    velocities = rng.normal(size=(50, 2))
    mpd, t_star = minimal_predicted_distance(relative, velocities)
    for v, d, t in zip(velocities, mpd, t_star, strict=True):
        t_ref, at = closest_approach(relative, v, math.inf)
        assert t == pytest.approx(t_ref, abs=1e-12)
        assert d == pytest.approx(float(np.hypot(*at)), abs=1e-12)
    # Head-on with a 0.5 m offset: they pass 0.5 m apart, after 4 / 2.5 s.
    d, t = minimal_predicted_distance(relative, np.array([-2.5, 0.0]))
    assert float(d) == pytest.approx(0.5) and float(t) == pytest.approx(1.6)


# --- The MPD model ----------------------------------------------------------------------------


def _me(xy: tuple[float, float] = (0.0, 0.0)) -> WalkerView:
    return WalkerView(0.0, np.array(xy), 0.0, SPEED, SPEED, np.array([10.0, 0.0]))


def _robot(xy: tuple[float, float], v: tuple[float, float]) -> Percept:
    return Percept(0.0, _sighting(0.0, xy, v))


def test_mpd_model_walks_to_its_goal_when_nothing_comes_close() -> None:
    model = MpdModel(MpdParameters(), np.random.default_rng(0))
    # A robot 2 m to the side coming the other way: MPD 2 m, above the threshold.
    intent = model.decide(_me(), _robot((3.0, 2.0), (-0.5, 0.0)))
    assert (intent.heading_rad, intent.speed_mps, intent.reason) == (0.0, SPEED, "goal")
    assert not intent.adapting and intent.mpd_m == pytest.approx(2.0)
    assert model.decide(_me(), None).reason == "goal"  # nothing seen yet


def test_mpd_model_dodges_away_from_the_robots_side_by_the_smallest_turn() -> None:
    parameters = MpdParameters()
    model = MpdModel(parameters, np.random.default_rng(0), ambiguity_m=0.2)
    # Head-on, the robot predicted to pass 0.3 m to the walker's left: it goes right, by path.
    robot = _robot((3.0, 0.3), (-0.5, 0.0))
    intent = model.decide(_me(), robot)
    assert intent.adapting and intent.side == -1 and intent.changed
    assert intent.heading_rad < 0.0 and intent.speed_mps == SPEED  # head-on: path, not speed
    velocity = SPEED * np.array([math.cos(intent.heading_rad), math.sin(intent.heading_rad)])
    mpd, _ = minimal_predicted_distance(robot.xy, robot.velocity - velocity)
    assert float(mpd) >= parameters.threshold_m
    # One degree less would not do: it is the smallest turn on that side.
    less = intent.heading_rad + math.radians(1.0)
    velocity = SPEED * np.array([math.cos(less), math.sin(less)])
    mpd, _ = minimal_predicted_distance(robot.xy, robot.velocity - velocity)
    assert float(mpd) < parameters.threshold_m


@pytest.mark.parametrize(("p_right", "side"), [(1.0, -1), (0.0, 1)])
def test_an_undetermined_side_is_a_hesitation_then_the_walkers_preference(
    p_right: float, side: int
) -> None:
    model = MpdModel(MpdParameters(), np.random.default_rng(0), p_right=p_right)
    robot = _robot((5.0, 0.0), (-0.5, 0.0))  # dead ahead, 2.8 s to the closest approach
    first = model.decide(_me(), robot)
    assert (first.reason, first.side, first.heading_rad) == ("hesitate", 0, 0.0)
    assert first.speed_mps == pytest.approx(0.9 * SPEED) and first.adapting
    assert model.decide(_me(), robot).side == side
    # Without hesitation, the preference at once; with the side clear, no hesitation either.
    eager = MpdModel(MpdParameters(hesitation_speed_factor=1.0), np.random.default_rng(0))
    assert eager.decide(_me(), robot).side != 0
    clear = MpdModel(MpdParameters(), np.random.default_rng(0))
    assert clear.decide(_me(), _robot((5.0, 0.4), (-0.5, 0.0))).reason == "avoid"
    # With no time to spare (1.7 s to the closest approach) it takes its side at once.
    late = MpdModel(MpdParameters(), np.random.default_rng(0), p_right=p_right)
    assert late.decide(_me(), _robot((3.0, 0.0), (-0.5, 0.0))).side == side


def test_the_side_taken_is_kept_while_the_robot_drifts_toward_it() -> None:
    model = MpdModel(MpdParameters(), np.random.default_rng(0), p_right=1.0)
    model.decide(_me(), _robot((3.0, 0.0), (-0.5, 0.0)))  # hesitates
    first = model.decide(_me(), _robot((3.0, 0.0), (-0.5, 0.0)))
    assert first.side == -1
    # The robot drifts a little to the walker's right: the side is kept (settled early).
    later = model.decide(_me((0.5, -0.2)), _robot((2.5, -0.25), (-0.5, -0.05)))
    assert later.side == -1 and not later.changed and not later.reversed


@pytest.mark.parametrize(("p_right", "mirror"), [(1.0, 1.0), (0.0, -1.0)])
def test_a_side_blocked_by_a_walker_is_given_up_only_by_the_one_on_its_left(
    p_right: float, mirror: float
) -> None:
    def seen(xy: tuple[float, float], v: tuple[float, float], person: bool) -> Percept:
        sighting = RobotSighting(0.0, np.array(xy), np.array(v), person=person)
        return Percept(0.0, sighting)

    outcomes = {}
    for person in (False, True):
        model = MpdModel(
            MpdParameters(hesitation_speed_factor=1.0), np.random.default_rng(0), p_right=p_right
        )
        first = model.decide(_me(), seen((3.0, 0.0), (-SPEED, 0.0), person))
        assert first.side == (-1 if p_right == 1.0 else 1)  # its right (-1) or its left
        # The other comes fast into the side taken: no heading on that side keeps the MPD.
        later = model.decide(_me(), seen((2.2, -0.35 * mirror), (-SPEED, -0.5 * mirror), person))
        outcomes[person] = later
    robot, walker = outcomes[False], outcomes[True]
    assert robot.reversed and robot.side == -first.side  # from a robot, always
    if first.side == 1:  # it took its left: it gives it up to the walker as well
        assert walker.reversed and walker.side == -1
    else:  # it took its right, as people keep to: it keeps it, and slows
        assert not walker.reversed and walker.side == -1
        assert walker.speed_mps < SPEED


def test_at_a_crossing_it_gives_way_to_the_robot_passing_behind_and_slowing() -> None:
    model = MpdModel(MpdParameters(), np.random.default_rng(0))
    # The robot comes from the walker's left, crossing its path 3 m ahead at the same time.
    robot = _robot((3.0, 3.0 * 0.8 / SPEED), (0.0, -0.8))
    intent = model.decide(_me(), robot)
    assert intent.reason == "give-way"
    assert intent.side == 1  # behind a robot moving right is to the left (where it came from)
    assert intent.speed_mps < SPEED
    # Passing behind: at the closest approach the robot is ahead along its own motion.
    velocity = intent.speed_mps * np.array(
        [math.cos(intent.heading_rad), math.sin(intent.heading_rad)]
    )
    t_star, at = closest_approach(robot.xy, robot.velocity - velocity, math.inf)
    assert t_star > 0.0 and float(at @ robot.velocity) > 0.0


def test_once_the_crossing_is_behind_it_heads_for_its_goal() -> None:
    model = MpdModel(MpdParameters(), np.random.default_rng(0), p_right=1.0)
    for _ in range(2):  # a hesitation, then a side
        model.decide(_me(), _robot((3.0, 0.0), (-0.5, 0.0)))
    assert model.side == -1
    intent = model.decide(_me((3.0, -1.0)), _robot((2.5, 0.0), (-0.5, 0.0)))  # behind it now
    assert intent.reason == "passed" and not intent.adapting and model.side == 0
    assert intent.heading_rad == pytest.approx(math.atan2(1.0, 7.0))


def _view(xy: tuple[float, float], heading: float, speed: float = SPEED) -> WalkerView:
    return WalkerView(0.0, np.array(xy), heading, speed, SPEED, np.array([10.0, 0.0]))


def test_once_its_motion_keeps_the_threshold_it_walks_on_as_it_walks() -> None:
    parameters = MpdParameters()
    model = MpdModel(parameters, np.random.default_rng(0), p_right=1.0)
    robot = _robot((3.0, 0.0), (-0.5, 0.0))
    model.decide(_me(), robot)  # hesitates
    dodge = model.decide(_me(), robot)
    assert dodge.side == -1 and dodge.heading_rad < 0.0
    # 1.4 s on: the walker off its line along the dodge, the robot 0.7 m nearer.
    heading = dodge.heading_rad
    me = _view((1.4 * SPEED * math.cos(heading), 1.4 * SPEED * math.sin(heading)), heading)
    later = _robot((2.3, 0.0), (-0.5, 0.0))
    own = SPEED * np.array([math.cos(heading), math.sin(heading)])
    held, _ = minimal_predicted_distance(later.xy - me.xy, later.velocity - own)
    assert float(held) >= parameters.threshold_m  # its motion clears
    intent = model.decide(me, later)
    assert (intent.reason, intent.heading_rad, intent.speed_mps) == ("hold", heading, SPEED)
    assert intent.side == -1 and intent.adapting
    # Re-aimed at the goal by the least turn that still clears, it would turn back toward
    # the robot, the MPD on the threshold (and sagging below it before the crossing).
    turns = np.radians(np.arange(0.0, 61.0))
    clears = [
        float(minimal_predicted_distance(later.xy - me.xy, later.velocity - SPEED * v)[0])
        >= parameters.threshold_m
        for v in np.stack([np.cos(-turns), np.sin(-turns)], axis=1)
    ]
    least = float(turns[clears.index(True)])
    assert least < abs(heading) - math.radians(2.0)
    # Back on a heading whose motion no longer clears: it adapts again.
    back = _view((float(me.xy[0]), float(me.xy[1])), math.radians(-5.0))
    assert model.decide(back, later).reason == "avoid"


def test_the_robot_turning_away_ends_the_dodge_but_not_the_interaction() -> None:
    model = MpdModel(MpdParameters(), np.random.default_rng(0), p_right=1.0)
    for _ in range(2):
        model.decide(_me(), _robot((3.0, 0.0), (-0.5, 0.0)))
    assert model.side == -1
    # The robot now drives off to the walker's left: the goal's straight path clears by far.
    away = model.decide(_me(), _robot((3.0, 1.0), (-0.3, 0.5)))
    assert away.reason == "clear" and away.heading_rad == 0.0 and away.speed_mps == SPEED
    assert away.adapting and away.side == -1


def test_a_walker_too_slow_to_clear_within_the_horizon_starts_as_early_as_it_needs() -> None:
    parameters = MpdParameters()
    # The seed's short stride: 0.38 m/s, a robot dead ahead 6 m off closing at 0.88 m/s
    # (6.8 s to the closest approach, beyond the 3 s horizon).
    slow = WalkerView(0.0, np.zeros(2), 0.0, 0.38, 0.38, np.array([10.0, 0.0]))
    robot = _robot((6.0, 0.0), (-0.5, 0.0))
    needed = 1.5 * parameters.threshold_m / (0.38 * math.sin(parameters.clearing_heading_rad))
    assert parameters.onset_horizon_s(0.0, 0.38) == pytest.approx(needed)
    assert needed > 6.8
    assert MpdModel(parameters, np.random.default_rng(0)).decide(slow, robot).adapting
    # At 1.3 m/s the horizon decides: the same robot 10 m off (5.6 s) is not yet a conflict.
    assert parameters.onset_horizon_s(0.0, SPEED) == parameters.horizon_s
    far = MpdModel(parameters, np.random.default_rng(0)).decide(
        _me(), _robot((10.0, 0.0), (-0.5, 0.0))
    )
    assert far.reason == "goal" and not far.adapting


# --- The step adapter -------------------------------------------------------------------------


def test_the_adapter_turns_a_step_ahead_within_its_limit_and_slows_by_shorter_steps() -> None:
    adapter = StepAdapter()
    gait = GaitParameters.normal(1.75, SPEED)
    step = adapter.step(Intent(1.0, SPEED, "avoid"), 0.0, gait)
    assert step.heading_change_rad == adapter.max_turn_per_step_rad
    assert step.length_m == pytest.approx(round(gait.step_length_m, 2))
    slow = adapter.step(Intent(-0.1, 0.7 * SPEED, "give-way"), 0.0, gait)
    assert slow.heading_change_rad == pytest.approx(-0.1)
    assert slow.length_m == pytest.approx(round(0.7 * gait.step_length_m, 2), abs=1e-9)
    assert round(slow.length_m / adapter.length_quantum_m, 9).is_integer()
    floor = adapter.step(Intent(0.0, 0.0, "give-way"), 0.0, gait)
    assert floor.length_m == pytest.approx(round(0.5 * gait.step_length_m, 2), abs=1e-9)
    # Trims: the wanted sideways change, capped at 5 cm, none below 5 mm.
    assert adapter.trim(Intent(0.5, SPEED, "avoid"), 0.0, 0.7) == adapter.max_trim_m
    assert adapter.trim(Intent(-0.05, SPEED, "avoid"), 0.0, 0.7) == pytest.approx(
        0.8 * 0.7 * math.sin(-0.05)
    )
    assert adapter.trim(Intent(0.005, SPEED, "avoid"), 0.0, 0.7) == 0.0


# --- The steering walker in a (scripted) encounter --------------------------------------------

Robot = Callable[[float], tuple[np.ndarray, np.ndarray]]


def _encounter(
    human: HumanModel,
    cache: SwingCache,
    robot: Robot,
    *,
    latency_s: float = 0.15,
    duration_s: float = 6.0,
) -> tuple[SteeringPedestrian, np.ndarray, np.ndarray]:
    """A steering walker 5 m ahead of the origin walking at it (-x): its q and pelvis per scan."""
    walker = Walker(human, GaitParameters.normal(1.75, SPEED), cache=cache)
    parameters = PedestrianParameters(model="mpd", latency_s=latency_s, p_right=1.0)
    pedestrian = make_pedestrian(
        walker, parameters, np.random.default_rng(1), origin_xy=(5.0, 0.0), heading_rad=math.pi
    )
    assert isinstance(pedestrian, SteeringPedestrian)
    rows, times = [], []
    for k in range(round(duration_s / DT)):
        t = k * DT
        xy, velocity = robot(t)
        pedestrian.see(RobotSighting(t, xy, velocity))
        rows.append(pedestrian.configuration(t))
        times.append(t)
    return pedestrian, np.array(rows), np.array(times)


def test_a_still_robot_is_passed_by_path_with_the_heading_along_the_path(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    pedestrian, q, _ = _encounter(human, swing_cache, lambda t: (np.zeros(2), np.zeros(2)))
    pelvis = q[:, :2]
    yaw = 2 * np.arctan2(q[:, 5], q[:, 6])  # the free flyer's quaternion (x, y, z, w), about z
    # It dodged to its right, its preference (walking −x, its right is +y in the world).
    passing = int(np.argmin(np.abs(pelvis[:, 0])))
    assert pelvis[passing, 1] > 0.0
    lateral = float(np.min(np.hypot(*pelvis.T)))
    assert 0.9 <= lateral <= 1.4  # the MPD threshold (1.1 m centre to centre) kept, about
    # No crab-walk: where it moves sideways fastest (over a stride, the sway averaged out),
    # its body is turned that way.
    stride = round(pedestrian.gait.period_s / DT)
    kernel = np.ones(stride) / stride
    path_xy = np.stack([np.convolve(pelvis[:, i], kernel, mode="valid") for i in range(2)], 1)
    facing = np.convolve(np.unwrap(yaw), kernel, mode="valid")
    velocity = np.gradient(path_xy, DT, axis=0)
    k = int(np.argmax(np.abs(velocity[:, 1])))
    path = math.atan2(velocity[k, 1], velocity[k, 0])
    assert abs(math.remainder(facing[k] - path, 2 * math.pi)) < math.radians(8.0)
    assert abs(math.remainder(path - math.pi, 2 * math.pi)) > math.radians(10.0)
    assert any(d.reason == "passed" for d in pedestrian.decisions)


def test_the_first_reaction_comes_at_least_the_latency_after_the_cue(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    appears = 1.3

    def robot(t: float) -> tuple[np.ndarray, np.ndarray]:
        # Far to the side until it appears dead ahead, ~3.5 m in front of the walker, coming on.
        if t < appears:
            return np.array([0.0, 30.0]), np.zeros(2)
        return np.array([0.5 + 0.3 * (t - appears), 0.0]), np.array([0.3, 0.0])

    for latency in (0.0, 0.3):
        pedestrian, _, _ = _encounter(human, swing_cache, robot, latency_s=latency, duration_s=3.0)
        first = next(d for d in pedestrian.decisions if d.on_course)
        assert first.time_s >= appears + latency - 1e-9
        turns = [d for d in pedestrian.decisions if abs(d.heading_change_rad) > 1e-3 or d.shift_m]
        assert turns and turns[0].time_s >= appears + latency - 1e-9
        assert all(abs(d.shift_m) <= 0.05 + 1e-12 for d in pedestrian.decisions)


def test_the_seed_model_is_todays_reactive_pedestrian_and_mpd_the_default(
    human: HumanModel,
) -> None:
    walker = Walker(human, GaitParameters.normal(1.75))
    seed = PedestrianParameters(model="seed", latency_s=0.0)
    assert isinstance(make_pedestrian(walker, seed, np.random.default_rng(0)), ReactivePedestrian)
    default = make_pedestrian(walker, PedestrianParameters(), np.random.default_rng(0))
    assert isinstance(default, SteeringPedestrian) and default.model is not None
    assert default.model.name == "mpd" and default.perception.latency_s == 0.15


# --- The social force model -------------------------------------------------------------------


def _reference_force(p: np.ndarray, v: np.ndarray, q: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Moussaïd et al. (2009) eq. 2.3, written out again: A 4.5, γ 0.35, n 2, n' 3, λ 2."""
    e = (q - p) / np.linalg.norm(q - p)
    big_d = 2.0 * (v - w) + e
    t = big_d / np.linalg.norm(big_d)
    theta = np.angle(complex(*e) / complex(*t))  # from t to e, in (−π, π]
    b = 0.35 * np.linalg.norm(big_d)
    n_left = np.array([-t[1], t[0]])
    d = np.linalg.norm(q - p)
    return (
        -4.5
        * np.exp(-d / b)
        * (
            np.exp(-((3.0 * b * theta) ** 2)) * t
            + np.sign(theta) * np.exp(-((2.0 * b * theta) ** 2)) * n_left
        )
    )


def test_the_interaction_force_is_the_papers() -> None:
    from biped.pedestrian import SocialForceParameters, interaction_force

    rng = np.random.default_rng(2)
    parameters = SocialForceParameters()
    for _ in range(200):
        p, q = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        v, w = rng.normal(size=2), rng.normal(size=2)
        np.testing.assert_allclose(
            interaction_force(p, v, q, w, parameters), _reference_force(p, v, q, w), atol=1e-12
        )


def test_the_interaction_force_turns_with_the_scene() -> None:
    # The same encounter in any orientation gives the same force, turned (pysocialforce's
    # unwrapped θ breaks this where the directions straddle the −x axis).
    from biped.pedestrian import SocialForceParameters, interaction_force

    parameters = SocialForceParameters()
    p, v = np.zeros(2), np.array([1.3, 0.0])
    q, w = np.array([3.0, 0.3]), np.array([-0.5, 0.0])
    base = interaction_force(p, v, q, w, parameters)
    assert base[0] < 0.0 and base[1] < 0.0  # the other ahead, a little left: slow, turn right
    for angle in np.linspace(-math.pi, math.pi, 37):
        r = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
        turned = interaction_force(r @ p, r @ v, r @ q, r @ w, parameters)
        np.testing.assert_allclose(turned, r @ base, atol=1e-12)
    mirrored = interaction_force(p, v, q * [1, -1], w, parameters)
    np.testing.assert_allclose(mirrored, base * [1, -1], atol=1e-12)


def test_the_social_force_walker_turns_away_and_slows_for_a_robot_ahead() -> None:
    from biped.pedestrian import SocialForceModel, SocialForceParameters

    model = SocialForceModel(SocialForceParameters())
    intent = model.decide(_me(), _robot((2.5, 0.2), (-0.5, 0.0)))
    assert intent.reason == "avoid" and intent.side == -1 and intent.changed
    assert intent.heading_rad < 0.0 and intent.speed_mps < SPEED
    far = model.decide(_me(), _robot((30.0, 0.0), (0.0, 0.0)))
    assert far.reason == "passed" and far.heading_rad == 0.0 and far.speed_mps == SPEED


def test_a_side_is_taken_kept_and_reversed_by_the_heading_from_the_goal() -> None:
    from biped.pedestrian.mpd import LEFT, RIGHT, taken_side

    assert taken_side(0, -0.2, 0.0) == (RIGHT, True, False)  # taken
    assert taken_side(RIGHT, -0.1, 0.0) == (RIGHT, False, False)  # kept
    assert taken_side(RIGHT, math.radians(0.5), 0.0) == (RIGHT, False, False)  # within 1°
    assert taken_side(RIGHT, 0.3, 0.0) == (LEFT, True, True)  # reversed
    # Across ±π: a heading just past π from a goal at −π + 0.1 is on its right.
    assert taken_side(0, math.pi - 0.1, -math.pi + 0.1) == (RIGHT, True, False)


def test_the_social_force_walker_reacts_to_what_was_in_reach_when_it_was_seen() -> None:
    from biped.pedestrian import SocialForceModel, SocialForceParameters

    model = SocialForceModel(SocialForceParameters(), reaction_distance_m=6.0)
    now = WalkerView(0.15, np.zeros(2), 0.0, SPEED, SPEED, np.array([10.0, 0.0]))
    ahead = _sighting(0.0, (5.9, 0.0), (-0.5, 0.0))
    # 0.15 s ago the walker was 0.195 m further back: 6.095 m away then, out of reach.
    assert now.distance_when_seen(Percept(0.15, ahead)) == pytest.approx(6.095)
    assert model.decide(now, Percept(0.15, ahead)).reason == "goal"
    fresh = WalkerView(0.0, np.zeros(2), 0.0, SPEED, SPEED, np.array([10.0, 0.0]))
    assert fresh.distance_when_seen(Percept(0.0, ahead)) == pytest.approx(5.9)
    assert model.decide(fresh, Percept(0.0, ahead)).reason == "avoid"


# --- Yielding: every model's last resort --------------------------------------------------------


def _first_touch_sampled(r: np.ndarray, w: np.ndarray, contact_m: float) -> float:
    """The first time |r + w t| <= R on a fine grid over 20 s (inf: none): the reference."""
    t = np.arange(0.0, 20.0, 1e-4)
    inside = np.hypot(*(r[:, None] + w[:, None] * t)) <= contact_m
    return float(t[np.argmax(inside)]) if inside.any() else math.inf


def test_time_to_collision_is_the_first_touch_of_the_two_discs() -> None:
    # Hand computations: 5 m apart closing at 2 m/s, touching at 1 m: t = 2 s.
    assert time_to_collision(np.array([5.0, 0.0]), np.array([-2.0, 0.0]), 1.0) == 2.0
    assert time_to_collision(np.array([0.5, 0.0]), np.array([3.0, 0.0]), 1.0) == 0.0  # touching
    assert time_to_collision(np.array([5.0, 2.0]), np.array([-2.0, 0.0]), 1.0) == math.inf
    assert time_to_collision(np.array([5.0, 0.0]), np.array([2.0, 0.0]), 1.0) == math.inf
    assert time_to_collision(np.array([5.0, 0.0]), np.zeros(2), 1.0) == math.inf
    rng = np.random.default_rng(3)
    for _ in range(200):
        r, w = rng.uniform(-5.0, 5.0, 2), rng.uniform(-2.0, 2.0, 2)
        expected = _first_touch_sampled(r, w, 0.75)
        got = time_to_collision(r, w, 0.75)
        if math.isinf(expected):
            assert math.isinf(got) or got > 19.99
        else:
            assert got == pytest.approx(expected, abs=2e-4)


def test_yielding_slows_just_enough_to_keep_the_time_to_collision() -> None:
    rule = Yielding(time_s=2.0, contact_m=0.75, min_speed_factor=0.5, speed_quantum=0.1)
    me, speed = np.zeros(2), 1.3

    def factor(robot_xy: tuple[float, float], robot_v: tuple[float, float]) -> float:
        return rule.speed_factor(me, 0.0, speed, np.array(robot_xy), np.array(robot_v))

    # Head-on, the robot coming at 0.5 m/s: the time to touch is (d - 0.75) / (0.5 + 1.3 f).
    assert factor((5.0, 0.0), (-0.5, 0.0)) == 1.0  # 2.36 s at full speed
    assert factor((4.0, 0.0), (-0.5, 0.0)) == pytest.approx(0.8)  # f <= 0.865
    assert factor((3.0, 0.0), (-0.5, 0.0)) == 0.5  # none of its steps keeps 2 s: the shortest
    assert factor((4.0, 1.0), (-0.5, 0.0)) == 1.0  # passing 1 m aside: no collision
    # A robot crossing its path from the left, 2.5 m ahead and 2.5 m aside at 1 m/s: at full
    # speed they would touch in 1.8 s; the walker takes the fastest of its steps that puts it
    # 2 s off, and no faster one does.
    crossing = factor((2.5, 2.5), (0.0, -1.0))
    assert 0.5 < crossing < 1.0
    for f, later in ((crossing, True), (crossing + 0.1, False)):
        own = f * speed * np.array([1.0, 0.0])
        ttc = time_to_collision(np.array([2.5, 2.5]), np.array([0.0, -1.0]) - own, 0.75)
        assert (ttc >= 2.0) == later
    assert Yielding(time_s=0.0).speed_factor(me, 0.0, speed, np.ones(2), -np.ones(2)) == 1.0
    with pytest.raises(ValueError, match="contact_m"):
        Yielding(contact_m=0.0)


def test_a_steering_walker_yields_by_the_least_turn_and_slowing_that_keeps_the_time() -> None:
    rule = Yielding(time_s=3.0, contact_m=0.75)
    me, speed = np.zeros(2), 1.3

    def velocity(robot_xy: tuple[float, float], side: int = 0) -> tuple[float, float]:
        return rule.velocity(me, 0.0, speed, np.array(robot_xy), np.array([-0.5, 0.0]), side)

    assert velocity((8.0, 0.0)) == (0.0, 1.0)  # 4.2 s to collision: its intent as it is
    heading, factor = velocity((4.0, 0.3))  # the robot a little to its left: it turns right
    assert heading < 0.0
    # The choice keeps the time, and no cheaper one does (the cost of turn and slowing).
    own = factor * speed * np.array([math.cos(heading), math.sin(heading)])
    relative, robot_v = np.array([4.0, 0.3]), np.array([-0.5, 0.0])
    assert time_to_collision(relative, robot_v - own, 0.75) >= 3.0
    cost = (heading / rule.max_turn_rad) ** 2 + ((1 - factor) / 0.7) ** 2
    for turn in np.radians(np.arange(-60.0, 61.0, 5.0)):
        for f in np.arange(1.0, 0.29, -0.1):
            v = f * speed * np.array([math.cos(turn), math.sin(turn)])
            if time_to_collision(relative, robot_v - v, 0.75) >= 3.0:
                assert (turn / rule.max_turn_rad) ** 2 + ((1 - f) / 0.7) ** 2 >= cost - 1e-9
    # The side stays the decision model's: it turns only that way, even where the other
    # way is the cheaper (the robot a little to its left: right would be, above).
    assert velocity((4.0, 0.0), side=1)[0] > 0.0 and velocity((4.0, 0.0), side=-1)[0] < 0.0
    assert velocity((4.0, 0.3), side=1)[0] >= 0.0
    # While its model is choosing a side (a hesitation), it only slows.
    heading, factor = rule.velocity(
        me, 0.0, speed, np.array([4.0, 0.3]), np.array([-0.5, 0.0]), 0, choosing=True
    )
    assert heading == 0.0 and factor < 1.0
    # Touching already: nothing keeps 3 s; it takes what puts the collision off longest.
    heading, factor = velocity((0.6, 0.0))
    assert abs(heading) == pytest.approx(rule.max_turn_rad) and factor == rule.min_speed_factor
    assert Yielding(time_s=0.0).velocity(me, 0.3, speed, np.ones(2), -np.ones(2)) == (0.3, 1.0)


class _Straight:
    """A decision model that never avoids: its goal's heading at its preferred speed."""

    name = "straight"

    def decide(self, me: WalkerView, robot: Percept | None) -> Intent:
        return Intent(me.goal_heading_rad, me.preferred_speed_mps, "goal")


def _through(
    human: HumanModel, cache: SwingCache, model: str, yield_time_s: float, duration_s: float
) -> tuple[ReactivePedestrian | SteeringPedestrian, float]:
    """A walker 5 m ahead of a robot that drives at it, and its pelvis' least distance to it.

    The robot drives along +x at 0.5 m/s from the origin, never turning; the distance is to
    its centre [m].
    """
    walker = Walker(human, GaitParameters.normal(1.75, SPEED), cache=cache)
    parameters = PedestrianParameters(
        model="seed" if model == "seed" else "mpd",
        p_right=1.0,
        p_comply=0.0,
        reaction_distance_m=0.5,  # the seed's walker: no dodge before they touch
        yield_time_s=yield_time_s,
    )
    rng, start = np.random.default_rng(1), (5.0, 0.0)
    pedestrian: ReactivePedestrian | SteeringPedestrian = (
        ReactivePedestrian(walker, parameters, rng, origin_xy=start, heading_rad=math.pi)
        if model == "seed"
        else SteeringPedestrian(
            walker, parameters, rng, start, heading_rad=math.pi, model=_Straight()
        )
    )
    nearest = math.inf
    for k in range(round(duration_s / DT)):
        t = k * DT
        pedestrian.see(_sighting(t, (0.5 * t, 0.0), (0.5, 0.0)))
        q = pedestrian.configuration(t)
        nearest = min(nearest, math.hypot(q[0] - 0.5 * t, q[1]))
    return pedestrian, nearest


def test_the_seeds_walker_shortens_its_steps_before_a_robot_that_drives_through(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    # It keeps its heading (it dodges by shifting its line, here not at all): it slows.
    lengths = {}
    for yield_time in (0.0, 2.0):
        pedestrian, _ = _through(human, swing_cache, "seed", yield_time, 2.5)
        lengths[yield_time] = [step.length_m for step in pedestrian.walk.steps[1:]]
    full = pedestrian.gait.step_length_m
    assert lengths[0.0] == pytest.approx([full] * len(lengths[0.0]), abs=0.006)
    assert min(lengths[2.0]) < full - 0.1, lengths
    slowest = Yielding().min_speed_factor * full
    assert min(lengths[2.0]) >= slowest - 0.006  # never slower than its slowest step
    # Slower the nearer the robot: the steps shorten one after another.
    assert all(b <= a + 1e-9 for a, b in zip(lengths[2.0], lengths[2.0][1:], strict=False))


def test_a_steering_walker_whose_model_never_avoids_gets_out_of_the_robots_way(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    # The rule is the execution's, whatever decides: here a model that walks straight on.
    pedestrian, nearest = _through(human, swing_cache, "steering", 0.0, 4.0)
    assert nearest < 0.2  # it walks through the robot
    pedestrian, nearest = _through(human, swing_cache, "steering", 3.0, 4.0)
    assert nearest > Yielding().contact_m - 0.25
    turned = [s.heading_change_rad for s in pedestrian.walk.steps[1:]]
    assert max(abs(t) for t in turned) > math.radians(5.0)
    # Turned a step ahead as people steer, within the adapter's turn a step.
    assert all(abs(t) <= StepAdapter().max_turn_per_step_rad + 1e-12 for t in turned)


def test_a_walker_off_any_collision_course_is_never_slowed(
    human: HumanModel, swing_cache: SwingCache
) -> None:
    walker = Walker(human, GaitParameters.normal(1.75, SPEED), cache=swing_cache)
    parameters = PedestrianParameters(model="seed", latency_s=0.0)
    pedestrian = ReactivePedestrian(
        walker, parameters, np.random.default_rng(1), origin_xy=(5.0, 0.0), heading_rad=math.pi
    )
    for k in range(round(3.0 / DT)):
        t = k * DT
        pedestrian.see(_sighting(t, (0.5 * t, 3.0), (0.5, 0.0)))  # a parallel lane 3 m aside
        pedestrian.configuration(t)
    assert all(s.length_m == walker.gait.step_length_m for s in pedestrian.walk.steps[1:])
    assert not any(d.reason == "yield" for d in pedestrian.decisions)
