"""The closed loop: determinism, what the estimator sees, contact geometry, the record on disk."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import shapely

from biped.model import HumanModel
from biped.section import LegSectioner
from biped.swing import SwingCache
from control import Command, Controller, Situation, make_controller
from estimation import PedestrianEstimate
from estimation.tracker import MultiPersonTracker, nearest_person
from robot.base import BaseState
from robot.laser import Scan
from robot.model import PowerBot
from validation.run.outcome import encounter_outcome
from validation.run.scenario import scenario
from validation.run.simulation import (
    RECORD_SCHEMA_VERSION,
    EncounterRecord,
    footprint_separation,
    load_record,
    run_encounter,
)
from world import Box, Scene

SHORT = dataclasses.replace(scenario("head-on"), timeout_s=3.0)
"""The seed's experiment cut to 3 s: the approach and the first decisions."""


def test_the_same_seed_gives_the_same_run_byte_for_byte(swing_cache: SwingCache) -> None:
    a = run_encounter(SHORT, "guidance", seed=3, cache=swing_cache)
    b = run_encounter(SHORT, "guidance", seed=3, cache=SwingCache())  # a cold cache too
    for name in ("robot", "command", "q", "ranges", "estimate_position", "separation_m"):
        assert np.asarray(getattr(a, name)).tobytes() == np.asarray(getattr(b, name)).tobytes()
    assert a.decisions == b.decisions
    c = run_encounter(SHORT, "guidance", seed=4, cache=swing_cache)
    assert a.ranges.tobytes() != c.ranges.tobytes()  # another seed, other sensor noise


class _Spy(Controller):
    """Goes straight at cruise speed, remembering what it was shown."""

    name = "spy"

    def __init__(self) -> None:
        super().__init__()
        self.seen: list[Situation] = []

    def _command(self, situation: Situation) -> Command:
        self.seen.append(situation)
        return Command(self.cruise.speed_mps, 0.0)


def test_the_controller_sees_the_tracker_and_the_robot_only(
    swing_cache: SwingCache, monkeypatch: pytest.MonkeyPatch
) -> None:
    seen_by_tracker: list[Scan] = []
    returned: list[list[PedestrianEstimate]] = []

    class Recording(MultiPersonTracker):
        def step(self, scan: Scan) -> list[PedestrianEstimate]:
            seen_by_tracker.append(scan)
            returned.append(super().step(scan))
            return returned[-1]

    monkeypatch.setattr("validation.run.simulation.MultiPersonTracker", Recording)
    spy = _Spy()
    record = run_encounter(SHORT, spy, seed=0, cache=swing_cache)
    assert len(spy.seen) == len(record.time_s) == len(returned)
    fields = {f.name for f in dataclasses.fields(spy.seen[0])}
    assert fields == {"time_s", "robot", "goal_xy", "pedestrian", "persons", "obstacles"}
    # What the controller got is exactly what the tracker returned, scan by scan: every
    # person, the one nearest the sensor as the one-person view...
    for situation, estimates, scan in zip(spy.seen, returned, seen_by_tracker, strict=True):
        assert len(situation.persons) == len(estimates)
        assert all(a is b for a, b in zip(situation.persons, estimates, strict=True))
        assert situation.pedestrian is nearest_person(estimates, scan.sensor_pose[:2])
    assert any(returned), "the tracker never found the pedestrian"
    # ... and the tracker got scans only: the recorded ranges, from the laser's pose.
    assert all(isinstance(scan, Scan) for scan in seen_by_tracker)
    np.testing.assert_array_equal(np.array([s.ranges for s in seen_by_tracker]), record.ranges)
    # The estimate is the tracker's, not the truth: it differs from the true sections.
    k = int(np.nonzero(np.isfinite(record.estimate_position[:, 0, 0]))[0][-1])
    assert np.nanmax(np.abs(record.estimate_position[k] - record.section_centroid[k])) > 1e-4


