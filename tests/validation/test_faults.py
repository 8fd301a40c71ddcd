"""The fault matrix of the commands' outputs: a careless user's mistakes lose nothing.

Each case checks the exit status, the one-line message and the files left: none, or the
previous ones intact (the same bytes).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from biped.trajectory import GaitTrajectory
from validation.cli import main
from validation.cli.arguments import Outputs

PREVIOUS = b"a user's file, not to be lost"


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str], message: str) -> str:
    """Run ``argv``, check it exits 2 with one line holding ``message``; returns the line."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert message in err, err
    return err


def _files(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


@pytest.fixture
def gait_file(walk: GaitTrajectory, tmp_path: Path) -> Path:
    return walk.save(tmp_path / "w.parquet")


@pytest.fixture
def scan_file(gait_file: Path, tmp_path: Path) -> Path:
    path = tmp_path / "s.mcap"
    assert main(["scan", "--gait", str(gait_file), "-o", str(path)]) == 0
    return path


def test_an_output_that_is_the_input_is_refused(
    gait_file: Path, scan_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    before = _files(tmp_path)
    for argv in (
        ["track", str(scan_file), "-o", str(scan_file)],
        ["track", str(scan_file), "--plot", str(scan_file)],
        ["scan", "--gait", str(gait_file), "-o", str(gait_file), "--force"],
        ["view", str(gait_file), "--html", str(gait_file), "--force"],
    ):
        _refused(argv, capsys, "is the input")
    _refused(
        ["gait", "-o", str(tmp_path / "g.parquet"), "--html", str(tmp_path / "g.parquet")],
        capsys,
        "named for two outputs",
    )
    assert _files(tmp_path) == before


@pytest.mark.parametrize(
    ("command", "existing"),
    [
        (["urdf", "powerbot", "-o", "{dir}/robot.urdf"], "robot.urdf"),
        (["urdf", "human", "-o", "{dir}/h.urdf"], "h.urdf"),
        (["urdf", "human", "-o", "{dir}/h.urdf"], "h_meshes/mine.stl"),  # a user's file inside
        (["gait", "--steps", "2", "-o", "{dir}/g.parquet"], "g.parquet"),
        (["scan", "--gait", "{gait}", "-o", "{dir}/out.mcap"], "out.mcap"),
        (["track", "{scan}", "-o", "{dir}/t.parquet"], "t.parquet"),
        (["track", "{scan}", "-o", "{dir}/t.parquet"], "t.params.toml"),
        (["view", "{gait}", "--html", "{dir}/page.html"], "page.html"),
        (["view", "office", "--html", "{dir}/page.html"], "page.html"),
        (["report", "estimator", "--trials", "1", "-o", "{dir}/rep"], "rep/metrics.json"),
        (["encounter", "-o", "{dir}/enc"], "enc/outcome.json"),
        (["demo", "-o", "{dir}/demo"], "demo/gait.parquet"),
    ],
)
def test_an_existing_output_is_kept_without_force(
    command: list[str],
    existing: str,
    gait_file: Path,
    scan_file: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    folder = tmp_path / "out"
    previous = folder / existing
    previous.parent.mkdir(parents=True, exist_ok=True)
    previous.write_bytes(PREVIOUS)
    argv = [a.format(dir=folder, gait=gait_file, scan=scan_file) for a in command]
    capsys.readouterr()
    _refused(argv, capsys, "exists; add --force to replace it")
    assert _files(folder) == {existing: PREVIOUS}  # nothing written, nothing lost


def test_a_folder_output_that_is_a_file_is_refused_even_with_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    notes = tmp_path / "notes.toml"
    notes.write_bytes(PREVIOUS)
    _refused(["encounter", "-o", str(notes), "--force"], capsys, "is a file, not a folder")
    assert notes.read_bytes() == PREVIOUS


def test_a_pedlab_file_of_another_kind_is_named_for_what_it_is(
    scan_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tracks = tmp_path / "t.parquet"
    assert main(["track", str(scan_file), "-o", str(tracks)]) == 0
    capsys.readouterr()
    for argv in (
        ["view", str(tracks), "--html", str(tmp_path / "v.html")],
        ["scan", "--gait", str(tracks), "-o", str(tmp_path / "s2.mcap")],
    ):
        _refused(argv, capsys, "is not a gait trajectory but a pedlab tracks file")
    assert not (tmp_path / "v.html").exists() and not (tmp_path / "s2.mcap").exists()


def test_force_replaces_an_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "robot.urdf"
    path.write_bytes(PREVIOUS)
    assert main(["urdf", "powerbot", "-o", str(path), "--force"]) == 0
    assert path.read_bytes() != PREVIOUS and b"<robot" in path.read_bytes()


def test_an_output_that_cannot_be_written_stops_the_command_before_it_works(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_bytes(PREVIOUS)  # a folder path through a file: the page cannot be written
    argv = ["gait", "--steps", "2", "-o", str(tmp_path / "ok.parquet")]
    _refused([*argv, "--html", str(blocker / "page.html")], capsys, "is a file, not a folder")
    assert _files(tmp_path) == {"a_file": PREVIOUS}  # no ok.parquet left behind


@pytest.mark.parametrize("failure", [OSError("disk full"), KeyboardInterrupt()])
def test_a_command_that_fails_midway_removes_what_it_made_and_keeps_what_was_there(
    failure: BaseException, tmp_path: Path
) -> None:
    kept, made, folder = tmp_path / "kept.txt", tmp_path / "made.txt", tmp_path / "made"
    kept.write_bytes(PREVIOUS)
    with pytest.raises(type(failure)), Outputs([kept, made], folders=[folder], force=True):
        kept.write_bytes(b"half of the new run")  # replaced with --force: not restorable
        made.write_bytes(b"the first output")
        (folder / "part").mkdir(parents=True)
        raise failure
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept.txt"]


def _children(pid: int) -> list[int]:
    """The processes ``pid`` started (Linux /proc)."""
    found = []
    for task in Path(f"/proc/{pid}/task").glob("*/children"):
        found += [int(c) for c in task.read_text().split()]
    return found


def _alive(pid: int) -> bool:
    stat = Path(f"/proc/{pid}/stat")
    try:
        return stat.read_text().rsplit(")", 1)[1].split()[0] != "Z"  # a zombie is gone
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_a_killed_evaluation_leaves_no_worker_and_resumes_to_the_same_rows(
    how: signal.Signals, tmp_path: Path
) -> None:
    common = ["evaluate", "--trials", "3", "--controllers", "none,speed-only", "--workers", "2"]
    script = str(Path(sys.executable).with_name("pedlab"))
    whole, part = tmp_path / "whole", tmp_path / "part"
    assert main([*common, "-o", str(whole)]) == 0
    parent = subprocess.Popen(
        [script, *common, "-o", str(part)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    journal = part / "journal.jsonl"
    workers: list[int] = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and parent.poll() is None:
        workers = workers if len(workers) >= 2 else _children(parent.pid)
        if len(workers) >= 2 and journal.is_file() and journal.read_text().count("\n") >= 2:
            break  # the header and one finished run
        time.sleep(0.1)
    assert parent.poll() is None and len(workers) >= 2, "the evaluation ended before the kill"
    parent.send_signal(how)
    status = parent.wait(timeout=30)
    assert status == -how if how == signal.SIGKILL else status == 143
    if how == signal.SIGTERM:
        assert parent.stderr is not None
        assert parent.stderr.read().decode().strip().splitlines()[-1].endswith("(SIGTERM)")
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if _alive(w)], "workers outlived their parent by 5 s"
    assert main([*common, "--resume", "-o", str(part)]) == 0
    assert (part / "results.parquet").read_bytes() == (whole / "results.parquet").read_bytes()


@pytest.mark.parametrize("where", [0.15, 0.3, 0.45])
def test_a_flipped_bit_in_an_mcap_chunk_is_one_line_naming_the_file(
    where: float, scan_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import io

    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader

    data = bytearray(scan_file.read_bytes())
    stream = io.BytesIO(bytes(data))
    chunks = []  # (start, end) of each chunk record: what the chunk CRC covers
    start = 8  # after the magic
    for record in StreamReader(stream, emit_chunks=True).records:
        if isinstance(record, Chunk):
            chunks.append((start, stream.tell()))
        start = stream.tell()
    (first, last), *_ = chunks
    data[first + 40 + int(where * (last - first - 40))] ^= 0x10  # inside the compressed records
    damaged = tmp_path / "damaged.mcap"
    damaged.write_bytes(bytes(data))
    _refused(["track", str(damaged), "-o", str(tmp_path / "t.parquet")], capsys, "damaged MCAP")
    assert not (tmp_path / "t.parquet").exists()


def test_every_file_says_which_pedlab_wrote_it(
    gait_file: Path, scan_file: Path, tmp_path: Path
) -> None:
    import json

    import pyarrow.parquet as pq
    from mcap.reader import make_reader

    from common.files import pedlab_version

    version = pedlab_version()
    assert version not in ("", "unknown")
    tracks = tmp_path / "t.parquet"
    assert main(["track", str(scan_file), "-o", str(tracks)]) == 0
    for parquet in (gait_file, tracks):
        assert json.loads(pq.read_schema(parquet).metadata[b"pedlab"])["pedlab_version"] == version
    from estimation.tracker import TrackerParameters

    meta = json.loads(pq.read_schema(tracks).metadata[b"pedlab"])
    assert TrackerParameters.from_toml(meta["parameters"]) == TrackerParameters()
    with scan_file.open("rb") as stream:
        (record,) = [m for m in make_reader(stream).iter_metadata() if m.name == "pedlab"]
    assert record.metadata["pedlab_version"] == version
    assert json.loads(record.metadata["laser_in_base_m"]) == pytest.approx([0.251, 0.0, 0.1])
    assert json.loads(record.metadata["laser_spec"])["rate_hz"] == 75.0
    with scan_file.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    qos = {c.topic: c.metadata.get("offered_qos_profiles", "") for c in summary.channels.values()}
    assert "durability: 1" in qos["/tf_static"]  # latched: transient local
    assert qos["/scan"] == ""


def test_what_varies_between_equal_runs_goes_to_the_folder_run_record(tmp_path: Path) -> None:
    import json

    from validation.datasets.dataset import verify_dataset

    folder = tmp_path / "d"
    argv = ["dataset", "-n", "1", "--seed", "3", "-o", str(folder)]
    assert main(argv) == 0
    assert main([*argv, "--force"]) == 0
    lines = [json.loads(line) for line in (folder / "runs.jsonl").read_text().splitlines()]
    assert [line["command"] for line in lines] == [
        f"pedlab dataset -n 1 --seed 3 -o {folder}",
        f"pedlab dataset -n 1 --seed 3 -o {folder} --force",
    ]
    assert all(line["workers"] == 1 and line["pedlab_version"] for line in lines)
    assert verify_dataset(folder) == []  # the record is no sample file


def _ctrl_c_as_a_terminal_sends_it() -> None:
    """In the child: Ctrl-C's default handling, whatever the test runner inherited.

    A runner started in the background (``nohup``, ``cmd &`` without job control) ignores
    SIGINT, its children inherit that, and Python then installs no KeyboardInterrupt handler:
    the command would not see the Ctrl-C these tests send.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_while_a_swing_is_solved_stops_the_command_and_blames_no_walk(
    tmp_path: Path,
) -> None:
    # Uncached swings keep IPOPT busy for a second each; CasADi turns a Ctrl-C inside it
    # into "NonIpopt_Exception_Thrown", which used to be reported as an impossible walk.
    # The signal is sent 0.4 s after the first swing's solve began, from a cache of its own
    # (a shared one may hold these swings, and the walk would be over before the signal).
    # Wherever the signal lands, the command stops as for Ctrl-C.
    script = str(Path(sys.executable).with_name("pedlab"))
    output = tmp_path / "g.parquet"
    argv = [script, "gait", "--steps", "8", "--step-length", "0.62", "--period", "1.04"]
    process = subprocess.Popen(
        [*argv, "-o", str(output)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own group
        preexec_fn=_ctrl_c_as_a_terminal_sends_it,
        env={**os.environ, "PEDLAB_CACHE_DIR": str(tmp_path / "swings")},
    )
    assert process.stderr is not None
    first = ""
    while not first.startswith("swing: ") and process.poll() is None:  # past any warning
        first = process.stderr.readline()
    assert first.startswith("swing: 0/8"), first
    time.sleep(0.4)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, first + err
    assert err.strip().splitlines()[-1] == "pedlab gait: stopped (Ctrl-C)"
    assert not output.exists()


@pytest.mark.parametrize(
    ("given", "epoch_s"), [("2026-12-16T12:00:00Z", 1797422400.0), ("1797422400.5", 1797422400.5)]
)
def test_scan_stamps_start_at_the_wall_clock_time_asked(
    given: str, epoch_s: float, gait_file: Path, tmp_path: Path
) -> None:
    from robot.log import read_scans

    path = tmp_path / "s.mcap"
    assert main(["scan", "--gait", str(gait_file), "--start-time", given, "-o", str(path)]) == 0
    scans = read_scans(path)
    assert scans[0].scan.stamp_s == pytest.approx(epoch_s, abs=1e-6)
    assert scans[1].scan.stamp_s - scans[0].scan.stamp_s == pytest.approx(1 / 75, abs=1e-6)
    assert main(["track", str(path), "-o", str(tmp_path / "t.parquet")]) == 0


@pytest.mark.parametrize("given", ["yesterday", "-5", "1e12", "nan"])
def test_a_start_time_that_is_no_time_is_one_line(
    given: str, gait_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["scan", "--gait", str(gait_file), "--start-time", given, "-o", str(tmp_path / "s.mcap")]
    _refused(argv, capsys, "--start-time must be")
    assert not (tmp_path / "s.mcap").exists()


def test_solved_swings_live_in_one_folder_not_in_the_outputs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from biped.swing import default_cache_folder

    cache = tmp_path / "cache"
    monkeypatch.setenv("PEDLAB_CACHE_DIR", str(cache))
    assert default_cache_folder() == cache
    folder = tmp_path / "enc"
    assert main(["encounter", "--controller", "none", "--no-replay", "-o", str(folder)]) == 0
    assert not (folder / "swing-cache").exists()
    assert list(cache.glob("*.npz"))
    monkeypatch.delenv("PEDLAB_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_folder() == tmp_path / "xdg" / "pedlab" / "swings"


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
def test_a_killed_dataset_run_leaves_no_worker_and_resumes(tmp_path: Path) -> None:
    from validation.datasets.dataset import verify_dataset

    script = str(Path(sys.executable).with_name("pedlab"))
    folder = tmp_path / "ds"
    common = ["dataset", "-n", "4", "--workers", "2", "-o", str(folder)]
    parent = subprocess.Popen(
        [script, *common], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    workers: list[int] = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and parent.poll() is None:
        workers = workers if len(workers) >= 2 else _children(parent.pid)
        if len(workers) >= 2 and any(folder.glob("samples/*/done.json")):
            break  # a sample finished: the workers are busy with the next ones
        time.sleep(0.1)
    assert parent.poll() is None and len(workers) >= 2, "the dataset ended before the kill"
    parent.kill()
    parent.wait(timeout=30)
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if _alive(w)], "workers outlived their parent by 5 s"
    assert main([*common, "--resume"]) == 0
    assert verify_dataset(folder) == []


def test_ctrl_c_of_a_dataset_run_on_two_workers_is_one_line_and_keeps_finished_samples(
    tmp_path: Path,
) -> None:
    import os

    from validation.datasets.dataset import verify_dataset

    script = str(Path(sys.executable).with_name("pedlab"))
    folder = tmp_path / "ds"
    common = ["dataset", "-n", "4", "--workers", "2", "-o", str(folder)]
    process = subprocess.Popen(
        [script, *common],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=_ctrl_c_as_a_terminal_sends_it,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if any(folder.glob("samples/*/done.json")):
            break
        time.sleep(0.1)
    assert process.poll() is None, "the dataset ended before Ctrl-C"
    os.killpg(process.pid, signal.SIGINT)  # as a terminal sends it: to the whole group
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert err.strip().splitlines()[-1] == "pedlab dataset: stopped (Ctrl-C)"
    assert main([*common, "--resume"]) == 0
    assert verify_dataset(folder) == []


def _help_of(command: list[str], option: str) -> str:
    """The help line of ``option`` in ``pedlab COMMAND --help``, its defaults filled in."""
    import argparse

    from validation.cli import build_parser

    parser, _ = build_parser()
    for word in command[:1]:
        (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        parser = sub.choices[word]
    (action,) = [a for a in parser._actions if option in a.option_strings]
    return str(action.help) % {"default": action.default}


@pytest.mark.parametrize(
    ("command", "option", "value"),
    [
        (["gait"], "--steps", "1"),
        (["gait"], "--step-length", "5"),
        (["gait"], "--period", "9"),
        (["gait"], "--width", "1"),
        (["gait"], "--rate", "5"),
        (["gait"], "--height", "3"),
        (["urdf", "human"], "--mass", "500"),
        (["scan"], "--walkers", "9"),
        (["scan"], "--noise", "5"),
        (["scan"], "--dropout", "1"),
        (["scan"], "--robot-x", "2000"),
        (["scan"], "--robot-yaw", "400"),
        (["scan"], "--robot-speed", "9"),
        (["scan"], "--robot-turn-rate", "999"),
        (["scan"], "--seed", "-1"),
        (["encounter"], "--p-comply", "2"),
        (["encounter"], "--p-right", "-1"),
        (["encounter"], "--noise", "1"),
        (["encounter"], "--walkers", "4"),
        (["encounter"], "--seed", "-1"),
        (["evaluate"], "--trials", "0"),
        (["evaluate"], "--walkers", "0"),
        (["evaluate"], "--workers", "0"),
        (["evaluate"], "--seed", "-1"),
        (["report", "estimator"], "--trials", "0"),
        (["report", "estimator"], "--walkers", "9"),
        (["report", "estimator"], "--crowd-runs", "0"),
        (["report", "estimator"], "--noise", "5"),
        (["report", "estimator"], "--seed", "-1"),
        (["report", "gait"], "--steps", "1"),
        (["report", "gait"], "--speeds", "1.3,5"),
        (["report", "gait"], "--heights", "3"),
        (["report", "gait"], "--trials", "0"),  # every option is checked, used or not
        (["report", "estimator"], "--steps", "1"),
        (["dataset"], "-n", "0"),
        (["dataset"], "--workers", "0"),
        (["dataset"], "--walkers", "9"),
        (["dataset"], "--seed", "-1"),
    ],
)
def test_a_value_out_of_range_names_its_option_and_the_range_its_help_gives(
    command: list[str],
    option: str,
    value: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import re

    output = tmp_path / "out"
    capsys.readouterr()
    argv = [*command, f"{option}={value}", "-o", str(output)]
    message = _refused(argv, capsys, f"error: {option} must be")
    assert not output.exists()
    # The range the message gives is the one --help states.
    (valid,) = re.findall(r"must be (?:an integer )?in ([\[(][^\]\)]*[\])])", message)
    assert valid in _help_of(command, option), (valid, _help_of(command, option))
