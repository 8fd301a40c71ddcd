"""One person's two legs: naming a person born from one cluster, and its walking direction."""

from __future__ import annotations

import numpy as np
import pytest

import estimation.person as person_module
from estimation.association import assign
from estimation.legs import LegCandidate
from estimation.person import STARTED, Person, PersonParameters

RATE_HZ = 75.0


def _candidate(x: float, y: float) -> LegCandidate:
    return LegCandidate(np.array([x, y]), 0.1, np.array([[x, y]]), False, 0)


def _step(person: Person, time_s: float, candidates: list[LegCandidate]) -> dict[str, int | None]:
    """One scan through the person as the tracker runs it (predict, costs, assign, correct)."""
    person.predict(time_s)
    cost, _ = person.costs(candidates, [float("inf")] * len(candidates))
    best = assign(cost, person.association.gate)
    assignment = {"left": best[0], "right": best[1]}
    person.correct(time_s, candidates, assignment, set())
    return assignment


def test_a_person_born_from_one_cluster_names_its_legs_when_it_first_sees_both() -> None:
    # Walking towards +x (left is +y): the swing leg was seen alone at (0.35, -0.08); the
    # standing left foot, hidden behind it until now, shows at (0, 0.08).
    across = np.array([0.0, 0.05])
    swing = np.array([0.35, -0.08])
    person = Person(
        1,
        (swing + across, swing - across),
        0.0,
        direction=np.array([1.0, 0.0]),
        sides_known=False,
    )
    _step(person, 1 / RATE_HZ, [_candidate(*swing)])
    assignment = _step(person, 2 / RATE_HZ, [_candidate(*swing), _candidate(0.0, 0.08)])
    assert None not in assignment.values()  # the guessed leg's gate reached the standing foot
    assert person.sides_known
    assert person.legs["left"].position[1] > person.legs["right"].position[1]
    np.testing.assert_allclose(person.legs["left"].position, [0.0, 0.08], atol=0.02)


def test_legs_of_a_person_born_from_two_clusters_keep_a_tight_gate() -> None:
    # The same scene, but the person was born from two clusters 10 cm apart: neither leg may
    # take a candidate 0.35 m off (that would be clutter), so the names stay.
    across = np.array([0.0, 0.05])
    swing = np.array([0.35, -0.08])
    person = Person(1, (swing + across, swing - across), 0.0, direction=np.array([1.0, 0.0]))
    _step(person, 1 / RATE_HZ, [_candidate(*(swing + across)), _candidate(*(swing - across))])
    assignment = _step(
        person,
        2 / RATE_HZ,
        [_candidate(*(swing + across)), _candidate(*(swing - across)), _candidate(0.0, 0.08)],
    )
    assert sorted(assignment.values()) == [0, 1]  # type: ignore[type-var]


def _foot_x(time_s: float, phase_s: float) -> float:
    """A foot of a 1.17 m/s walker (cycle 1.2 s, swing 0.5 s, stride 1.4 m) as seen at 0.1 m.

    After the heel strike the measured centre stands 8 cm ahead for 0.06 s, then steps back
    onto the foot.
    """
    cycle, swing, stride = 1.2, 0.5, 1.4
    k, u = divmod(time_s + phase_s, cycle)
    if u < swing:
        return float(k * stride + stride * (0.5 - 0.5 * np.cos(np.pi * u / swing)))
    return float((k + 1) * stride + (0.08 if u < swing + 0.06 else 0.0))


def _directions(person: Person) -> list[float]:
    """The walking direction's x component, scan by scan, over 4 s along +x."""
    directions = []
    for k in range(1, int(4 * RATE_HZ)):
        t = k / RATE_HZ
        _step(person, t, [_candidate(_foot_x(t, 0.0), 0.08), _candidate(_foot_x(t, 0.6), -0.08)])
        directions.append(float(person.direction[0]))
    return directions