def test_a_robot_that_drives_into_the_walker_collides_and_the_run_stops(
    swing_cache: SwingCache,
) -> None:
    fast = dataclasses.replace(SHORT, timeout_s=6.0)
    pedestrian = dataclasses.replace(fast.pedestrian, model="seed", reaction_distance_m=0.5)
    blind = dataclasses.replace(fast, pedestrian=pedestrian)  # the seed's walker, 0.5 m: blind
    record = run_encounter(blind, make_controller("none"), seed=0, cache=swing_cache)
    assert record.end == "collision"
    assert record.separation_m[-1] == 0.0
    assert np.all(record.separation_m[:-1] > 0.0)


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.0])
def test_footprint_separation_matches_shapely(human: HumanModel, yaw: float) -> None:
    bot = PowerBot.load()
    sectioner = LegSectioner(human)
    sections = sectioner.sections(human.neutral_configuration())
    legs = shapely.union_all(
        [shapely.Polygon(loop) for s in sections.values() for loop in s.polygons()]
    )
    rng = np.random.default_rng(7)
    for _ in range(40):
        x, y = rng.uniform(-1.2, 1.2, size=2)
        base = BaseState(float(x), float(y), yaw)
        ours = footprint_separation(bot.footprint_m, base, sections)
        footprint = shapely.Polygon(bot.footprint_in_world(x, y, yaw))
        reference = footprint.distance(legs)
        if reference < 2.0:
            # Outline end points against exact polygons: within a segment's length (mm).
            assert ours == pytest.approx(reference, abs=2e-3)
        else:
            assert ours <= reference + 1e-9
        assert (ours == 0.0) == footprint.intersects(legs)


def test_a_robot_corner_inside_a_leg_is_contact(human: HumanModel) -> None:
    bot = PowerBot.load()
    sections = LegSectioner(human).sections(human.neutral_configuration())
    centroid = sections["left"].centroid
    corner = bot.footprint_m[0]
    base = BaseState(float(centroid[0] - corner[0]), float(centroid[1] - corner[1]), 0.0)
    assert footprint_separation(bot.footprint_m, base, sections) == 0.0


def test_a_run_saves_and_loads(encounter: EncounterRecord, tmp_path: Path) -> None:
    run, info = encounter.save(tmp_path / "run")
    assert run.name == "run.parquet" and info.name == "run.json"
    assert not [p for p in (tmp_path / "run").iterdir() if p.name.startswith(".")]
    loaded = load_record(tmp_path / "run")
    for name in ("time_s", "robot", "q", "ranges", "estimate_hidden", "separation_m"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(encounter, name))
    assert loaded.decisions == encounter.decisions
    assert loaded.control_events == encounter.control_events
    assert loaded.estimated_landings == encounter.estimated_landings
    assert loaded.scenario == encounter.scenario and loaded.end == encounter.end
    assert loaded.wall_s == encounter.wall_s and loaded.timings == encounter.timings


def test_a_record_is_strict_json_and_its_nulls_load_as_nan(
    encounter: EncounterRecord, tmp_path: Path
) -> None:
    first = dataclasses.replace(encounter.decisions[0], cue_mps=float("nan"), offset_m=np.inf)
    record = dataclasses.replace(
        encounter, decisions=[first, *encounter.decisions[1:]], wall_s=float("nan")
    )
    record.save(tmp_path)
    for name in ("run.json", "timing.json"):  # NaN and Infinity, which strict parsers refuse
        text = (tmp_path / name).read_text()
        assert "NaN" not in text and "Infinity" not in text, name
        json.loads(text)
    loaded = load_record(tmp_path)
    assert np.isnan(loaded.decisions[0].cue_mps) and np.isnan(loaded.decisions[0].offset_m)
    assert loaded.decisions[1:] == encounter.decisions[1:] and np.isnan(loaded.wall_s)


