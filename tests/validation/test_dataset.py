"""Gait datasets: reproducible bytes, safe on disk, resumable, verifiable."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from validation.datasets.dataset import (
    DatasetExists,
    UnknownSchema,
    generate_dataset,
    load,
    sample_parameters,
    verify_dataset,
)

COUNT = 3


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("ds") / "one"
    generate_dataset(root, COUNT, seed=5, workers=1, formats=("parquet", "mcap"))
    return root


def _hashes(root: Path) -> dict[str, str]:
    files = json.loads((root / "manifest.json").read_text())["files"]
    return {name: record["sha256"] for name, record in files.items()}


def test_the_same_seed_gives_the_same_files_whatever_the_workers(
    dataset: Path, tmp_path: Path
) -> None:
    other = tmp_path / "two"
    generate_dataset(other, COUNT, seed=5, workers=2, formats=("parquet", "mcap"))
    assert _hashes(other) == _hashes(dataset)
    assert len(_hashes(dataset)) == COUNT * 4  # params, gait, scans.parquet, scans.mcap


def test_manifest_records_the_generation(dataset: Path) -> None:
    manifest = json.loads((dataset / "manifest.json").read_text())
    assert manifest["schema_version"] == 1 and manifest["seed"] == 5
    assert manifest["generation"]["n"] == COUNT
    assert manifest["pedlab_version"]
    assert verify_dataset(dataset) == []


def test_samples_load_as_typed_ground_truth_and_tables(dataset: Path) -> None:
    samples = load(dataset)
    assert [s.parameters.index for s in samples] == list(range(COUNT))
    for sample in samples:
        assert sample.scans is not None and sample.scans.num_rows > 100
        assert {"ranges_m", "sensor_x_m", "stage"} <= set(sample.scans.column_names)
        assert len(sample.gait.events_of("heel_strike")) == sample.parameters.steps


def test_an_existing_dataset_is_not_overwritten_without_force(dataset: Path) -> None:
    with pytest.raises(DatasetExists, match="--force"):
        generate_dataset(dataset, COUNT, seed=5)


def test_verify_names_a_truncated_and_a_bit_flipped_file(dataset: Path, tmp_path: Path) -> None:
    import shutil

    copy = tmp_path / "damaged"
    shutil.copytree(dataset, copy)
    gait = copy / "samples" / "000001" / "gait.parquet"
    gait.write_bytes(gait.read_bytes()[:-100])
    scans = copy / "samples" / "000002" / "scans.mcap"
    data = bytearray(scans.read_bytes())
    data[len(data) // 2] ^= 0x01
    scans.write_bytes(bytes(data))
    problems = verify_dataset(copy)
    assert len(problems) == 2
    assert any("000001/gait.parquet" in p for p in problems)
    assert any("000002/scans.mcap" in p for p in problems)
    result = subprocess.run(
        [str(Path(sys.executable).with_name("pedlab")), "dataset", "verify", str(copy)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 1 and "000001/gait.parquet" in result.stderr


def test_an_unknown_schema_is_refused_with_what_to_do(dataset: Path, tmp_path: Path) -> None:
    import shutil

    copy = tmp_path / "old"
    shutil.copytree(dataset, copy)
    manifest = json.loads((copy / "manifest.json").read_text())
    manifest["schema_version"] = 99
    (copy / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(UnknownSchema, match="regenerate"):
        verify_dataset(copy)


def test_a_killed_run_resumes_to_the_same_bytes(dataset: Path, tmp_path: Path) -> None:
    root = tmp_path / "killed"
    command = [
        str(Path(sys.executable).with_name("pedlab")), "dataset", "-n", str(COUNT), "--seed", "5",
        "--formats", "parquet,mcap", "-o", str(root),
    ]  # fmt: skip
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (root / "samples" / "000000" / "done.json").exists():
        time.sleep(0.05)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert not (root / "manifest.json").exists()  # killed before the end
    resumed = subprocess.run([*command, "--resume"], capture_output=True, text=True, check=False)
    assert resumed.returncode == 0, resumed.stderr
    assert verify_dataset(root) == []
    assert _hashes(root) == _hashes(dataset)


def test_a_resumed_sample_starts_from_an_empty_folder(dataset: Path, tmp_path: Path) -> None:
    # A worker terminated mid-write leaves its temporary file (and any file before done.json):
    # the resume writes the sample again, and nothing of the stopped attempt stays.
    import shutil

    root = tmp_path / "stopped"
    shutil.copytree(dataset, root)
    (root / "manifest.json").unlink()
    sample = root / "samples" / "000001"
    (sample / "done.json").unlink()
    (sample / ".params.json.n5w4ozfb").write_text('{"ind')
    (sample / "scans.parquet").write_bytes(b"PAR1")
    generate_dataset(root, COUNT, seed=5, workers=1, formats=("parquet", "mcap"), resume=True)
    assert verify_dataset(root) == []
    assert _hashes(root) == _hashes(dataset)


def test_sample_parameters_are_reproducible_and_plausible() -> None:
    a = [sample_parameters(i, np.random.default_rng(i), "sick-lms200-1deg") for i in range(20)]
    b = [sample_parameters(i, np.random.default_rng(i), "sick-lms200-1deg") for i in range(20)]
    assert a == b
    for p in a:
        assert 1.5 <= p.height_m <= 2.0 and 0.7 <= p.speed_mps <= 1.9
        assert p.robot in ("static", "approaching", "crossing")


def test_a_dask_cluster_gives_the_same_files(dataset: Path, tmp_path: Path) -> None:
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        generate_dataset(
            tmp_path / "dask",
            COUNT,
            seed=5,
            formats=("parquet", "mcap"),
            scheduler=cluster.scheduler_address,
        )
    assert _hashes(tmp_path / "dask") == _hashes(dataset)


def test_resume_refuses_a_different_request(dataset: Path, tmp_path: Path) -> None:
    import shutil

    from validation.datasets.dataset import DatasetError

    copy = tmp_path / "again"
    shutil.copytree(dataset, copy)
    with pytest.raises(DatasetError, match="--resume must ask the same"):
        generate_dataset(copy, COUNT, seed=6, formats=("parquet", "mcap"), resume=True)


def test_every_beam_is_labelled_with_what_it_hit(dataset: Path) -> None:
    """The labels agree with the returns and with the per-leg beam counts."""
    for sample in load(dataset):
        table = sample.scans
        assert table is not None
        labels = table.column("beam_label").to_pylist()
        ranges = table.column("ranges_m").to_pylist()
        left = table.column("beams_on_left").to_pylist()
        right = table.column("beams_on_right").to_pylist()
        for label, measured, n_left, n_right in zip(labels, ranges, left, right, strict=True):
            label = np.array(label)
            assert len(label) == len(measured)
            assert set(np.unique(label)) <= {-1, 0, 1, 2, 3}
            assert (label == 0).sum() == n_left and (label == 1).sum() == n_right
            # Nothing hit gives no return: inf, or NaN where the beam dropped out.
            assert not np.isfinite(np.array(measured, dtype=float)[label == -1]).any()
        if sample.parameters.poles:
            assert any(2 in row for row in labels)  # the poles are furniture


def test_a_crowd_sample_labels_every_beam_with_its_walker_leg_or_item(tmp_path: Path) -> None:
    from robot.base import BaseState
    from robot.laser import LaserSpec
    from robot.model import PowerBot
    from robot.survey import laser_pose
    from world import Scene

    root = tmp_path / "crowd"
    generate_dataset(root, 1, seed=2, spec="hokuyo-urg-04lx", scene="office", walkers=2)
    assert verify_dataset(root) == []
    generation = json.loads((root / "generation.json").read_text())
    assert generation["scene"] == "office" and generation["walkers"] == 2
    (sample,) = load(root)
    assert len(sample.walkers) == 2 and [p["route"] for p in sample.placements] == [
        "crossing",
        "overtaken",
    ]
    scans = sample.scans.to_pydict()
    scene = Scene.from_toml(sample.folder / "scene.toml")
    angles = LaserSpec.preset("hokuyo-urg-04lx").angles_rad
    robot = PowerBot.load()
    checked = {"leg": 0}
    gaps: list[np.ndarray] = []
    sigma = sample.parameters.noise_sigma_m
    for k in range(len(scans["t_s"])):
        label = np.array(scans["beam_label"][k])
        person = np.array(scans["beam_person"][k])
        item = np.array(scans["beam_item"][k])
        assert np.array_equal(label >= 0, (person >= 0) | (item >= 0))
        assert np.array_equal(np.isin(label, (0, 1)), person >= 0)
        # Where each labelled beam hit, from the true base: on the item it names, or within a
        # leg's reach of the walker it names (independent of the caster's bookkeeping).
        ranges = np.array(scans["ranges_m"][k], dtype=float)
        ranges = np.where(np.isfinite(ranges), ranges, np.nan)
        base = BaseState(*(scans[f"true_base_{c}"][k] for c in ("x_m", "y_m", "yaw_rad")))
        *laser, yaw = laser_pose(base, robot)
        bearing = yaw + angles
        with np.errstate(invalid="ignore"):
            hits = np.column_stack(
                [laser[0] + ranges * np.cos(bearing), laser[1] + ranges * np.sin(bearing)]
            )
        on_item = (item >= 0) & np.isfinite(ranges)
        for index in np.unique(item[on_item]):
            named = Scene("one", (scene.items[index],))  # the item scene.toml lists there
            gaps.append(named.distance(hits[on_item & (item == index)]))
            assert np.median(gaps[-1]) < 4 * sigma + 0.01
        centres = np.column_stack([scans["walker_x_m"][k], scans["walker_y_m"][k]])
        on_leg = (person >= 0) & np.isfinite(ranges)
        if on_leg.any():
            reach = np.hypot(*(hits[on_leg] - centres[person[on_leg]]).T)
            assert np.max(reach) < 0.6  # a foot is within a stride's half of the ankles' middle
            checked["leg"] += int(on_leg.sum())
    every = np.concatenate(gaps)
    assert checked["leg"] > 100 and len(every) > 1000
    assert np.median(every) < sigma  # |N(0, σ)| has its median at 0.67 σ
    # The file says what it is: every list column what its entries are, and its provenance.
    schema = sample.scans.schema
    lists = [f for f in schema if str(f.type).startswith("list")]
    assert len(lists) == 10 and all(b"entries" in (f.metadata or {}) for f in lists)
    assert b"walker j" in schema.field("walker_x_m").metadata[b"entries"]
    provenance = json.loads(schema.metadata[b"pedlab"])
    assert provenance["laser"] == dataclasses.asdict(
        LaserSpec.preset("hokuyo-urg-04lx", noise_sigma_m=sigma, dropout_probability=0.0)
    ) | {"dropout_probability": sample.parameters.dropout_probability}
    assert provenance["pedlab_version"] and "odom" in provenance["frames"]["sensor_*, base_*"]


def test_verify_names_an_added_file_and_an_edited_sample_count(
    dataset: Path, tmp_path: Path
) -> None:
    import shutil

    copy = tmp_path / "edited"
    shutil.copytree(dataset, copy)
    (copy / "samples" / "000001" / "notes.txt").write_text("mine")
    manifest = json.loads((copy / "manifest.json").read_text())
    manifest["samples"] = COUNT + 1
    (copy / "manifest.json").write_text(json.dumps(manifest))
    problems = verify_dataset(copy)
    assert len(problems) == 2, problems
    assert any(p.startswith("samples/000001/notes.txt: not in the manifest") for p in problems)
    assert any(f"says {COUNT + 1} samples" in p for p in problems)


@pytest.mark.parametrize(("text", "named"), [("", "not a JSON manifest"), ("[]", "got list")])
def test_a_broken_manifest_is_one_line_naming_the_file(
    text: str, named: str, dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    from validation.cli import main

    copy = tmp_path / "broken"
    shutil.copytree(dataset, copy)
    (copy / "manifest.json").write_text(text)
    assert main(["dataset", "verify", str(copy)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and named in err and "manifest.json" in err


@pytest.mark.parametrize("argv", [["--seed", "-1"], ["--scheduler", "localhost"]])
def test_a_run_refused_at_its_start_leaves_no_folder(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from validation.cli import main

    folder = tmp_path / "ds"
    assert main(["dataset", "-n", "1", *argv, "-o", str(folder)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert not folder.exists()
    assert main(["dataset", "-n", "1", "-o", str(folder)]) == 0  # and the next run is not refused


def test_a_second_run_on_a_folder_being_written_is_refused(tmp_path: Path) -> None:
    import fcntl

    from validation.errors import DatasetError

    folder = tmp_path / "busy"
    folder.mkdir()
    with open(folder / ".lock", "w") as held:  # as a running pedlab holds it
        held.write("pedlab (pid 12345)\n")
        held.flush()
        fcntl.flock(held.fileno(), fcntl.LOCK_EX)
        with pytest.raises(DatasetError, match=r"being written by pedlab \(pid 12345\)"):
            generate_dataset(folder, 1, force=True)
    assert sorted(p.name for p in folder.iterdir()) == [".lock"]  # nothing else written