def test_the_walking_direction_does_not_turn_round_when_a_measured_centre_steps_back(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def born() -> Person:
        return Person(1, (np.array([0.0, 0.08]), np.array([0.0, -0.08])), 0.0)

    assert min(_directions(born())[int(RATE_HZ) :]) > 0.9
    # The unsmoothed body velocity (what the direction followed before) does turn round at
    # the heel strikes: the test would catch the smoothing's loss.
    monkeypatch.setattr(person_module, "_DIRECTION_TAU_S", 1e-9)
    assert min(_directions(born())[int(RATE_HZ) :]) < 0.0


def test_a_guessed_first_position_needs_a_positive_sigma() -> None:
    from estimation.kalman import LegFilter

    with pytest.raises(ValueError, match=r"position_sigma_m must be in \(0, 10\] m, got -1"):
        LegFilter(np.zeros(2), 0.0, position_sigma_m=-1.0)
    assert LegFilter(np.zeros(2), 0.0, position_sigma_m=0.2).P[0, 0] == pytest.approx(0.04)


@pytest.mark.parametrize(("distance_m", "taken"), [(0.7, True), (0.8, False)])
def test_a_leg_takes_no_candidate_farther_than_a_foot_can_move(
    distance_m: float, taken: bool
) -> None:
    # Measured at the origin at t = 0; 0.1 s later a foot reaches 6 m/s × 0.1 s + 0.15 m
    # = 0.75 m at most. The leg's covariance is made so wide that its χ² gate alone would
    # take either candidate.
    person = Person(1, (np.array([0.0, 0.1]), np.array([0.0, -0.1])), 0.0)
    for leg in person.legs.values():
        leg.P = np.diag([4.0, 4.0, 25.0, 25.0])
    person.predict(0.1)
    cost, _ = person.costs([_candidate(distance_m, 0.1)], [float("inf")])
    assert np.isfinite(cost[0, 0]) == taken


def test_a_leg_keeps_the_background_its_own_person_made_and_not_older_furniture() -> None:
    # A person stepping to and fro on one spot: the left foot stands 0.4 s at (0, 0.1), then
    # 0.4 s at (0.15, 0.1), ..., so where it "has stood since" keeps restarting while the
    # spot turns background.
    person = Person(1, (np.array([0.0, 0.1]), np.array([0.0, -0.1])), 0.0)
    rng = np.random.default_rng(0)
    for k in range(1, 4 * 75):
        left = np.array([0.15 * (k // 30 % 2), 0.1]) + rng.normal(0.0, 0.002, 2)
        _step(person, k / RATE_HZ, [_candidate(*left), _candidate(0.0, -0.1)])
    here = _candidate(*person.legs["left"].position)
    _, anchored = person._anchors["left"]
    began_while_it_stood = 1.0  # the spot's background began at 1 s, the foot there
    assert began_while_it_stood < anchored - person.association.hold_margin_s
    assert person.may_take("left", here, began_while_it_stood)
    assert not person.may_take("left", here, -5.0)  # furniture that was there before it


def test_a_walking_person_takes_no_leg_from_beside_its_walking_line() -> None:
    """A walker overtaken 0.65 m to its left: that walker's feet are not its legs.

    At 10 Hz a foot reaches 0.75 m in a scan, so only the lateral limit keeps them apart.
    """
    person = Person(1, (np.array([0.0, 0.1]), np.array([0.0, -0.1])), 0.0)
    for k in range(1, 40):  # walk along +x at 10 Hz until the walking direction is known
        t = k / 10.0
        _step(person, t, [_candidate(_foot_x(t, 0.0), 0.1), _candidate(_foot_x(t, 0.6), -0.1)])
    t = 4.0
    person.predict(t)
    body = person.body_position
    left = person.legs["left"].position
    beside = _candidate(left[0], body[1] + 0.45)  # the neighbour's right foot, within reach
    ahead = _candidate(left[0] + 0.1, left[1])
    assert not person.may_take("left", beside, float("inf"))
    assert person.may_take("left", ahead, float("inf"))
    # Without the lateral limit the neighbour's foot is within the search radius.
    wide = person_module.AssociationParameters(max_lateral_m=10.0)
    person.association = wide
    assert person.may_take("left", beside, float("inf"))


@pytest.mark.parametrize("start_hypothesis", [True, False])
def test_the_leg_behind_a_walker_takes_its_lifted_foot_at_10_hz(start_hypothesis: bool) -> None:
    # Walking towards +x at 1.3 m/s: the left foot stands behind, the right one has just
    # landed ahead. At the next 10 Hz scan the left foot has swung 0.3 m on, out of the gate
    # of a foot at rest; a leg of a walker beside (0.6 m to the left) stands still.
    parameters = PersonParameters(start_hypothesis=start_hypothesis)
    person = Person(
        1,
        (np.array([0.0, 0.1]), np.array([0.6, -0.1])),
        0.0,
        parameters,
        direction=np.array([1.0, 0.0]),
        speed_mps=1.3,
    )
    person.legs["left"].update_zero_velocity(0.05)  # it has stood: the supporting leg's update
    lifted, beside = _candidate(0.3, 0.1), _candidate(0.1, 0.7)
    person.predict(0.1)
    assert person.legs["left"].mahalanobis2(lifted.position) > person.association.gate
    candidates = [_candidate(0.6, -0.1), lifted, beside]
    cost, mode = person.costs(candidates, [float("inf")] * 3)
    best = assign(cost, person.association.gate)
    assert best[1] == 0  # the right foot stands
    assert np.isinf(cost[0, 2])  # the neighbour's leg is beside the walking line
    if not start_hypothesis:
        assert best[0] is None  # the lifted foot is lost
        return
    assert best[0] == 1 and mode[0, 1] == STARTED
    person.correct(0.1, candidates, {"left": 1, "right": 0}, set(), None, {"left"})
    np.testing.assert_allclose(person.legs["left"].position, [0.3, 0.1], atol=0.01)
    assert person.legs["left"].velocity[0] > 1.5  # swinging forward


@pytest.mark.parametrize(
    ("speed_mps", "u_along_mps2", "dt_s", "expected_u"),
    [
        (0.3, -10.0, 0.1, -3.0),  # would reverse the leg: cut to bring it to rest
        (1.0, -2.0, 0.1, -2.0),  # slows it, no more: unchanged
        (-0.2, -10.0, 0.1, 0.0),  # already moving back: no push further back
        (0.3, 10.0, 0.1, 10.0),  # accelerating: unchanged
        (0.0, 0.0, 0.1, 0.0),  # the supporting leg: none
    ],
)
def test_a_decelerating_input_brings_a_leg_to_rest_and_no_further(
    speed_mps: float, u_along_mps2: float, dt_s: float, expected_u: float
) -> None:
    from estimation.kalman import FilterParameters, LegFilter

    direction = np.array([0.6, 0.8])  # the walking direction, not along an axis
    velocity, u = speed_mps * direction, u_along_mps2 * direction
    cut = person_module._to_rest(u, velocity, direction, dt_s)
    np.testing.assert_allclose(cut, expected_u * direction, atol=1e-12)
    # Through the leg's filter: the velocity the cut input leaves is never against the walk.
    leg = LegFilter(np.zeros(2), 0.0, FilterParameters())
    leg.x[2:] = velocity
    leg.predict(dt_s, cut, FilterParameters().acceleration_density_m2ps3)
    if speed_mps >= 0.0:
        assert float(leg.velocity @ direction) >= -1e-12
    np.testing.assert_allclose(leg.velocity, velocity + cut * dt_s, atol=1e-12)


def _left_leg_held_decelerating(monkeypatch: pytest.MonkeyPatch, corrected: bool) -> Person:
    """A person whose stage machine holds the left leg in its swing's decelerating half."""
    from estimation.kalman import LegPhase
    from estimation.stage import StageState

    monkeypatch.setattr(
        StageState,
        "phase",
        lambda self, side, time_s: LegPhase.DECELERATING if side == "left" else LegPhase.SUPPORTING,
    )
    return Person(
        1,
        (np.array([0.0, 0.1]), np.array([0.3, -0.1])),
        0.0,
        direction=np.array([1.0, 0.0]),
        parameters=PersonParameters(decelerate_to_rest=corrected),
    )


@pytest.mark.parametrize("corrected", [True, False])
def test_a_measured_leg_taken_for_decelerating_stays_or_goes_back_as_the_seed_writes(
    corrected: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The stage machine dates the left leg's landing late: it holds it in its decelerating
    # half while the foot, measured at the last scan, already stands. The seed's input
    # (-A_ave along the walk) then drives it backwards over the 0.1 s to the next 10 Hz scan;
    # the corrected form stops it at rest. Unseen for a scan, the leg keeps the written input.
    person = _left_leg_held_decelerating(monkeypatch, corrected)
    person._smoothed_velocity = np.array([1.2, 0.0])  # walking, as its legs have said
    start = person.legs["left"].position.copy()
    person.predict(0.1)
    moved = float(person.legs["left"].position[0] - start[0])
    if corrected:
        assert moved == pytest.approx(0.0, abs=1e-12)
        assert person.legs["left"].velocity[0] == pytest.approx(0.0, abs=1e-12)
    else:
        assert moved < -0.01 and person.legs["left"].velocity[0] < -0.1
    before = person.legs["left"].velocity[0]
    person.predict(0.2)  # not measured at 0.1 s: hidden, the input as written either way
    assert person.legs["left"].velocity[0] < before - 0.1


def test_a_person_that_does_not_walk_keeps_the_written_input(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # A person standing on furniture (a wrong birth in a real office log): cut to rest, its
    # legs would sit on the chair's legs for ever; as written they drift off and it is deleted.
    person = _left_leg_held_decelerating(monkeypatch, corrected=True)
    person.predict(0.1)
    assert person.legs["left"].velocity[0] < -0.1


@pytest.mark.parametrize("rate_hz", [7.5, 10.0, 37.5, 75.0])
def test_legs_named_wrong_are_renamed_after_the_same_time_at_any_scan_rate(rate_hz: float) -> None:
    # Walking towards +x (left is +y), the legs named the wrong way round and seen so at every
    # scan: the names are swapped once they have been wrong for 0.26 s — at the first scan
    # 0.26 s after the birth, whatever the rate (counted in scans, it took 2 s at 10 Hz).
    wrong_left, wrong_right = np.array([0.0, -0.08]), np.array([0.3, 0.08])
    person = Person(1, (wrong_left, wrong_right), 0.0, direction=np.array([1.0, 0.0]))
    renamed_at = None
    for k in range(1, int(rate_hz)):
        t = k / rate_hz
        _step(person, t, [_candidate(*wrong_left), _candidate(*wrong_right)])
        if person.legs["left"].position[1] > 0.0:
            renamed_at = t
            break
    assert renamed_at is not None
    assert 0.26 - 1e-9 <= renamed_at < 0.26 + 1.0 / rate_hz
    np.testing.assert_allclose(person.legs["left"].position, wrong_right, atol=0.02)


@pytest.mark.parametrize(("confidence", "at_rest"), [(0.999, True), (None, False)])
def test_a_leg_found_standing_is_at_rest_at_the_scan_that_reports_it(
    monkeypatch: pytest.MonkeyPatch, confidence: float | None, at_rest: bool
) -> None:
    # A leg swinging at 2 m/s along +x, measured at 10 Hz; at the last scan the stage machine
    # reports its landing. Found standing (the change rule's landing, with a confidence), the
    # leg's velocity is brought to rest at that scan; landed by other means (a swing's longest
    # time, the seed's speed dip: no confidence), it keeps its filter's velocity until the next
    # scan's update as a supporting leg.
    import dataclasses

    from estimation.landing import Landing
    from estimation.stage import StageEstimator

    person = Person(1, (np.array([0.0, 0.08]), np.array([0.4, -0.08])), 0.0)
    for k in range(1, 4):
        _step(person, k / 10.0, [_candidate(0.2 * k, 0.08), _candidate(0.4, -0.08)])
    assert person.legs["left"].velocity[0] > 1.0
    update = StageEstimator.update

    def landing_now(self: StageEstimator, time_s: float, *args, **kwargs):  # type: ignore[no-untyped-def]
        state = update(self, time_s, *args, **kwargs)
        landed = Landing(time_s, "left", np.array([0.8, 0.08]), confidence)
        return dataclasses.replace(state, landing=landed)

    monkeypatch.setattr(StageEstimator, "update", landing_now)
    _step(person, 0.4, [_candidate(0.8, 0.08), _candidate(0.4, -0.08)])
    speed = float(np.hypot(*person.legs["left"].velocity))
    assert (speed < 0.5) == at_rest, speed


def test_the_rename_clock_starts_when_a_guessed_pair_is_first_named() -> None:
    # Born from one cluster at t = 0 (names a guess), first seen apart at t = 1 s: from then
    # on a wrong side must last 0.26 s before a rename, not count from the birth.
    person = Person(
        1,
        (np.array([0.0, 0.0]), np.array([0.0, 0.0])),
        0.0,
        direction=np.array([1.0, 0.0]),
        sides_known=False,
    )
    seen = dict.fromkeys(("left", "right"), False)
    apart = {"left": np.array([0.0, 0.08]), "right": np.array([0.3, -0.08])}
    person.legs["left"].x[:2], person.legs["right"].x[:2] = apart["left"], apart["right"]
    assert not person._check_sides(seen, apart, 1.0)  # named as they stand
    assert person.sides_known
    # The next scans the left leg is estimated right of the line.
    person.legs["left"].x[1], person.legs["right"].x[1] = -0.08, 0.08
    assert not person._check_sides(seen, apart, 1.0 + 1 / 75)
    assert not person._check_sides(seen, apart, 1.2)
    assert person._check_sides(seen, apart, 1.27)


@pytest.mark.parametrize(("since_liftoff_s", "startable"), [(0.1, False), (0.3, True)])
def test_the_supporting_leg_does_not_start_while_the_other_is_in_the_first_half_of_its_swing(
    monkeypatch: pytest.MonkeyPatch, since_liftoff_s: float, startable: bool
) -> None:
    # Walking towards +x at 1.3 m/s, the left foot behind: the start hypothesis may give it a
    # candidate ahead — unless the right foot lifted off less than half its swing time
    # (T_i = 0.4 s here) ago: one foot swings at a time, and the candidate ahead is the
    # swinging one passing the standing foot.
    import dataclasses

    from estimation.stage import StageEstimator

    person = Person(
        1,
        (np.array([0.0, 0.1]), np.array([0.3, -0.1])),
        0.0,
        direction=np.array([1.0, 0.0]),
        speed_mps=1.3,
    )
    current = StageEstimator.current

    def right_idling(self: StageEstimator, time_s: float):  # type: ignore[no-untyped-def]
        state = current(self, time_s)
        return dataclasses.replace(
            state, idling="right", liftoff_s=time_s - since_liftoff_s, idle_time_s=0.4
        )

    monkeypatch.setattr(StageEstimator, "current", right_idling)
    person.predict(0.1)
    assert ("left" in person._startable) == startable
