"""The Monte Carlo comparison: shared seeds, the same table on processes and on Dask."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from common.files import strict_json
from validation.compare.evaluation import evaluate, sample_encounters, summarise_outcomes
from validation.reports.evaluation import format_table, write_evaluation_report

CONTROLLERS = ("guidance", "none")


def _text(rows: list[dict[str, object]]) -> str:
    """The rows as text (so that NaN equals NaN)."""
    return json.dumps(rows, sort_keys=True)


@pytest.fixture(scope="module")
def rows(swing_folder: str) -> list[dict[str, object]]:
    rows, timings = evaluate(2, CONTROLLERS, seed=11, workers=1, cache_dir=swing_folder)
    assert [(t["trial"], t["controller"]) for t in timings] == [
        (r["trial"], r["controller"]) for r in rows
    ]
    return rows


def test_every_controller_meets_the_same_trials() -> None:
    trials = sample_encounters(4, seed=11)
    again = sample_encounters(4, seed=11)
    assert trials == again
    assert len({t[0].height_m for t in trials}) == 4  # the walkers differ between trials


def test_rows_come_per_trial_and_controller_with_shared_seeds(
    rows: list[dict[str, object]],
) -> None:
    assert [(r["trial"], r["controller"]) for r in rows] == [
        (0, "guidance"),
        (0, "none"),
        (1, "guidance"),
        (1, "none"),
    ]
    for trial in (0, 1):
        pair = [r for r in rows if r["trial"] == trial]
        assert pair[0]["seed"] == pair[1]["seed"]
        assert pair[0]["p_comply"] == pair[1]["p_comply"]


def test_two_processes_and_a_dask_cluster_give_the_same_rows(
    rows: list[dict[str, object]], tmp_path: Path
) -> None:
    from distributed import LocalCluster

    local, _ = evaluate(2, CONTROLLERS, seed=11, workers=2, cache_dir=str(tmp_path))
    assert _text(local) == _text(rows)
    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        remote, _ = evaluate(
            2, CONTROLLERS, seed=11, scheduler=cluster.scheduler_address, cache_dir=str(tmp_path)
        )
    assert _text(remote) == _text(rows)


def test_the_report_has_the_table_the_intervals_and_the_plots(
    rows: list[dict[str, object]], tmp_path: Path
) -> None:
    summary = write_evaluation_report(tmp_path, rows, settings={"trials": 2, "seed": 11})
    for name in (
        "results.parquet",
        "summary.json",
        "table.md",
        "report.html",
        "sensitivity_p_comply.png",
        "sensitivity_noise.png",
    ):
        assert (tmp_path / name).is_file(), name
    assert pq.read_table(tmp_path / "results.parquet").num_rows == 4
    stored = json.loads((tmp_path / "summary.json").read_text())["controllers"]
    assert stored == json.loads(strict_json(summary))
    # Strict JSON: what has no value (a median of no runs) is null, never NaN.
    assert "NaN" not in (tmp_path / "summary.json").read_text()
    for name in CONTROLLERS:
        entry = summary[name]
        assert entry["runs"] == 2
        for rate in ("success", "collision", "blocking", "timeout"):
            value = entry[rate]
            assert isinstance(value, dict)
            low, high = value["ci95"]
            assert low <= value["rate"] <= high
    table = format_table(summary)
    assert table.count("\n") == 2 + len(CONTROLLERS)  # header, rule, one row each
    assert table == (tmp_path / "table.md").read_text()
    # The same rows give the same files, byte for byte.
    write_evaluation_report(tmp_path / "again", rows, settings={"trials": 2, "seed": 11})
    for name in ("results.parquet", "summary.json", "table.md"):
        assert (tmp_path / name).read_bytes() == (tmp_path / "again" / name).read_bytes()
    assert json.dumps(summarise_outcomes(rows)) == json.dumps(summary)


def test_unknown_controllers_are_refused_with_the_names() -> None:
    with pytest.raises(ValueError, match="potential-field"):
        evaluate(1, ("guidance", "teleport"))


def test_an_evaluation_resumes_and_extends_to_the_same_bytes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from biped.pedestrian.names import DEFAULT_LATENCY_S, DEFAULT_MODEL
    from validation.cli import main

    common = ["evaluate", "--controllers", "none", "--workers", "1", "--seed", "3"]
    whole = tmp_path / "whole"
    assert main([*common, "--trials", "3", "-o", str(whole)]) == 0
    # One trial, then extended to three: the first trial's run is kept, not run again.
    part = tmp_path / "part"
    assert main([*common, "--trials", "1", "-o", str(part)]) == 0
    assert main([*common, "--trials", "3", "-o", str(part)]) == 2
    assert "--resume" in capsys.readouterr().err
    kept = (part / "results.parquet").read_bytes()
    # An interruption: the journal holds one finished run and half of the next line.
    first = pq.read_table(part / "results.parquet").to_pylist()[0]
    timing = json.loads((part / "timings.json").read_text())[0]
    (part / "results.parquet").unlink()
    header: dict[str, object] = {"seed": 3, "base": "head-on", "scene": "empty", "walkers": 1}
    # The kept run as a version before success read the body's separation wrote it.
    renamed = {"success": "success", "success_cut": "success_body"}
    swapped = {"success": "success_cut", "success_cut": "success"}
    older = {renamed.get(key, key): first[swapped.get(key, key)] for key in first}
    journal = json.dumps([older, timing]) + '\n[{"trial": 1, "contr'
    # A journal written before the walker model was recorded is the seed's walker, at once.
    (part / "journal.jsonl").write_text(json.dumps(header) + "\n" + journal)
    capsys.readouterr()
    assert main([*common, "--trials", "3", "--resume", "-o", str(part)]) == 2
    assert "'walker_model': 'seed', 'latency_s': 0.0}" in capsys.readouterr().err
    header.update(walker_model=DEFAULT_MODEL, latency_s=DEFAULT_LATENCY_S)
    (part / "journal.jsonl").write_text(json.dumps(header) + "\n" + journal)
    oldest = {key: value for key, value in older.items() if key != "success_body"}
    (part / "journal.jsonl").write_text(
        json.dumps(header) + "\n" + json.dumps([oldest, timing]) + "\n"
    )
    assert main([*common, "--trials", "3", "--resume", "-o", str(part)]) == 2
    assert "scored on the 0.1 m cut alone" in capsys.readouterr().err
    (part / "journal.jsonl").write_text(json.dumps(header) + "\n" + journal)
    assert main([*common, "--trials", "3", "--resume", "-o", str(part)]) == 0
    assert "1 runs kept" in capsys.readouterr().out
    assert not (part / "journal.jsonl").exists()
    assert (part / "results.parquet").read_bytes() == (whole / "results.parquet").read_bytes()
    assert (part / "summary.json").read_bytes() == (whole / "summary.json").read_bytes()
    provenance = json.loads(pq.read_schema(whole / "results.parquet").metadata[b"pedlab"])
    assert provenance["settings"]["seed"] == 3 and provenance["pedlab_version"]
    assert kept != (part / "results.parquet").read_bytes()
    # Another seed is not the same evaluation.
    assert main([*common[:-1], "4", "--trials", "3", "--resume", "-o", str(part)]) == 2
    assert "must ask the same" in capsys.readouterr().err
    assert main([*common[:-1], "4", "--trials", "1", "--force", "-o", str(part)]) == 0


def test_an_evaluation_per_walker_model_and_latency_with_the_table_of_them_all(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from validation.cli import main

    common = ["evaluate", "--controllers", "none", "--workers", "1", "--trials", "1"]
    out = tmp_path / "models"
    assert main([*common, "--walker-model", "seed,mpd", "--latency", "0.15", "-o", str(out)]) == 0
    for model in ("seed", "mpd"):
        summary = json.loads((out / f"{model}-0.15s" / "summary.json").read_text())
        assert summary["settings"]["walker_model"] == model
        assert summary["settings"]["latency_s"] == 0.15
    table = (out / "models.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| seed") or "| mpd" in line]
    assert [row.split(" | ")[:3] for row in rows] == [
        ["| seed", "0.15", "none"],
        ["| mpd", "0.15", "none"],
    ]
    assert table in capsys.readouterr().out
    # One model alone writes into the folder itself, as before.
    single = tmp_path / "single"
    assert main([*common, "--walker-model", "mpd", "-o", str(single)]) == 0
    assert (single / "summary.json").exists() and not (single / "models.md").exists()
    # Bad lists end before any run, naming the value; so does a folder that would be refused.
    for flags, named in (
        (["--walker-model", "mpd,teleport"], "'teleport'"),
        (["--latency", "0.1,2"], "[0, 1]"),
        (["--latency", "0.1,fast"], "'fast'"),
        (["--walker-model", "mpd,mpd"], "twice"),
        (["--walker-model", "social-force,seed"], "--resume"),
    ):
        capsys.readouterr()
        target = out if "social-force,seed" in flags else tmp_path / "bad"
        assert main([*common, *flags, "-o", str(target)]) == 2
        assert named in capsys.readouterr().err
        assert not (target / "social-force-0.15s").exists()
    assert not (tmp_path / "bad").exists()
