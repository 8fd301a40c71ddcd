"""The whole-body walk: feet that stay put, a steady rhythm, ground truth that saves and loads."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from biped.errors import GaitInfeasible
from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.section import LegSectioner
from biped.swing import SwingCache, SwingSolution
from biped.trajectory import Q_COLUMNS, GaitTrajectory
from biped.walk import LiveWalk, Step, Walker

DRIFT_TOLERANCE_M = 2e-3  # the issue: stance foot drift < 2 mm
RHYTHM_TOLERANCE = 0.02  # heel strikes every half period ± 2 %


def _toe_positions(human: HumanModel, walk: GaitTrajectory, side: str) -> np.ndarray:
    """The toe tip of the sole (where the foot rolls in terminal stance), by pinocchio FK."""
    import pinocchio as pin

    from biped.swing import SegmentParameters

    toe = np.array([SegmentParameters.from_human(human).toe_m, 0.0, 0.0])
    data = human.model.createData()
    frame = human.frame_id(f"{side}_sole")
    rows = []
    for q in walk.q:
        pin.framesForwardKinematics(human.model, data, q)
        placement = data.oMf[frame]
        rows.append(placement.rotation @ toe + placement.translation)
    return np.array(rows)


def test_stance_foot_does_not_slide(human: HumanModel, walk: GaitTrajectory) -> None:
    """The toe stays put through single support: flat, then the heel rising about it."""
    for swing_side, stance_side in (("right", "left"), ("left", "right")):
        soles = _toe_positions(human, walk, stance_side)
        for off, strike in zip(
            walk.events_of("toe_off", swing_side),
            walk.events_of("heel_strike", swing_side),
            strict=True,
        ):
            during = (walk.time_s >= off.time_s) & (walk.time_s <= strike.time_s)
            drift = np.ptp(soles[during], axis=0)
            assert drift.max() < DRIFT_TOLERANCE_M
            assert np.abs(soles[during, 2]).max() < DRIFT_TOLERANCE_M


def test_heel_strikes_come_every_half_period(
    walk: GaitTrajectory, normal_gait: GaitParameters
) -> None:
    strikes = np.array([e.time_s for e in walk.events_of("heel_strike")])
    intervals = np.diff(strikes)
    np.testing.assert_allclose(intervals, normal_gait.period_s / 2, rtol=RHYTHM_TOLERANCE)


def test_stance_is_55_to_65_percent_of_the_cycle(
    walk: GaitTrajectory, normal_gait: GaitParameters
) -> None:
    for side in ("left", "right"):
        strikes = walk.events_of("heel_strike", side)
        offs = walk.events_of("toe_off", side)
        for strike in strikes:
            later = [o.time_s for o in offs if o.time_s > strike.time_s]
            if later:
                stance = (later[0] - strike.time_s) / normal_gait.period_s
                assert 0.55 <= stance <= 0.65


def test_events_alternate_starting_with_the_right_foot(walk: GaitTrajectory) -> None:
    offs = walk.events_of("toe_off")
    assert [e.side for e in offs] == ["right", "left"] * (len(offs) // 2)
    times = [e.time_s for e in walk.events]
    assert times == sorted(times)
    assert walk.time_s[0] == 0.0 and walk.rate_hz == pytest.approx(100.0)


def test_swing_foot_clears_the_floor_in_mid_swing(human: HumanModel, walk: GaitTrajectory) -> None:
    """Heel and toe of the sole (the OCP's foot points) in the middle 60 % of steady swings."""
    heel, toe = human.segment_lengths_m()["foot"] * 0.23, human.segment_lengths_m()["foot"] * 0.77
    for side in ("left", "right"):
        offs, strikes = walk.events_of("toe_off", side)[1:], walk.events_of("heel_strike", side)[1:]
        for off, strike in zip(offs, strikes, strict=False):
            duration = strike.time_s - off.time_s
            middle = (walk.time_s > off.time_s + 0.2 * duration) & (
                walk.time_s < strike.time_s - 0.2 * duration
            )
            lows = []
            for q in walk.q[middle]:
                sole = human.transform_frame_to_world(q, f"{side}_sole")
                points = sole[:3, :3] @ np.array([[-heel, 0, 0], [toe, 0, 0]]).T + sole[:3, 3:4]
                lows.append(points[2].min())
            assert min(lows) > 0.005


def test_ground_truth_saves_and_loads_with_units_in_column_names(
    walk: GaitTrajectory, tmp_path: Path
) -> None:
    path = walk.save(tmp_path / "walk.parquet")
    loaded = GaitTrajectory.load(path)
    np.testing.assert_array_equal(loaded.q, walk.q)
    np.testing.assert_array_equal(loaded.stage, walk.stage)
    assert loaded.events == walk.events
    assert loaded.gait == walk.gait
    columns = loaded.to_table().column_names
    assert "ankle_left_x_m" in columns and "section_right_y_m" in columns
    assert set(Q_COLUMNS) <= set(columns)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk.parquet"]


def test_loading_another_schema_version_is_refused(walk: GaitTrajectory, tmp_path: Path) -> None:
    import json

    import pyarrow.parquet as pq

    table = walk.to_table()
    metadata = json.loads(table.schema.metadata[b"pedlab"])
    metadata["schema_version"] = 99
    pq.write_table(
        table.replace_schema_metadata({"pedlab": json.dumps(metadata)}), tmp_path / "old.parquet"
    )
    with pytest.raises(ValueError, match="schema version 99"):
        GaitTrajectory.load(tmp_path / "old.parquet")


def test_sections_at_laser_height_follow_the_ankles(walk: GaitTrajectory) -> None:
    for side in ("left", "right"):
        centroid, ankle = walk.section_centroid_m[side], walk.ankle_m[side]
        seen = ~np.isnan(centroid[:, 0])
        assert seen.mean() > 0.6  # the plane misses the leg only while the foot is lifted high
        assert np.abs(centroid[seen] - ankle[seen, :2]).max() < 0.15


def test_plan_changes_at_a_landing_move_the_feet(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> None:
    walker = Walker(human, normal_gait, cache=swing_cache)
    plan = walker.straight_plan(5)
    landings: list[tuple[int, float]] = []

    def dodge(index: int, time_s: float) -> list[Step] | None:
        landings.append((index, time_s))
        if index == 1:  # after the second landing, shift the walking line 0.2 m to the left
            return [Step(s.length_m, s.width_m, lateral_shift_m=0.1) for s in plan[2:4]] + [plan[4]]
        return None

    walk = walker.walk(plan, on_landing=dodge)
    assert [index for index, _ in landings] == [0, 1, 2, 3, 4]
    strikes = [e.time_s for e in walk.events_of("heel_strike")]
    np.testing.assert_allclose([t for _, t in landings], strikes, atol=1e-9)
    final_y = (walk.ankle_m["left"][-1, 1] + walk.ankle_m["right"][-1, 1]) / 2
    assert final_y == pytest.approx(0.2, abs=0.03)


def test_same_plan_gives_identical_bytes(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> None:
    a = Walker(human, normal_gait, cache=swing_cache).walk(3)
    b = Walker(human, normal_gait, cache=SwingCache()).walk(3)
    assert a.q.tobytes() == b.q.tobytes()


@pytest.mark.parametrize(("stride_m", "period_s"), [(0.7, 1.2), (0.4, 1.4)])
def test_the_seeds_fig4_strides_walk(
    human: HumanModel, stride_m: float, period_s: float, swing_cache: SwingCache
) -> None:
    gait = GaitParameters(stride_m=stride_m, period_s=period_s)
    walk = Walker(human, gait, cache=swing_cache).walk(4)
    progress = walk.ankle_m["left"][-1, 0]
    assert progress == pytest.approx(stride_m * 1.5, rel=0.1)  # 4 steps: ½ + 1 + 1 + ½
    assert len(walk.events_of("heel_strike")) == 4


def test_invalid_walker_settings_are_refused(
    human: HumanModel, normal_gait: GaitParameters
) -> None:
    with pytest.raises(ValueError, match="rate_hz"):
        Walker(human, normal_gait, rate_hz=10.0)
    with pytest.raises(ValueError, match="lateral_shift_m"):
        Step(0.7, lateral_shift_m=2.0)


def test_configuration_between_samples_interpolates(walk: GaitTrajectory) -> None:
    k = 120
    middle = walk.configuration_at(0.5 * (walk.time_s[k] + walk.time_s[k + 1]))
    np.testing.assert_allclose(middle[7:], 0.5 * (walk.q[k, 7:] + walk.q[k + 1, 7:]))
    assert np.linalg.norm(middle[3:7]) == pytest.approx(1.0)
    np.testing.assert_array_equal(walk.configuration_at(-1.0), walk.q[0])
    np.testing.assert_array_equal(walk.configuration_at(1e6), walk.q[-1])


def test_heel_strikes_and_toe_offs_happen_in_the_motion_when_the_events_say(
    human: HumanModel, walk: GaitTrajectory
) -> None:
    """Events are scheduled by the plan; the whole-body motion must agree with them."""
    foot = human.segment_lengths_m()["foot"]
    points = np.array([[-0.23 * foot, 0.0, 0.0], [0.77 * foot, 0.0, 0.0]]).T  # heel, toe
    for side in ("left", "right"):
        heights = []
        for q in walk.q:
            sole = human.transform_frame_to_world(q, f"{side}_sole")
            heights.append((sole[:3, :3] @ points + sole[:3, 3:4])[2])
        heel_z, toe_z = np.array(heights).T
        for event in walk.events_of("heel_strike", side):
            k = int(np.argmin(np.abs(walk.time_s - event.time_s)))
            assert heel_z[k] < 2e-3  # the heel is on the floor at heel strike
            assert heel_z[max(k - 5, 0)] > heel_z[k] + 2e-3  # and came down to it
        for event in walk.events_of("toe_off", side):
            k = int(np.argmin(np.abs(walk.time_s - event.time_s)))
            assert toe_z[k] < 2e-3  # the toe is on the floor at toe-off
            assert toe_z[min(k + 10, len(toe_z) - 1)] > toe_z[k] + 5e-3  # and leaves it


def _live(walker: Walker, plan: list[Step], times: np.ndarray, **placement: object) -> np.ndarray:
    """Sample a LiveWalk at ``times``, deciding the plan's next step at each landing."""
    live = LiveWalk(walker, plan[0], **placement)  # type: ignore[arg-type]
    rows, taken = [], 1
    for t in times:
        if live.awaiting_step(float(t)):
            live.plan(plan[taken] if taken < len(plan) else None, time_s=float(t))
            taken += 1
        rows.append(live.configuration(float(t)))
    return np.array(rows)


def test_a_live_walk_decided_step_by_step_equals_the_planned_walk(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> None:
    plan = [Step(0.35), Step(0.7, lateral_shift_m=0.1), Step(0.7, heading_change_rad=0.2)]
    plan.append(Step(0.35))
    walker = Walker(human, normal_gait, cache=swing_cache)
    planned = walker.walk(plan)
    live = _live(walker, plan, planned.time_s)
    # The same targets and the same warm-started IK; only the last sample past the end is held.
    np.testing.assert_allclose(live[:-1], planned.q[:-1], atol=1e-9)
    np.testing.assert_allclose(live[-1], planned.q[-1], atol=1e-5)


def test_a_live_walk_placed_in_the_world_is_the_same_walk_moved_rigidly(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> None:
    plan = [Step(0.35), Step(0.7), Step(0.35)]
    walker = Walker(human, normal_gait, cache=swing_cache)
    times = np.arange(0.0, 2.0, 0.05)
    local = _live(walker, plan, times)
    origin, yaw = np.array([5.0, 0.3]), math.pi - 0.2
    world = _live(walker, plan, times, origin_xy=tuple(origin), heading_rad=yaw)
    sectioner = LegSectioner(human)
    c, s = math.cos(yaw), math.sin(yaw)
    rotation = np.array([[c, -s], [s, c]])
    for q_local, q_world in zip(local[::5], world[::5], strict=True):
        np.testing.assert_allclose(q_world[7:], q_local[7:], atol=1e-9)  # the joints
        for side in ("left", "right"):
            a = sectioner.sections(q_local)[side]
            b = sectioner.sections(q_world)[side]
            if a.is_empty:
                assert b.is_empty
                continue
            np.testing.assert_allclose(b.centroid, rotation @ a.centroid + origin, atol=1e-9)
            assert b.area_m2 == pytest.approx(a.area_m2, abs=1e-12)


def test_a_live_walk_takes_a_new_step_only_at_a_landing(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> None:
    walker = Walker(human, normal_gait, cache=swing_cache)
    live = LiveWalk(walker, Step(0.35))
    landing = live.planned_until_s
    live.configuration(landing - 0.1)
    with pytest.raises(ValueError, match="only at a landing"):
        live.plan(Step(0.7), time_s=landing - 0.1)
    assert live.awaiting_step(landing)
    live.plan(None, time_s=landing)
    assert live.stopped and not live.awaiting_step(landing + 5.0)
    with pytest.raises(ValueError, match="stopped"):
        live.plan(Step(0.7), time_s=landing + 5.0)
    live.configuration(landing + 1.0)
    with pytest.raises(ValueError, match="must not go back"):
        live.configuration(landing)


class _NoShortSwings(Walker):
    """A walker that finds no swing to a step shorter than 0.3 m (as IPOPT may not)."""

    def solve_swing(self, step_from_m: float, step_to_m: float) -> SwingSolution:
        if step_to_m < 0.3:
            raise GaitInfeasible("Infeasible_Problem_Detected", f"a step of {step_to_m} m")
        return super().solve_swing(step_from_m, step_to_m)


def test_a_step_with_no_swing_is_replaced_by_its_first_alternative_that_has_one(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> None:
    walker = _NoShortSwings(human, normal_gait, cache=swing_cache)
    live = LiveWalk(walker, Step(0.35))
    landing = live.planned_until_s
    live.configuration(landing)
    turned = [Step(length, heading_change_rad=0.2) for length in (0.1, 0.2, 0.4, 0.7)]
    live.plan(turned[0], time_s=landing, alternatives=turned[1:])
    assert live.steps[-1] == turned[2]  # the first with a swing
    assert live.walking_heading_rad == pytest.approx(0.2)  # turned once, not once per try
    # With no alternative that has one, the error, and the walk as it was.
    landing = live.planned_until_s
    live.configuration(landing)
    with pytest.raises(GaitInfeasible, match=r"0\.2 m"):
        live.plan(turned[0], time_s=landing, alternatives=turned[1:2])
    assert len(live.steps) == 2 and live.awaiting_step(landing)
    live.plan(Step(0.7), time_s=landing)
    assert live.walking_heading_rad == pytest.approx(0.2)
    swing = live.foot_placements()[-1]
    direction = swing[1] - live.foot_placements()[-3][1]  # the same foot, a stride on
    assert math.atan2(direction[1], direction[0]) == pytest.approx(0.2, abs=0.05)


def test_a_live_swing_is_steered_once_at_its_toe_off(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> None:
    walker = Walker(human, normal_gait, cache=swing_cache)
    live = LiveWalk(walker, Step(0.35))
    toe_off = live.next_toe_off_s
    live.configuration(toe_off - 0.05)
    assert not live.can_steer(toe_off - 0.05)
    with pytest.raises(ValueError, match="toe-off"):
        live.steer(-0.1, time_s=toe_off - 0.05)
    assert live.can_steer(toe_off)
    before = live.foot_placements()[-1][1].copy()
    live.steer(-0.1, time_s=toe_off)  # the right foot, outwards (to the right, -y)
    after = live.foot_placements()[-1][1]
    np.testing.assert_allclose(after - before, [0.0, -0.1], atol=1e-12)
    assert live.steps[-1].lateral_shift_m == pytest.approx(-0.1)
    with pytest.raises(ValueError, match="once"):
        live.steer(0.1, time_s=toe_off)
    # The foot lands where it was steered to ...
    landing = live.planned_until_s
    q = live.configuration(landing)
    sole = human.frame_positions(q, ["right_sole"])["right_sole"]
    np.testing.assert_allclose(sole[:2], after, atol=5e-3)  # heel strike: the foot is pitched
    # ... and the next step stands on it: the next swing's stance and the double support's
    # right-sole target are the steered placement.
    live.plan(Step(0.7), time_s=landing)
    assert live.swings[-1].stance_pose.xy == pytest.approx(after, abs=1e-12)
    q = live.configuration(landing + 0.5 * walker.gait.double_support_time_s)
    sole = human.frame_positions(q, ["right_sole"])["right_sole"]
    np.testing.assert_allclose(sole[:2], after, atol=5e-3)  # rolling flat about its heel


def test_push_off_fields_scale_with_the_step_and_skip_the_first(
    normal_gait: GaitParameters,
) -> None:
    from biped.walk import PushOff

    push_off = PushOff()
    length = normal_gait.step_length_m
    assert push_off.spec_fields(0.0, length / 2, length) == {}  # from standing: the plain OCP
    full = push_off.spec_fields(length, length, length)
    half = push_off.spec_fields(length, length / 2, length)
    assert full["heel_rise_rad"] == pytest.approx(math.radians(19.0))
    assert half["heel_rise_rad"] == pytest.approx(math.radians(9.5))
    assert full["toe_off_knee_rad"] == pytest.approx(math.radians(40.0))
    with pytest.raises(ValueError, match="knee_max_deg"):
        PushOff(knee_max_deg=10.0)


def test_a_swing_the_push_off_cannot_make_falls_back_to_the_plain_ocp(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> None:
    """A knee bound below the toe-off knee any swing needs: the plain OCP, not an error."""
    from biped.walk import PushOff

    walker = Walker(human, normal_gait, cache=swing_cache)
    walker.push_off = PushOff(knee_max_deg=30.0)
    length = normal_gait.step_length_m
    solution = walker.solve_swing(length, length)
    assert solution.spec.heel_rise_rad == 0.0
    assert solution.spec.toe_off_knee_rad is None
    assert solution.q[:, 2].max() > math.radians(30.0)