def test_two_equal_runs_save_equal_files_but_for_their_wall_clock(
    swing_cache: SwingCache, tmp_path: Path
) -> None:
    a = run_encounter(SHORT, "guidance", seed=3, cache=swing_cache)
    b = run_encounter(SHORT, "guidance", seed=3, cache=swing_cache)
    a.save(tmp_path / "a")
    b.save(tmp_path / "b")
    for name in ("run.parquet", "run.json"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    clock = json.loads((tmp_path / "a" / "timing.json").read_text())
    assert clock["wall_s"] == a.wall_s > 0


def test_a_record_of_another_schema_is_refused(encounter: EncounterRecord, tmp_path: Path) -> None:
    encounter.save(tmp_path)
    info = tmp_path / "run.json"
    text = info.read_text()
    old = f'"schema_version": {RECORD_SCHEMA_VERSION}'
    assert old in text
    info.write_text(text.replace(old, '"schema_version": 99'))
    with pytest.raises(ValueError, match="schema version 99"):
        load_record(tmp_path)


def test_the_turn_starts_at_the_scan_that_reports_a_landing(encounter: EncounterRecord) -> None:
    turns = [e for e in encounter.control_events if e.kind == "turn_start"]
    assert turns, "guidance never turned in the seed's experiment"
    reported = {round(r, 9) for _, _, r in encounter.estimated_landings}
    for turn in turns:
        assert round(turn.time_s, 9) in reported


def test_an_office_run_records_the_scene_and_every_walker(
    office_encounter: EncounterRecord, swing_cache: SwingCache, tmp_path: Path
) -> None:
    record = office_encounter
    n, nq = record.q.shape
    assert record.others_q.shape == (n, 2, nq)
    assert record.others_centroid.shape == (n, 2, 2, 2)
    assert [w["route"] for w in record.others] == ["crossing ahead", "overtaking the robot"]
    assert record.scene.name == "office" and len(record.scene.items) > 15
    # The walkers beside the pedestrian were in view and kept off the robot and the furniture.
    assert np.all(np.isfinite(record.others_separation_m))
    assert 0.0 < record.scene_separation_m.min() < 2.0
    # What the record says of the scene is the preset's geometry, to the bit.
    np.testing.assert_array_equal(record.scene.segments, Scene.preset("office").segments)
    record.save(tmp_path)
    loaded = load_record(tmp_path)
    for name in ("others_q", "others_centroid", "others_separation_m", "scene_separation_m"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(record, name))
    assert loaded.others == record.others
    # (A scene file holds its items kind by kind: the same items, in another order.)
    np.testing.assert_array_equal(
        np.sort(loaded.scene.circles, axis=0), np.sort(record.scene.circles, axis=0)
    )
    # The same seed walks the same walkers: the crowd's stream is the run's own.
    again = run_encounter(record.scenario, "none", seed=1, cache=swing_cache)
    assert again.others == record.others
    np.testing.assert_array_equal(again.others_q, record.others_q[: len(again.others_q)])


def test_a_run_file_names_every_entry_and_says_where_it_came_from(
    office_encounter: EncounterRecord, tmp_path: Path
) -> None:
    import pyarrow.parquet as pq

    record = office_encounter
    record.save(tmp_path)
    table = pq.read_table(tmp_path / "run.parquet")
    # One list column, the beams (as a LaserScan holds them); every other entry has its name.
    lists = [f.name for f in table.schema if str(f.type).startswith("list")]
    assert lists == ["ranges_m"]
    assert b"angle_increment_rad" in table.schema.field("ranges_m").metadata[b"entries"]
    nq = record.q.shape[1]
    # The pedestrian's q in the columns of a gait file; walker 3's right foot, its own columns.
    np.testing.assert_array_equal(table.column("q_trunk_qw").to_numpy(), record.q[:, 6])
    np.testing.assert_array_equal(
        table.column("walker_3_section_right_y_m").to_numpy(), record.others_centroid[:, 1, 1, 1]
    )
    np.testing.assert_array_equal(
        table.column("estimate_left_hidden").to_numpy(), record.estimate_hidden[:, 0]
    )
    provenance = json.loads(table.schema.metadata[b"pedlab"])
    assert provenance["pedlab_version"] and provenance["frame"] == "world"
    assert provenance["laser"] == dataclasses.asdict(record.scenario.laser_spec())
    assert table.num_columns == 5 + 1 + 1 + 5 + 2 + 3 + nq + 4 + 4 + 2 + 2 * (nq + 4)


def test_a_robot_that_drives_into_furniture_stops_there(
    swing_cache: SwingCache, tmp_path: Path
) -> None:
    path = tmp_path / "box.toml"
    Scene("box", (Box((1.4, 0.0), (0.4, 0.4)),)).save(path)
    boxed = scenario("head-on", scene=str(path), timeout_s=5.0)
    record = run_encounter(boxed, "none", seed=0, cache=swing_cache)
    assert record.end == "furniture"
    assert record.scene_separation_m[-1] == 0.0 and np.all(record.scene_separation_m[:-1] > 0)
    # The front of the footprint is where it touched: 1.2 m less its reach ahead.
    front = float(record.footprint_m[:, 0].max())
    assert record.robot[-1, 0] + front == pytest.approx(1.2, abs=0.01)
    outcome = encounter_outcome(record)
    assert outcome.outcome == "furniture" and outcome.furniture_collision
    assert not outcome.success and not outcome.collision
    assert outcome.collided_with == "furniture" and outcome.scene == str(path)


def test_a_scenario_refuses_an_unknown_scene_and_too_many_walkers() -> None:
    with pytest.raises(ValueError, match="scene must be one of corridor, empty, office"):
        scenario("head-on", scene="kitchen")
    with pytest.raises(ValueError, match=r"walkers.*\[1, 3\]"):
        scenario("head-on", scene="office", walkers=4)
