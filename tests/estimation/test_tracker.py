"""The tracker end to end on scanned walks: robustness, clutter, order, and its landings."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from biped.trajectory import GaitTrajectory
from estimation.association import (
    CHI2_2DOF_99,
    associate,
    associate_with_stops,
)
from estimation.initiation import Birth, PersonInitiator
from estimation.kalman import LegFilter
from estimation.legs import LegCandidate
from estimation.stage import LandingRule, StageParameters
from estimation.tracker import PedestrianTracker, TimestampError, TrackerParameters
from robot.base import BaseState
from robot.laser import Clutter, LaserSpec, Scan
from robot.survey import scan_walk
from validation.compare.metrics import landing_score

POLES = Clutter(circles=np.array([[2.0, 1.2, 0.03], [2.1, 1.4, 0.03], [3.0, -1.0, 0.02]]))


def _scans(walk: GaitTrajectory, **changes: float) -> list[Scan]:
    spec = LaserSpec.preset("sick-lms200-1deg", **changes)
    return [
        s.scan
        for s in scan_walk(
            walk, spec, BaseState(5.0, 0.0, math.pi), np.random.default_rng(4), clutter=POLES
        )
    ]


def _check_estimates(tracker: PedestrianTracker, scans: list[Scan]) -> int:
    tracked = 0
    for scan in scans:
        estimate = tracker.step(scan)
        if estimate is None:
            continue
        tracked += 1
        for leg in estimate.legs.values():
            assert np.all(np.isfinite(leg.position)) and np.all(np.isfinite(leg.velocity))
            np.testing.assert_allclose(leg.covariance, leg.covariance.T, atol=1e-12)
            assert np.linalg.eigvalsh(leg.covariance).min() > 0
    return tracked


@pytest.mark.parametrize("changes", [{}, {"dropout_probability": 0.3}, {"noise_sigma_m": 0.03}])
def test_tracker_survives_noise_dropout_and_clutter(
    walk: GaitTrajectory, changes: dict[str, float]
) -> None:
    scans = _scans(walk, **changes)
    tracked = _check_estimates(PedestrianTracker(), scans)
    assert tracked > 0.5 * len(scans)


def test_nan_inf_and_empty_scans_do_not_break_a_track(walk: GaitTrajectory) -> None:
    scans = _scans(walk)
    tracker = PedestrianTracker()
    broken = []
    for k, scan in enumerate(scans):
        if 60 <= k < 210:  # 2 s without a leg: every range invalid or missing
            ranges = np.full_like(scan.ranges, np.inf)
            ranges[::7] = np.nan
            ranges[::11] = -np.inf
            scan = Scan(**{**scan.__dict__, "ranges": ranges})
        broken.append(scan)
    gap_end = broken[209].stamp_s
    estimates = []
    for scan in broken:
        estimate = tracker.step(scan)
        estimates.append(estimate)
        if estimate is not None:
            for leg in estimate.legs.values():
                assert np.all(np.isfinite(leg.position))
                assert np.linalg.eigvalsh(leg.covariance).min() > 0
    # The walker is seen again after the blank stretch.
    assert any(
        e is not None and e.time_s > gap_end and not e.legs["left"].hidden for e in estimates
    )
    empty = Scan(
        **{
            **scans[-1].__dict__,
            "stamp_s": scans[-1].stamp_s + 0.1,
            "ranges": np.zeros(0, np.float32),
            "intensities": np.zeros(0, np.float32),
        }
    )
    tracker.step(empty)  # no candidates: the tracker predicts or waits, it does not raise
    assert tracker.candidates == []


def test_static_clutter_never_becomes_a_pedestrian() -> None:
    spec = LaserSpec.preset("sick-lms200-1deg")
    from robot.laser import LaserScanner

    scanner = LaserScanner(spec)
    tracker = PedestrianTracker()
    rng = np.random.default_rng(0)
    for k in range(300):
        scan = scanner.scan(
            (0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=k * spec.scan_time_s, clutter=POLES
        )
        assert tracker.step(scan) is None


def test_scans_out_of_order_are_refused(walk: GaitTrajectory) -> None:
    scans = _scans(walk)
    tracker = PedestrianTracker()
    tracker.step(scans[10])
    with pytest.raises(TimestampError, match="time order"):
        tracker.step(scans[5])


def test_gated_assignment_prefers_the_nearer_candidate_and_leaves_far_ones() -> None:
    legs = {
        "left": LegFilter(np.array([2.0, 0.1]), 0.0),
        "right": LegFilter(np.array([2.0, -0.1]), 0.0),
    }
    near_left = LegCandidate(np.array([2.0, 0.11]), 0.1, np.zeros((1, 2)), False, 0)
    near_right = LegCandidate(np.array([2.01, -0.1]), 0.1, np.zeros((1, 2)), False, 5)
    far = LegCandidate(np.array([4.0, 0.0]), 0.1, np.zeros((1, 2)), False, 9)
    assert associate(legs, [far, near_right, near_left], CHI2_2DOF_99) == {"left": 2, "right": 1}
    assert associate(legs, [far], CHI2_2DOF_99) == {"left": None, "right": None}


def _swinging_leg() -> LegFilter:
    """A leg measured at 3 m/s along +x for 10 scans, then predicted two scans on."""
    dt = 1 / 75
    leg = LegFilter(np.array([0.0, 0.0]), 0.0)
    for k in range(1, 11):
        leg.predict(k * dt)
        leg.update(np.array([3.0 * k * dt, 0.0]))
    leg.predict(11 * dt)
    leg.predict(12 * dt)  # one scan without its measurement
    return leg


def test_a_leg_that_stopped_takes_its_candidate_outside_the_moving_gate() -> None:
    leg = _swinging_leg()
    last = leg.x_post[:2].copy()
    # The foot stopped at its last measurement and its centre stepped back 5 cm (the heel
    # strike's overshoot settling).
    landed = LegCandidate(last - np.array([0.05, 0.0]), 0.1, np.zeros((1, 2)), False, 0)
    assert leg.mahalanobis2(landed.position) > CHI2_2DOF_99  # the moving prediction loses it
    assert associate({"right": leg}, [landed], CHI2_2DOF_99) == {"right": None}
    assignment, stopped = associate_with_stops({"right": leg}, [landed], CHI2_2DOF_99, {"right"})
    assert assignment == {"right": 0} and stopped == {"right"}
    # Only a leg allowed to stop does; a candidate the moving prediction explains is taken
    # as moving.
    assert associate_with_stops({"right": leg}, [landed], CHI2_2DOF_99, set()) == (
        {"right": None},
        set(),
    )
    ahead = LegCandidate(leg.position, 0.1, np.zeros((1, 2)), False, 0)
    assert associate_with_stops({"right": leg}, [ahead], CHI2_2DOF_99, {"right"}) == (
        {"right": 0},
        set(),
    )
    # Taking the hypothesis restarts the filter at rest where the leg was last measured.
    leg.stop(0.3)
    np.testing.assert_allclose(leg.x, [*last, 0.0, 0.0])
    assert np.linalg.eigvalsh(leg.P).min() > 0
    leg.update(landed.position)
    assert float(np.hypot(*leg.velocity)) < 0.5
    assert np.all(np.isfinite(leg.x))


def test_birth_needs_motion_and_names_the_legs_by_the_walking_direction() -> None:
    initiator = PersonInitiator()
    births: list[Birth] = []
    for k in range(150):
        x = 4.0 - 0.02 * k  # walking towards -x, the legs taking turns ahead
        swing = 0.15 * math.sin(2 * math.pi * k / 75)
        pair = [
            LegCandidate(np.array([x + swing, 0.1]), 0.1, np.zeros((1, 2)), False, 0),
            LegCandidate(np.array([x - swing, -0.1]), 0.1, np.zeros((1, 2)), False, 9),
        ]
        births = initiator.update(k / 75, pair)
        if births:
            break
    assert len(births) == 1
    birth = births[0]
    assert birth.left[1] < 0 < birth.right[1]  # walking towards -x, the walker's left is -y
    assert birth.sides_known
    assert birth.direction == pytest.approx([-1.0, 0.0], abs=0.05)


@pytest.mark.parametrize("wall_behind", [False, True])
def test_a_cluster_sliding_where_nothing_was_seen_through_is_not_a_person(
    wall_behind: bool,
) -> None:
    """A dark wall's fragments appearing one after another slide like a walking cluster.

    They slide only over space no beam ever passed (5 m away, beyond
    ``no_return_free_within_m``: a beam there that returned nothing proves nothing); the
    same cluster before a wall is motion.
    """
    from estimation.initiation import InitiationParameters
    from estimation.tracker import MultiPersonTracker
    from robot.laser import LaserScanner

    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=10.0, noise_sigma_m=0.0)
    scanner = LaserScanner(spec)
    rng = np.random.default_rng(0)
    behind = [[[5.6, -3.0], [5.6, 3.0]]] if wall_behind else []

    def confirmed(parameters: TrackerParameters) -> bool:
        tracker = MultiPersonTracker(parameters)
        for k in range(40):  # a 12 cm piece at x = 5 m sliding at 0.6 m/s across the view
            y = -1.2 + 0.06 * k
            piece = [[[5.0, y - 0.06], [5.0, y + 0.06]]]
            clutter = Clutter(segments=np.array(piece + behind, dtype=float))
            scan = scanner.scan((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), rng, stamp_s=0.1 * k,
                                clutter=clutter)  # fmt: skip
            if tracker.step(scan):
                return True
        return False

    assert confirmed(TrackerParameters()) is wall_behind
    # Without the free-space test the fragments would pass for a walker.
    unasked = InitiationParameters(min_free_fraction=0.0)
    assert confirmed(TrackerParameters(initiation=unasked))


@pytest.mark.parametrize(
    ("rule", "floor"),
    [(LandingRule.SPEED, 0.6), (LandingRule.FOOTPRINT, 0.8)],
)
def test_landings_are_found_near_the_true_heel_strikes(
    walk: GaitTrajectory, rule: LandingRule, floor: float
) -> None:
    # Here the seed's rule finds 4 of 5 heel strikes (1 extra), the footprint rule 5 of 5.
    scans = _scans(walk)
    tracker = PedestrianTracker(TrackerParameters(stage=StageParameters(landing_rule=rule)))
    landings = []
    first = None
    for scan in scans:
        estimate = tracker.step(scan)
        if estimate is not None:
            first = first if first is not None else scan.stamp_s
            if estimate.stage.landing is not None:
                landings.append((estimate.stage.landing.time_s, estimate.stage.landing.side))
    assert first is not None
    truth = [(e.time_s, e.side) for e in walk.events_of("heel_strike") if e.time_s > first + 0.5]
    score = landing_score(landings, truth, window_s=0.1)
    assert score.recall >= floor and score.precision >= floor


def test_two_walkers_crossing_keep_their_ids(walk: GaitTrajectory) -> None:
    """Today's walker placed twice: one walks across the other's line of sight to the laser."""
    from biped.model import HumanModel
    from biped.section import LegSectioner
    from estimation.tracker import MultiPersonTracker
    from robot.laser import LaserScanner

    sectioner = LegSectioner(HumanModel.for_subject(walk.height_m, walk.mass_kg))
    spec = LaserSpec.preset("sick-lms200-1deg")
    scanner = LaserScanner(spec)
    t0, t1 = float(walk.time_s[0]), float(walk.time_s[-1])
    mid = walk.configuration_at(0.5 * (t0 + t1))[:2].copy()
    turn = np.array([[0.0, -1.0], [1.0, 0.0]])  # walker B: turned 90° about the crossing

    def placed(points: np.ndarray, which: str) -> np.ndarray:
        return points if which == "A" else (points - mid) @ turn.T + mid

    shift = 0.8  # B is this far ahead in its walk: it crosses first
    sensor = (float(mid[0]) + 3.0, float(mid[1]) - 3.0, 3 * math.pi / 4)
    tracker = MultiPersonTracker()
    rng = np.random.default_rng(1)
    matched: dict[int, list[str]] = {}
    for k in range(math.floor((t1 - t0 - shift) * spec.rate_hz)):
        t = t0 + k * spec.scan_time_s
        segments, bodies = [], {}
        for which, when in (("A", t), ("B", t + shift)):
            q = walk.configuration_at(when)
            sections = sectioner.sections(q, 0.1)
            for side in ("left", "right"):
                s = sections[side].segments
                segments.append(placed(s.reshape(-1, 2), which).reshape(s.shape))
            bodies[which] = placed(q[:2].reshape(1, 2), which)[0]
        scan = scanner.scan(sensor, np.concatenate(segments), rng, stamp_s=t)
        for e in tracker.step(scan):
            nearest = min(bodies, key=lambda w: float(np.hypot(*(e.body_position - bodies[w]))))
            matched.setdefault(e.person_id, []).append(nearest)
    # Each id stays on one walker, and each walker has one id.
    owner = {pid: max(set(w), key=w.count) for pid, w in matched.items() if len(w) >= 20}
    assert sorted(owner.values()) == ["A", "B"]
    for pid, walkers in matched.items():
        if pid in owner:
            assert walkers.count(owner[pid]) >= 0.95 * len(walkers)


def test_a_new_person_starts_where_its_evidence_began_and_has_walked_since(
    walk: GaitTrajectory,
) -> None:
    """A person born from two clusters is replayed through its evidence window.

    The laser sees the walker from the side, from the moment it walks at speed (its first
    step from standing, the filters' walking model does not hold). At its first estimate the
    person's filters already move with the walker, where a person started at that scan would
    stand at rest.
    """
    spec = LaserSpec.preset("sick-lms200-1deg")
    side_on = BaseState(1.5, -3.0, math.pi / 2)
    scans = [s.scan for s in scan_walk(walk, spec, side_on, np.random.default_rng(4))]
    scans = [scan for scan in scans if scan.stamp_s >= 1.5]  # the second stride on
    tracker = PedestrianTracker()
    for scan in scans:
        estimate = tracker.step(scan)
        if estimate is not None:
            break
    assert estimate is not None
    (person,) = tracker.tracker.persons
    assert person.started_s <= estimate.time_s - 0.8 * tracker.parameters.initiation.window_s
    assert person.born_s == estimate.time_s
    assert estimate.body_velocity[0] > 0.3  # walking along +x


def test_a_birth_retrodicts_every_scan_of_its_hypothesis_and_leaves_the_online_rows_alone(
    walk: GaitTrajectory,
) -> None:
    """The walker from standing, seen side-on: its rows go back to where its hypothesis began.

    The evidence is judged over the last second, but the walker's slow first step came
    before it: with ``replay_s`` the retrodicted rows start earlier, cover every scan up to
    the birth (coasting where the hypothesis missed one), and stay on the walker; what the
    tracker reports online is byte for byte what it reports without them.
    """
    import dataclasses

    from estimation.tracker import MultiPersonTracker

    spec = LaserSpec.preset("sick-lms200-1deg", dropout_probability=0.2)
    side_on = BaseState(1.5, -3.0, math.pi / 2)
    scans = [s.scan for s in scan_walk(walk, spec, side_on, np.random.default_rng(4))]
    online, retrodicted = {}, {}
    for replay_s in (3.0, 0.0):
        base = TrackerParameters()
        parameters = dataclasses.replace(
            base, initiation=dataclasses.replace(base.initiation, replay_s=replay_s)
        )
        tracker = MultiPersonTracker(parameters)
        rows, back = [], []
        for scan in scans:
            rows.append([(e.person_id, e.body_position.tobytes()) for e in tracker.step(scan)])
            back += tracker.retrodicted
        online[replay_s], retrodicted[replay_s] = rows, back
    assert online[3.0] == online[0.0]
    born = next(scan.stamp_s for scan, rows in zip(scans, online[3.0], strict=True) if rows)
    times = [e.time_s for e in retrodicted[3.0]]
    # The hypothesis began at the first scans (the walker standing, then starting); without
    # the older scans the rows began with the evidence window.
    assert min(times) <= scans[1].stamp_s
    assert min(times) < min(e.time_s for e in retrodicted[0.0]) - 0.1
    expected = [s.stamp_s for s in scans if min(times) <= s.stamp_s < born]
    assert times == expected  # every scan, in order, none twice
    truth = (walk.ankle_m["left"][:, :2] + walk.ankle_m["right"][:, :2]) / 2
    for row in retrodicted[3.0]:
        k = int(np.argmin(np.abs(walk.time_s - row.time_s)))
        assert np.hypot(*(row.body_position - truth[k])) < 0.5


def test_offline_rows_carry_a_person_back_through_its_standing_start_and_not_onto_a_chair(
    walk: GaitTrajectory,
) -> None:
    """A walker stands for 3 s beside a chair, walks off, and stands at its goal (20 s at 15 Hz).

    Online, walking evidence needs the walk, so the person is confirmed only after it starts.
    Offline, the backward extension gives it the last 2 s of its stand
    (:attr:`~estimation.backward.BackwardParameters.max_still_s`; before, a thing that stood
    is not told from furniture): the measured legs within 0.1 m of their true sections and
    named as the truth names them (the sensor sees the front foot; the other one stands behind
    it), never on the chair's legs (background for the whole log), the online rows untouched
    and the added ones flagged retrodicted.
    """
    from biped.model import HumanModel
    from biped.section import LegSectioner
    from estimation.tracker import MultiPersonTracker
    from robot.laser import LaserScanner

    sectioner = LegSectioner(HumanModel.for_subject(walk.height_m, walk.mass_kg))
    spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=15.0)
    scanner = LaserScanner(spec)
    t0, duration = float(walk.time_s[0]), float(walk.time_s[-1] - walk.time_s[0])
    start = walk.configuration_at(t0)[:2].copy()
    wall = [[start[0] - 3.0, start[1] + 2.0], [start[0] + 6.0, start[1] + 2.0]]
    chair = Clutter(
        circles=np.array(
            [[start[0] + dx, start[1] + dy, 0.02] for dx in (-0.2, 0.2) for dy in (0.5, 0.9)]
        ),
        segments=np.array([wall]),
    )
    sensor = (float(start[0]) + 1.5, float(start[1]) - 3.0, math.pi / 2)
    stand_s, rng = 3.0, np.random.default_rng(7)
    tracker = MultiPersonTracker(offline=True)
    truth, online = [], []
    for k in range(math.floor(20.0 * spec.rate_hz)):
        t = k * spec.scan_time_s
        walked = min(max(0.0, t - stand_s), duration)
        sections = sectioner.sections(walk.configuration_at(t0 + walked), 0.1)
        segments = [sections[side].segments for side in ("left", "right")]
        truth.append({side: s.segments.reshape(-1, 2).mean(axis=0) for side, s in sections.items()})
        scan = scanner.scan(sensor, np.concatenate(segments), rng, stamp_s=t, clutter=chair)
        online.append(tracker.step(scan))
    first_online = min(e.time_s for rows in online for e in rows)
    assert first_online > stand_s  # not confirmed while standing
    offline = tracker.offline_rows()
    for rows, rows_online in zip(offline, online, strict=True):
        assert [e for e in rows if not e.retrodicted] == rows_online
        assert all(e.time_s < first_online for e in rows if e.retrodicted)
    standing = [
        (k, e) for k, rows in enumerate(offline) for e in rows if e.time_s < stand_s and e.seen
    ]
    still_s = tracker.parameters.backward.max_still_s
    # Back from where a foot last stood (its first step's stance: it stands on after the walk
    # starts) no more than max_still_s: 1.5 s of the stand at least, and none before.
    assert len(standing) >= 0.9 * 1.5 * spec.rate_hz
    assert min(e.time_s for _, e in standing) >= stand_s - still_s - 2 * spec.scan_time_s
    named_right = measured = 0
    for k, e in standing:
        for side, leg in e.legs.items():
            assert np.hypot(*(chair.circles[:, :2] - leg.position).T).min() > 0.15  # not a chair
            if leg.hidden:  # behind the other one: somewhere a foot of this person can be
                other = e.legs["left" if side == "right" else "right"].position
                assert float(np.hypot(*(leg.position - other))) <= 1.2
                continue
            measured += 1
            nearest = min(truth[k].values(), key=lambda p: float(np.hypot(*(leg.position - p))))
            assert float(np.hypot(*(leg.position - nearest))) < 0.1
            named_right += float(np.hypot(*(leg.position - truth[k][side]))) < 0.1
    assert named_right >= 0.9 * measured >= 0.9 * len(standing)


def test_offline_rows_give_the_first_heel_strike_the_online_rows_miss(walk: GaitTrajectory) -> None:
    """The walker starts from standing 5 m ahead, and online it misses its first heel strike.

    The person is confirmed at that strike (0.85 s). At 10 Hz the rows carried back land that
    foot within a scan of the truth, on its side, before an online landing of the other foot;
    at 75 Hz, where the supporting foot's jitter lifts it off in reversed time, none is added
    on the wrong foot.
    """
    from estimation.tracker import MultiPersonTracker

    strikes = walk.events_of("heel_strike")
    for rate_hz in (10.0, 75.0):
        spec = LaserSpec.preset("sick-lms200-1deg", rate_hz=rate_hz)
        start = BaseState(5.0, 0.0, math.pi)
        scans = [s.scan for s in scan_walk(walk, spec, start, np.random.default_rng(4))]
        tracker = MultiPersonTracker(offline=True)
        online = [tracker.step(scan) for scan in scans]
        first_online = min(e.time_s for rows in online for e in rows)
        assert first_online >= strikes[0].time_s - 0.01  # the first heel strike is not seen
        added = [
            e.stage.landing
            for rows in tracker.offline_rows()
            for e in rows
            if e.retrodicted and e.stage.landing is not None
        ]
        later = [e.stage.landing for rows in online for e in rows if e.stage.landing]
        sides = [landing.side for landing in sorted(added, key=lambda x: x.time_s)]
        sides += [min(later, key=lambda x: x.time_s).side]
        assert all(a != b for a, b in itertools.pairwise(sides))
        for landing in added:
            (truth,) = [s for s in strikes if abs(s.time_s - landing.time_s) < 0.2]
            assert truth.side == landing.side
            assert abs(truth.time_s - landing.time_s) <= 1.0 / rate_hz
        if rate_hz == 10.0:
            assert len(added) == 1
