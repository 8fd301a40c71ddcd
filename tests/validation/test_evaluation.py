"""The Monte Carlo comparison: shared seeds, the same table on processes and on Dask."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from validation.compare.evaluation import evaluate, sample_encounters, summarise_outcomes
from validation.reports.evaluation import format_table, write_evaluation_report

CONTROLLERS = ("guidance", "none")


def _text(rows: list[dict[str, object]]) -> str:
    """The rows as text (so that NaN equals NaN)."""
    return json.dumps(rows, sort_keys=True)


@pytest.fixture(scope="module")
def rows(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, object]]:
    cache = tmp_path_factory.mktemp("swings")
    rows, timings = evaluate(2, CONTROLLERS, seed=11, workers=1, cache_dir=str(cache))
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
    assert stored == json.loads(json.dumps(summary))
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
