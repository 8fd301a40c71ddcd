"""The ``pedlab`` command, run as a user runs it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from biped.trajectory import GaitTrajectory
from validation.cli import main
from validation.run.outcome import OUTCOMES

HEIGHT_TOLERANCE_M = 0.03  # the issue's ±0.03 m
MASS_TOLERANCE_KG = 0.01


def _pedlab(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run the installed console script, as a user would."""
    script = Path(sys.executable).with_name("pedlab")
    return subprocess.run(
        [str(script), *args], cwd=cwd, capture_output=True, text=True, timeout=300, check=False
    )


def test_urdf_human_writes_a_subject_pinocchio_loads(tmp_path: Path) -> None:
    result = _pedlab(
        "urdf", "human", "--height", "1.60", "--mass", "55", "-o", "h.urdf", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    path = tmp_path / "h.urdf"
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    assert sum(inertia.mass for inertia in model.inertias) == pytest.approx(
        55.0, abs=MASS_TOLERANCE_KG
    )
    # Standing height measured independently of pedlab: yourdfpy's scene of the meshes at q = 0.
    scene = yourdfpy.URDF.load(str(path)).scene
    low, high = scene.bounds
    assert high[2] - low[2] == pytest.approx(1.60, abs=HEIGHT_TOLERANCE_M)
    assert np.all(np.isfinite(scene.bounds))


def test_bad_height_exits_with_one_line_naming_it_and_writes_nothing(tmp_path: Path) -> None:
    result = _pedlab("urdf", "human", "--height", "-1", "-o", "h.urdf", cwd=tmp_path)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "height" in lines[0] and "[1.2, 2.2]" in lines[0]
    assert "Traceback" not in result.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["--mass", "200"], "mass"), (["--height", "nan"], "height"), (["--height", "2.5"], "height")],
)
def test_out_of_range_subjects_return_status_2(
    argv: list[str], named: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status = main(["urdf", "human", *argv, "-o", str(tmp_path / "h.urdf")])
    assert status == 2
    assert named in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_view_html_writes_an_offline_page(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["view", "human", "--height", "1.9", "--html", str(tmp_path / "v.html")]) == 0
    assert (tmp_path / "v.html").stat().st_size > 100_000
    assert "v.html" in capsys.readouterr().out


def test_demo_writes_the_models_the_walk_and_the_encounter(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["demo", "-o", str(tmp_path / "demo")]) == 0
    names = sorted(p.name for p in (tmp_path / "demo").iterdir())
    assert names == [
        "encounter",
        "gait.html",
        "gait.parquet",
        "human.html",
        "human.urdf",
        "human_meshes",
    ]
    encounter = tmp_path / "demo" / "encounter"
    for name in ("report.html", "replay.html", "run.parquet", "run.json", "fig9.png"):
        assert (encounter / name).is_file(), name
    assert "guidance in head-on (seed 0):" in capsys.readouterr().out


def test_help_says_what_each_command_writes() -> None:
    result = subprocess.run(
        [str(Path(sys.executable).with_name("pedlab")), "urdf", "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "_meshes" in result.stdout


def test_every_option_that_has_a_default_says_it() -> None:
    import argparse

    from validation.cli import build_parser

    parser, _ = build_parser()
    (commands,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    silent = [
        f"{name} {action.option_strings[-1]}"
        for name, command in commands.choices.items()
        for action in command._actions
        if action.option_strings
        and not isinstance(action, argparse._HelpAction | argparse._StoreTrueAction)
        and "default" not in (action.help or "")
        and not (action.default is None and "write" in (action.help or ""))  # optional outputs
        and "address" not in (action.help or "")  # a scheduler: none unless given
        and "TOML" not in (action.help or "")  # --params: none unless given
    ]
    assert not silent, f"options whose help does not say their default: {silent}"


def test_help_lists_the_valid_names_and_every_writer_takes_force(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from control import CONTROLLERS
    from robot.laser import PRESETS
    from validation.cli.arguments import CONTROLLER_NAMES, SCENARIO_NAMES, SPEC_NAMES
    from validation.run.scenario import SCENARIOS

    assert (
        tuple(PRESETS),
        tuple(CONTROLLERS),
        tuple(SCENARIOS),
    ) == (SPEC_NAMES, CONTROLLER_NAMES, SCENARIO_NAMES)

    monkeypatch.setenv("COLUMNS", "10000")  # no wrapping inside "speed-only"

    def help_of(*command: str) -> str:
        with pytest.raises(SystemExit):
            main([*command, "--help"])
        return " ".join(capsys.readouterr().out.split())  # argparse wraps the lines

    for command in (["scan"], ["report", "estimator"], ["dataset"]):
        assert all(name in help_of(*command) for name in SPEC_NAMES), command
    for command in ("encounter", "evaluate"):
        text = help_of(command)
        assert all(name in text for name in CONTROLLER_NAMES + SCENARIO_NAMES), command
        assert "%%" not in text
    for command in ("urdf", "view", "gait", "track", "scan", "report", "dataset", "demo"):
        assert "--force" in help_of(command), command
    assert "--force" in help_of("encounter") and "--force" in help_of("evaluate")


def test_gait_writes_a_trajectory_and_an_animated_page(tmp_path: Path) -> None:
    result = _pedlab(
        "gait", "--steps", "4", "--step-length", "0.6", "--period", "1.1",
        "-o", "g.parquet", "--html", "g.html", cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    walk = GaitTrajectory.load(tmp_path / "g.parquet")
    assert len(walk.events_of("heel_strike")) == 4
    assert walk.gait.step_length_m == pytest.approx(0.6)
    assert (tmp_path / "g.html").stat().st_size > 100_000
    assert "swing" in result.stderr  # the progress report


def test_impossible_gait_exits_with_one_line_reason_and_no_file(tmp_path: Path) -> None:
    result = _pedlab(
        "gait", "--step-length", "2.0", "--period", "1.0", "-o", "g.parquet", cwd=tmp_path
    )
    assert result.returncode != 0
    errors = [line for line in result.stderr.splitlines() if "error" in line]
    assert len(errors) == 1
    assert "no swing found" in errors[0] and "IPOPT" in errors[0]
    assert "Traceback" not in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_view_replays_a_gait_file_as_a_page(walk: GaitTrajectory, tmp_path: Path) -> None:
    source = walk.save(tmp_path / "w.parquet")
    assert main(["view", str(source), "--html", str(tmp_path / "w.html")]) == 0
    assert (tmp_path / "w.html").stat().st_size > 100_000


def test_view_refuses_a_target_that_is_neither(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["view", str(tmp_path / "missing.parquet")]) == 2
    assert "view target must be" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["encounter", "--scene", "kitchen"], "scene must be one of corridor, empty, office"),
        (["encounter", "--scene", "office", "--walkers", "4"], "walkers"),
        (["evaluate", "--trials", "2", "--walkers", "0"], "walkers"),
        (["encounter", "--noise", "-1"], "--noise must be in [0, 0.2] m"),
        (["encounter", "--noise", "nan"], "--noise must be in [0, 0.2] m"),
        (["scan", "--robot-x", "1e9"], "--robot-x must be in [-1000, 1000] m"),
    ],
)
def test_an_unknown_scene_too_many_walkers_or_a_bad_noise_is_one_line_and_no_file(
    argv: list[str], named: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*argv, "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert named in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_view_writes_a_scene_page(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", "office", "--html", str(tmp_path / "office.html")]) == 0
    assert (tmp_path / "office.html").stat().st_size > 100_000
    assert main(["view", str(tmp_path / "nowhere.toml")]) == 2
    assert "no file" in capsys.readouterr().err


def test_urdf_powerbot_writes_the_robot(tmp_path: Path) -> None:
    result = _pedlab("urdf", "powerbot", "-o", "pb.urdf", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    model = pin.buildModelFromUrdf(str(tmp_path / "pb.urdf"))
    assert sum(inertia.mass for inertia in model.inertias) == pytest.approx(120.0, abs=5.0)


def test_scan_writes_an_mcap_of_the_walk(
    walk: GaitTrajectory, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from robot.log import read_scans

    source = walk.save(tmp_path / "w.parquet")
    assert (
        main(["scan", "--gait", str(source), "--noise", "0.01", "-o", str(tmp_path / "s.mcap")])
        == 0
    )
    scans = read_scans(tmp_path / "s.mcap")
    duration = walk.time_s[-1] - walk.time_s[0]
    assert len(scans) == int(duration * 75.0 + 1e-9)
    assert scans[0].scan.sensor_pose[0] == pytest.approx(5.0 - 0.251)
    assert "scans of 181 beams" in capsys.readouterr().out


def test_scan_with_an_unknown_preset_lists_the_presets(
    walk: GaitTrajectory, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = walk.save(tmp_path / "w.parquet")
    assert (
        main(["scan", "--gait", str(source), "--spec", "lms100", "-o", str(tmp_path / "s.mcap")])
        == 2
    )
    assert "sick-lms200-1deg" in capsys.readouterr().err
    assert not (tmp_path / "s.mcap").exists()


def test_urdf_powerbot_without_output_writes_powerbot_urdf(tmp_path: Path) -> None:
    result = _pedlab("urdf", "powerbot", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["powerbot.urdf"]


def test_an_output_that_is_a_folder_is_one_line_and_writes_nothing(tmp_path: Path) -> None:
    (tmp_path / "adir").mkdir()
    result = _pedlab("urdf", "human", "-o", "adir", cwd=tmp_path)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "folder" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir"]


def test_written_files_follow_the_umask_not_owner_only(tmp_path: Path) -> None:
    import os

    umask = os.umask(0)
    os.umask(umask)
    path = tmp_path / "h.urdf"
    assert main(["urdf", "human", "-o", str(path)]) == 0
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask
    assert (tmp_path / "h_meshes").stat().st_mode & 0o777 == 0o777 & ~umask


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["--robot-x", "nan"], "--robot-x"), (["--robot-speed", "50"], "--robot-speed")],
)
def test_scan_refuses_impossible_robot_motion(
    walk: GaitTrajectory,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    argv: list[str],
    named: str,
) -> None:
    source = walk.save(tmp_path / "w.parquet")
    assert main(["scan", "--gait", str(source), *argv, "-o", str(tmp_path / "s.mcap")]) == 2
    assert named in capsys.readouterr().err
    assert not (tmp_path / "s.mcap").exists()


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["--trials", "0"], "trials must be an integer in [1, 10000]"), (["--spec", "lms"], "lms")],
)
def test_report_refuses_bad_trials_and_specs_before_any_walk(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], named: str
) -> None:
    assert main(["report", "estimator", *argv, "-o", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert named in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "r").exists()


def test_gait_step_length_error_names_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["gait", "--step-length", "3", "-o", str(tmp_path / "g.parquet")]) == 2
    assert "--step-length must be in (0, 2.5] m, got 3 m" in capsys.readouterr().err


