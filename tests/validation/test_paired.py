"""Paired comparison of evaluations: McNemar's exact test, the pairing, ``pedlab compare``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from scipy.stats import binomtest

from validation.compare.evaluation import FIGURES, RATES, evaluate
from validation.compare.paired import mcnemar_exact, paired_rates
from validation.reports.evaluation import write_evaluation_report


@pytest.mark.parametrize(("only_a", "only_b"), [(0, 1), (3, 9), (7, 7), (0, 21), (40, 12)])
def test_mcnemar_is_scipys_two_sided_binomial_test(only_a: int, only_b: int) -> None:
    expected = binomtest(only_a, only_a + only_b, 0.5).pvalue
    assert mcnemar_exact(only_a, only_b) == pytest.approx(expected, rel=1e-12)
    assert mcnemar_exact(only_b, only_a) == pytest.approx(expected, rel=1e-12)


def test_mcnemar_without_discordant_pairs_and_for_large_counts() -> None:
    assert mcnemar_exact(0, 0) == 1.0
    # 1500 discordant pairs: 2**1500 is no float, the exact sum still gives a p-value.
    assert mcnemar_exact(700, 800) == pytest.approx(binomtest(700, 1500).pvalue, rel=1e-9)
    with pytest.raises(ValueError, match="-1"):
        mcnemar_exact(-1, 2)


def _rows(outcomes: list[tuple[int, str, bool]]) -> list[dict[str, object]]:
    return [
        {"trial": t, "controller": c, "collision": hit, "success": not hit}
        for t, c, hit in outcomes
    ]


def test_pairs_are_counted_by_trial_and_controller() -> None:
    a = _rows([(0, "g", True), (1, "g", True), (2, "g", False), (3, "g", False), (0, "n", True)])
    # B lacks trial 3; its rows come in another order.
    b = _rows([(2, "g", True), (1, "g", False), (0, "g", True), (0, "n", False)])
    compared = paired_rates(a, b, rates=("collision",))
    guidance, none = compared
    assert (guidance.controller, guidance.pairs) == ("g", 3)
    assert (guidance.count_a, guidance.count_b, guidance.only_a, guidance.only_b) == (2, 2, 1, 1)
    assert guidance.difference == 0.0 and guidance.p_value == 1.0
    assert (none.pairs, none.only_a, none.only_b, none.difference) == (1, 1, 0, -1.0)
    # The paired Wald interval: var = (p01 + p10 - (p10 - p01)^2) / n.
    low, high = guidance.difference_ci95
    assert high == pytest.approx(1.959964 * (2 / 3 / 3) ** 0.5)
    assert low == pytest.approx(-high)
    with pytest.raises(ValueError, match="share no"):
        paired_rates(a, _rows([(9, "g", True)]))
    with pytest.raises(ValueError, match="blocking"):
        paired_rates(a, b, rates=("blocking",))


def test_the_oracle_and_a_landing_rule_meet_the_trackers_trials(swing_folder: str) -> None:
    # The first trial of the evaluation tests' seed, with their swings (one walker solved once).
    cache = swing_folder
    tracker, _ = evaluate(1, ("guidance",), seed=11, cache_dir=cache)
    oracle, _ = evaluate(1, ("guidance",), seed=11, cache_dir=cache, estimator="oracle")
    change, _ = evaluate(1, ("guidance",), seed=11, cache_dir=cache, landing_rule="change")
    assert [r["estimator"] for r in (*tracker, *oracle, *change)] == [
        "tracker",
        "oracle",
        "tracker/change",
    ]
    for key in ("seed", "p_comply", "noise_sigma_m"):
        assert tracker[0][key] == oracle[0][key] == change[0][key]
    with pytest.raises(ValueError, match="speed, footprint, change"):
        evaluate(1, ("guidance",), landing_rule="stomp")
    with pytest.raises(ValueError, match="oracle estimator has none"):
        evaluate(1, ("guidance",), estimator="oracle", landing_rule="change")
    with pytest.raises(ValueError, match="tracker estimator has none"):
        evaluate(1, ("guidance",), oracle_delay_s=0.1)


def _folder(path: Path, settings: dict[str, object], hits: list[bool]) -> Path:
    rows = []
    for trial, hit in enumerate(hits):
        row: dict[str, object] = {
            "trial": trial,
            "controller": "guidance",
            "outcome": "collision" if hit else "a-1",
        }
        for rate in RATES:
            row[rate] = False
        row["success"], row["collision"] = not hit, hit
        for key in (*FIGURES, "p_comply", "noise_sigma_m"):
            row[key] = 0.5
        rows.append(row)
    write_evaluation_report(path, rows, settings=settings)
    return path


def test_compare_prints_and_writes_the_paired_table(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from validation.cli import main

    same = {"trials": 12, "seed": 1, "base": "head-on", "scene": "empty", "walkers": 1}
    a = _folder(tmp_path / "a", same, [True] * 8 + [False] * 4)
    b = _folder(tmp_path / "b", {**same, "estimator": "oracle"}, [False] * 11 + [True])
    assert main(["compare", str(a), str(b), "-o", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "tracker (A) against oracle (B)" in out
    assert "| guidance | collision | 12 | 66.7% | 8.3% | 8 | 1 | -58.3%" in out
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "paired.json",
        "paired.md",
        "paired.png",
    ]
    saved = json.loads((tmp_path / "out" / "paired.json").read_text())
    collision = next(r for r in saved["pairs"][0]["rates"] if r["rate"] == "collision")
    assert collision["p_value"] == pytest.approx(binomtest(1, 9).pvalue)
    # Other trials do not pair; a folder that is no evaluation says what was expected.
    c = _folder(tmp_path / "c", {**same, "seed": 2}, [False] * 12)
    assert main(["compare", str(a), str(c)]) == 2
    assert "same seed, scenario, scene and walkers" in capsys.readouterr().err
    assert main(["compare", str(a), str(tmp_path)]) == 2
    assert "summary.json and results.parquet" in capsys.readouterr().err
    assert main(["compare", str(a)]) == 2
    assert "two or more" in capsys.readouterr().err


def test_compare_scores_an_earlier_version_s_evaluation_on_the_body(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from validation.cli import main

    same = {"trials": 12, "seed": 1, "base": "head-on", "scene": "empty", "walkers": 1}
    a = _folder(tmp_path / "a", same, [True] * 8 + [False] * 4)
    old = _folder(tmp_path / "old", same, [False] * 12)
    rows = pq.read_table(old / "results.parquet").to_pylist()
    for row in rows:  # success on the cut, success_body on the body, as that version wrote
        del row["success_cut"]
        row["success"], row["success_body"] = True, False
    pq.write_table(pa.Table.from_pylist(rows), old / "results.parquet")
    assert main(["compare", str(a), str(old)]) == 0
    assert "| guidance | success | 12 | 33.3% | 0.0% |" in capsys.readouterr().out
    for row in rows:
        del row["success_body"]
    pq.write_table(pa.Table.from_pylist(rows), old / "results.parquet")
    assert main(["compare", str(a), str(old)]) == 2
    assert "scored on the 0.1 m cut alone" in capsys.readouterr().err


def test_each_controller_is_paired_against_speed_only_on_the_same_trials() -> None:
    from validation.compare.evaluation import against_baseline
    from validation.reports.evaluation import format_paired

    rows: list[dict[str, object]] = []
    for trial in range(10):
        rows.append({"trial": trial, "controller": "speed-only", "success": trial < 5,
                     "passed": True, "collision": False, "blocking": False})  # fmt: skip
        rows.append({"trial": trial, "controller": "cone-guidance", "success": trial < 9,
                     "passed": True, "collision": False, "blocking": False})  # fmt: skip
    paired = against_baseline(rows)
    assert list(paired) == ["cone-guidance"]
    success = paired["cone-guidance"]["success"]
    assert (success["count"], success["baseline_count"]) == (9, 5)
    assert (success["only_controller"], success["only_baseline"]) == (4, 0)
    assert success["p_value"] == pytest.approx(2 / 16)  # 4 of 4 discordant pairs one way
    assert paired["cone-guidance"]["collision"]["p_value"] == 1.0
    assert "| cone-guidance | 9 vs 5 (4/0, p = 0.125)" in format_paired(paired)
    assert against_baseline([r for r in rows if r["controller"] != "speed-only"]) == {}