@pytest.mark.parametrize("rule", ["speed", "footprint", "change"])
def test_track_on_a_scan_log_finds_the_walks_landings(
    walk: GaitTrajectory, tmp_path: Path, rule: str
) -> None:
    import pyarrow.parquet as pq

    from validation.compare.metrics import landing_score

    source = walk.save(tmp_path / "w.parquet")
    assert main(["scan", "--gait", str(source), "-o", str(tmp_path / "s.mcap")]) == 0
    command = ["track", str(tmp_path / "s.mcap"), "-o", str(tmp_path / "t.parquet")]
    assert main([*command, "--landing-rule", rule]) == 0
    table = pq.read_table(tmp_path / "t.parquet").to_pydict()
    assert {"t_s", "left_x_m", "right_vy_mps", "stage", "landing_side"} <= set(table)
    landings = [
        (t, side)
        for t, side in zip(table["landing_t_s"], table["landing_side"], strict=True)
        if side
    ]
    start = table["t_s"][0] + 0.5
    truth = [(e.time_s, e.side) for e in walk.events_of("heel_strike") if e.time_s > start]
    # The window is ± 100 ms. The footprint rule meets it here (3 of the 4 heel
    # strikes, and 3 more reports, since the stance heel rises through the plane: the accuracy
    # report's 0.86 / 0.79 over 50 walkers); the seed's rule dates landings up to ~130 ms off
    # the heel strike on this walk, so it is checked within ± 200 ms.
    if rule == "footprint":
        score = landing_score(landings, truth, window_s=0.1)
        assert score.recall >= 0.75 and score.precision >= 0.5
    elif rule == "change":
        score = landing_score(landings, truth, window_s=0.1)
        assert score.recall >= 0.75 and score.precision >= 0.75
        # The ankles through the cut model: near the walk's, and never farther from the
        # leg's centre than the table's largest offset.
        import numpy as np

        from estimation.cut import CutModel

        model = CutModel.load()
        largest = max(float(np.abs(t[..., :2]).max()) for t in (model.stance, model.swing))
        for side in ("left", "right"):
            ankle = np.column_stack([table[f"{side}_ankle_x_m"], table[f"{side}_ankle_y_m"]])
            centre = np.column_stack([table[f"{side}_x_m"], table[f"{side}_y_m"]])
            assert np.all(np.hypot(*(ankle - centre).T) <= np.sqrt(2) * largest + 1e-9)
            true = np.column_stack(
                [np.interp(table["t_s"], walk.time_s, walk.ankle_m[side][:, k]) for k in (0, 1)]
            )
            assert np.median(np.hypot(*(ankle - true).T)) < 0.05
        assert main([*command, "--laser-height", "0.6", "--force"]) == 2
    else:
        score = landing_score(landings, truth, window_s=0.2)
        assert score.recall >= 0.6 and score.precision >= 0.5


def test_report_estimator_writes_the_page_the_plots_and_the_metrics(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    # With a real log: every landing rule's cadence check on it, in the same report.
    log = Path(__file__).parents[1] / "data" / "real-logs" / "positive_4.bag"
    command = ["report", "estimator", "--trials", "1", "-o", str(tmp_path / "r")]
    missing = [*command, "--real-log", str(tmp_path / "none.bag")]
    assert main(missing) == 2  # checked before any walk is made
    assert "--real-log: no such file or folder" in capsys.readouterr().err
    assert main([*command, "--rates", "75,200"]) == 2
    assert "--rates must be in [5, 100] Hz, each, got 200" in capsys.readouterr().err
    # And at half the laser's rate: the same walk scanned again, every variant tracked.
    assert main([*command, "--real-log", f"{log}:right_scan", "--rates", "75,37.5"]) == 0
    names = sorted(p.name for p in (tmp_path / "r").iterdir())
    assert names == [
        "accuracy.png",
        "fig4_leg_paths.png",
        "metrics.json",
        "rates.png",
        "report.html",
        "timeline.png",
    ]
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert set(metrics["variants"]) == {
        "seed eq. 13",
        "consistent A_ave",
        "constant velocity",
        "footprint landing rule",
        "change landing rule",
    }
    assert metrics["trials"][0]["stride_m"] == pytest.approx(0.7)
    html = (tmp_path / "r" / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 4
    assert list(metrics["rates"]) == ["75", "37.5"] and "At other scan rates" in html
    # The laser's own rate is the main runs' figures.
    for name, figures in metrics["rates"]["75"].items():
        for key, value in figures.items():
            assert value == pytest.approx(metrics["variants"][name][key], nan_ok=True)
    assert metrics["rates"]["37.5"]["change landing rule"]["tracked_fraction"] > 0.5
    rows = metrics["real_logs"]
    assert [row["rule"] for row in rows] == ["speed", "footprint", "change"]
    assert all(row["log"] == "positive_4.bag" and row["steps"] > 0 for row in rows)
    assert "Real logs: landings per step" in html
    assert "positive_4.bag · change:" in capsys.readouterr().out


def test_scan_and_track_work_with_no_arguments(tmp_path: Path) -> None:
    scan = _pedlab("scan", cwd=tmp_path)
    assert scan.returncode == 0, scan.stderr
    track = _pedlab("track", cwd=tmp_path)
    assert track.returncode == 0, track.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "scans.gait.parquet",  # the walk made for the scan: its ground truth
        "scans.mcap",
        "tracks.params.toml",
        "tracks.parquet",
    ]
    assert "landings" in track.stdout
    truth = GaitTrajectory.load(tmp_path / "scans.gait.parquet")
    assert len(truth.events_of("heel_strike")) >= 6
    from estimation.tracker import TrackerParameters

    written = (tmp_path / "tracks.params.toml").read_text()
    assert TrackerParameters.from_toml(written) == TrackerParameters()


def test_encounter_prints_the_outcome_and_writes_the_report(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "run"
    status = main(["encounter", "--controller", "none", "--no-replay", "-o", str(folder)])
    assert status == 0
    out = capsys.readouterr().out
    assert out.startswith("none in head-on (seed 0): ")
    assert "minimum separation" in out and "real time" in out and "nan" not in out
    assert "outcome.json" in out and "run.parquet" in out and "report.html" in out
    outcome = json.loads((folder / "outcome.json").read_text())
    assert outcome["controller"] == "none" and outcome["outcome"] in OUTCOMES
    html = (folder / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 3
    assert not (folder / "replay.html").exists()
    assert main(["view", str(folder), "--html", str(tmp_path / "replay.html")]) == 0
    assert "<script" in (tmp_path / "replay.html").read_text()
    # Again into the same folder: refused without --force; with it no replay of an earlier
    # run is left beside the new one.
    (folder / "replay.html").write_text("an earlier run's replay")
    before = (folder / "outcome.json").read_bytes()
    again = ["encounter", "--controller", "none", "--no-replay", "-o", str(folder)]
    assert main(again) == 2
    assert "exists; add --force" in capsys.readouterr().err
    assert (folder / "outcome.json").read_bytes() == before
    assert main([*again, "--force"]) == 0
    assert not (folder / "replay.html").exists()


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--controller", "magic"], "guidance"),
        (["--scenario", "moon"], "head-on"),
        (["--p-comply", "1.5"], "--p-comply must be in [0, 1], got 1.5"),
    ],
)
def test_encounter_refuses_unknown_names_and_values_in_one_line(
    argv: list[str], named: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["encounter", *argv, "-o", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and named in err
    assert not (tmp_path / "run").exists()


def test_view_refuses_a_folder_without_an_encounter(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["view", str(tmp_path)]) == 2
    assert "run.json" in capsys.readouterr().err


def test_scan_writes_a_crowd_in_a_scene_that_track_reads(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "crowd.mcap"
    argv = ["scan", "--scene", "office", "--walkers", "2", "--spec", "hokuyo-urg-04lx"]
    assert main([*argv, "--robot-speed", "0.2", "--odometry-noise", "-o", str(log)]) == 0
    assert "2 walkers (office routes)" in capsys.readouterr().out
    tracks = tmp_path / "crowd.parquet"
    assert main(["track", str(log), "-o", str(tracks)]) == 0
    out = capsys.readouterr().out
    assert "fixed frame 'odom'" in out
    persons = int(out.split(" persons over")[0].rsplit(": ", 1)[1])
    assert persons >= 2
    # A scene file a user wrote is scanned too; bad scenes and walker counts are refused.
    scene = tmp_path / "room.toml"
    scene.write_text("[[wall]]\nstart = [3.0, -2.0]\nend = [3.0, 2.0]\n")
    assert main(["scan", "--scene", str(scene), "-o", str(tmp_path / "room.mcap")]) == 0
    for bad, named in ((["--scene", "kitchen"], "--scene"), (["--walkers", "9"], "walkers")):
        assert main(["scan", *bad, "-o", str(tmp_path / "bad.mcap")]) == 2
        assert named in capsys.readouterr().err
    assert not (tmp_path / "bad.mcap").exists()


def test_report_adds_the_crowd_section_with_a_scene(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "report"
    argv = ["report", "estimator", "--trials", "1", "--scene", "office", "--walkers", "2"]
    argv += ["--crowd-runs", "1", "--crowd-specs", "hokuyo-urg-04lx", "-o", str(out)]
    assert main(argv) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    results = metrics["crowd"]["results"]["hokuyo-urg-04lx"]
    assert set(results) == {"robot still", "robot driving, odometry noise"}
    assert all(0.0 < r["mota"] <= 1.0 and r["runs"] == 1 for r in results.values())
    assert "Many walkers: 2 in the office scene" in (out / "report.html").read_text()
    assert (out / "crowd_hokuyo-urg-04lx_still.png").stat().st_size > 10_000
    assert "hokuyo-urg-04lx · robot still: MOTA" in capsys.readouterr().out
    # Without a scene or walkers the report is the per-leg one alone.
    plain = tmp_path / "plain"
    assert main(["report", "estimator", "--trials", "1", "-o", str(plain)]) == 0
    assert "crowd" not in json.loads((plain / "metrics.json").read_text())
    assert main([*argv[:6], "--walkers", "7", "-o", str(tmp_path / "bad")]) == 2
    assert not (tmp_path / "bad").exists()


def test_encounter_oracle_delay_error_names_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    command = ["encounter", "--estimator", "oracle", "--oracle-delay", "2", "-o", str(tmp_path)]
    assert main(command) == 2
    assert "--oracle-delay must be in [0, 1] s, got 2 s" in capsys.readouterr().err
