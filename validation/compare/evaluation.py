"""Monte Carlo comparison of the controllers on shared seeds.

:func:`evaluate` samples ``trials`` encounters (:func:`~validation.run.scenario.sample_scenario`:
walker, offset, angle, p_comply, p_right and sensor noise drawn per trial) from one seed and
runs every controller on every trial with the same scenario and the same run seed, so the
controllers meet the same pedestrians with the same sensor noise. Each run's
:class:`~validation.run.outcome.EncounterOutcome` is a row of ``results.parquet``; the table
gives per controller the success, collision, blocking and timeout rates with Clopper-Pearson
95 % intervals, and the medians of the minimum separation and the time to goal. Because
p_comply and the noise are sampled per trial, the sensitivity plots bin the same runs by
them (no extra runs). Runs go to local processes, or to a Dask cluster; the table does not
depend on which.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, cast

import numpy as np

from biped import SwingCache
from biped.pedestrian.names import DEFAULT_LATENCY_S, DEFAULT_MODEL
from common.checks import check_in_range, check_integer
from control import CONTROLLERS
from validation.parallel import check_scheduler, map_jobs
from validation.run.outcome import clopper_pearson, encounter_outcome
from validation.run.scenario import Scenario, sample_scenario, scenario

if TYPE_CHECKING:
    from estimation.tracker import TrackerParameters

__all__ = [
    "FIGURES",
    "RATES",
    "against_baseline",
    "check_evaluation",
    "evaluate",
    "sample_encounters",
    "summarise_outcomes",
]

RATES = (
    "success",
    "success_cut",
    "passed",
    "collision",
    "near_miss",
    "furniture_collision",
    "blocking",
    "timeout",
    "same_way",
)
"""The outcomes counted as rates, in the table's order."""

FIGURES = (
    "min_separation_m",
    "time_to_goal_s",
    "intimate_s",
    "personal_s",
    "path_length_ratio",
    "dances",
    "turn_after_true_landing_s",
    "turn_after_estimated_landing_scans",
    "turn_after_dated_landing_s",
    "walker_mpd_share",
    "robot_delay_s",
    "min_body_separation_m",
)
"""The figures summarised by their median and mean over a controller's runs."""


def sample_encounters(
    trials: int,
    seed: int = 0,
    base: str = "head-on",
    *,
    scene: str = "empty",
    walkers: int = 1,
    walker_model: str = DEFAULT_MODEL,
    latency_s: float = DEFAULT_LATENCY_S,
) -> list[tuple[Scenario, int]]:
    """The trials' scenarios and run seeds, the same for every controller.

    Args:
        trials: Number of trials, in [1, 100000].
        seed: The evaluation's seed.
        base: The scenario the trials vary.
        scene: Its scene (a preset or a scene file); the draws are the same in any.
        walkers: The people in it, the head-on pedestrian among them.
        walker_model: The pedestrian's decision model; the draws are the same for any.
        latency_s: Its perceptual latency [s]; the draws are the same for any.
    """
    check_integer("trials", trials, 1, 100_000)
    base_scenario = scenario(base, scene=scene, walkers=walkers)
    base_scenario = dataclasses.replace(
        base_scenario,
        pedestrian=dataclasses.replace(
            base_scenario.pedestrian, model=walker_model, latency_s=latency_s
        ),
    )
    children = np.random.SeedSequence(seed).spawn(trials)
    out = []
    for child in children:
        rng = np.random.default_rng(child)
        sampled = sample_scenario(rng, base=base_scenario)
        out.append((sampled, int(rng.integers(0, 2**31 - 1))))
    return out


def check_evaluation(
    trials: int,
    controllers: Sequence[str],
    workers: int,
    scheduler: str | None,
    *,
    estimator: str = "tracker",
    oracle_delay_s: float = 0.0,
    landing_rule: str | None = None,
    walker_model: str = DEFAULT_MODEL,
    latency_s: float = DEFAULT_LATENCY_S,
) -> None:
    """Refuse what :func:`evaluate` would refuse, before anything is run or written.

    Raises:
        ValueError: Naming the value and the valid ones.
    """
    from estimation.stage import LandingRule
    from validation.run.oracle import ESTIMATORS

    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    check_in_range("oracle delay", oracle_delay_s, 0.0, 1.0, "s")
    from biped.pedestrian.names import DECISION_MODELS

    if walker_model not in DECISION_MODELS:
        raise ValueError(
            f"walker model must be one of {', '.join(DECISION_MODELS)}, got {walker_model!r}"
        )
    check_in_range("latency", latency_s, 0.0, 1.0, "s")
    rules = [rule.value for rule in LandingRule]
    if landing_rule is not None and landing_rule not in rules:
        raise ValueError(f"landing rule must be one of {', '.join(rules)}, got {landing_rule!r}")
    if oracle_delay_s and estimator != "oracle":
        raise ValueError(f"an oracle delay is the oracle's; the {estimator} estimator has none")
    if landing_rule is not None and estimator != "tracker":
        raise ValueError(f"a landing rule is the tracker's; the {estimator} estimator has none")
    unknown = sorted(set(controllers) - set(CONTROLLERS))
    if unknown or not controllers:
        raise ValueError(
            f"controllers must be some of {', '.join(CONTROLLERS)}, got {', '.join(controllers)}"
        )
    check_integer("trials", trials, 1, 100_000)
    check_integer("workers", workers, 1, 64)
    check_scheduler(scheduler)


Estimation = tuple[str, float, "str | None"]
"""What estimated the persons in a run: (estimator, oracle delay [s], landing rule or None)."""


def _run(
    job: tuple[int, str, dict[str, object], int, str | None, Estimation],
) -> tuple[dict[str, object], dict[str, object]]:
    """One run: its outcome row and its timing (module level, so Dask can pickle it)."""
    from validation.run.simulation import run_encounter

    trial, controller, scenario_values, seed, cache_dir, (estimator, delay, rule) = job
    cache = _CACHES.setdefault(cache_dir or "", SwingCache(cache_dir))
    record = run_encounter(
        Scenario.from_dict(scenario_values),
        controller,
        seed=seed,
        cache=cache,
        tracker_parameters=_tracker_parameters(rule),
        estimator=estimator,
        oracle_delay_s=delay,
    )
    row = encounter_outcome(record).to_dict()
    row["trial"] = trial
    row["estimator"] = record.estimator if rule is None else f"{record.estimator}/{rule}"
    timing = {
        "trial": trial,
        "controller": record.controller,
        "wall_s": record.wall_s,
        "real_time_factor": record.real_time_factor if record.wall_s > 0 else None,
    }
    return row, timing


_CACHES: dict[str, SwingCache] = {}


def _tracker_parameters(rule: str | None) -> TrackerParameters | None:
    """The default tracker's, with ``rule`` as its landing rule (None: the default's)."""
    if rule is None:
        return None
    from estimation.stage import LandingRule
    from estimation.tracker import TrackerParameters

    defaults = TrackerParameters()
    stage = dataclasses.replace(defaults.stage, landing_rule=LandingRule(rule))
    return dataclasses.replace(defaults, stage=stage)


def evaluate(
    trials: int = 300,
    controllers: Sequence[str] = tuple(CONTROLLERS),
    *,
    seed: int = 0,
    workers: int = 1,
    scheduler: str | None = None,
    cache_dir: str | None = None,
    base: str = "head-on",
    scene: str = "empty",
    walkers: int = 1,
    estimator: str = "tracker",
    oracle_delay_s: float = 0.0,
    landing_rule: str | None = None,
    walker_model: str = DEFAULT_MODEL,
    latency_s: float = DEFAULT_LATENCY_S,
    done: Mapping[tuple[int, str], tuple[dict[str, object], dict[str, object]]] | None = None,
    journal: Callable[[dict[str, object], dict[str, object]], None] | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> tuple[list[dict[str, object]], list[dict[str, object]]]:
    """Run every controller on every trial (in ``scene``, with ``walkers`` people).

    Trial i is the same whatever the number of trials (the i-th child of the seed's
    sequence), so the runs of a shorter evaluation with the same settings are runs of this one.

    Args:
        trials: Number of trials, in [1, 100000].
        controllers: Names from :data:`control.CONTROLLERS`.
        seed: The evaluation's seed.
        workers: Local processes.
        scheduler: A Dask scheduler's address, instead of local processes.
        cache_dir: Where swing solutions are kept between runs and processes.
        base: The scenario the trials vary.
        scene: Its scene (a preset or a scene file).
        walkers: The people in it, the head-on pedestrian among them.
        estimator: ``"tracker"`` (from the scans) or ``"oracle"`` (the true legs, stages and
            landings from past gait events: :mod:`validation.run.oracle`), for every run.
        oracle_delay_s: How late the oracle learns of each gait event [s], in [0, 1].
        landing_rule: The tracker's landing rule (a :class:`~estimation.stage.LandingRule`
            value; None: the default tracker's).
        walker_model: The pedestrians' decision model
            (:data:`~biped.pedestrian.DECISION_MODELS`); the trials are the same for any.
        latency_s: Their perceptual latency [s], in [0, 1].
        done: Runs already made with these settings, (row, timing) by (trial, controller):
            they are not run again (a resumed or extended evaluation).
        journal: Called with each new run's (row, timing) as soon as it is made.
        progress: Called with ("run", done, total) as runs finish.

    Returns:
        The outcome rows, sorted by (trial, controller) — the same for the same seed on any
        machine — and each run's wall time and real-time factor, in the same order.

    Raises:
        ValueError: For an unknown controller, estimator or landing rule (the message lists
            them), or a delay out of range.
    """
    check_evaluation(
        trials,
        controllers,
        workers,
        scheduler,
        estimator=estimator,
        oracle_delay_s=oracle_delay_s,
        landing_rule=landing_rule,
        walker_model=walker_model,
        latency_s=latency_s,
    )
    estimation: Estimation = (estimator, float(oracle_delay_s), landing_rule)
    jobs = [
        (trial, name, sampled.to_dict(), run_seed, cache_dir, estimation)
        for trial, (sampled, run_seed) in enumerate(
            sample_encounters(
                trials,
                seed,
                base,
                scene=scene,
                walkers=walkers,
                walker_model=walker_model,
                latency_s=latency_s,
            )
        )
        for name in controllers
    ]
    results: dict[int, tuple[dict[str, object], dict[str, object]]] = {}
    for index, (trial, name, *_) in enumerate(jobs):
        if done is not None and (trial, name) in done:
            results[index] = done[(trial, name)]
    todo = [index for index in range(len(jobs)) if index not in results]
    if progress is not None:
        progress("run", len(results), len(jobs))
    runs = map_jobs(_run, [jobs[i] for i in todo], workers=workers, scheduler=scheduler)
    for count, (k, result) in enumerate(runs, start=len(results) + 1):
        results[todo[k]] = result
        if journal is not None:
            journal(*result)
        if progress is not None:
            progress("run", count, len(jobs))
    ordered = [results[i] for i in range(len(jobs))]  # jobs are by (trial, controller)
    return [row for row, _ in ordered], [timing for _, timing in ordered]


def summarise_outcomes(rows: list[dict[str, object]]) -> dict[str, dict[str, object]]:
    """Per controller: counts, rates with 95 % intervals, medians (JSON-ready)."""
    names = list(dict.fromkeys(str(r["controller"]) for r in rows))
    summary: dict[str, dict[str, object]] = {}
    for name in names:
        mine = [r for r in rows if r["controller"] == name]
        n = len(mine)
        entry: dict[str, object] = {"runs": n}
        for rate in RATES:
            k = sum(1 for r in mine if r[rate])
            low, high = clopper_pearson(k, n)
            entry[rate] = {"count": k, "rate": k / n, "ci95": [low, high]}
        outcomes: dict[str, int] = {}
        for r in mine:
            outcomes[str(r["outcome"])] = outcomes.get(str(r["outcome"]), 0) + 1
        entry["outcomes"] = dict(sorted(outcomes.items()))

        def values(key: str, rows_: list[dict[str, object]] = mine) -> np.ndarray:
            data = np.array([float(cast(float, r[key])) for r in rows_], dtype=float)
            return data[np.isfinite(data)]

        for key in FIGURES:
            data = values(key)
            entry[key] = {
                "median": float(np.median(data)) if len(data) else math.nan,
                "mean": float(np.mean(data)) if len(data) else math.nan,
                "count": len(data),
            }
        scans = values("turn_after_estimated_landing_scans")
        entry["turn_within_one_scan"] = (
            float(np.mean(np.abs(scans) <= 1)) if len(scans) else math.nan
        )
        summary[name] = entry
    return summary


BASELINE = "speed-only"
"""The controller every other is paired against in an evaluation's own table."""

PAIRED_AGAINST = ("success", "passed", "collision", "blocking")
"""The outcomes paired against the baseline, in the table's order."""


def against_baseline(
    rows: list[dict[str, object]], baseline: str = BASELINE
) -> dict[str, dict[str, dict[str, float]]]:
    """Each controller against ``baseline`` on the same trials: McNemar's exact test.

    Returns:
        Per controller (not the baseline) and outcome: its count, the baseline's, the
        discordant pairs (``only_controller``, ``only_baseline``) and the p-value; empty when
        the baseline was not run.
    """
    from validation.compare.paired import mcnemar_exact

    by: dict[str, dict[int, dict[str, object]]] = {}
    for row in rows:
        by.setdefault(str(row["controller"]), {})[int(cast(int, row["trial"]))] = row
    if baseline not in by:
        return {}
    base = by[baseline]
    out: dict[str, dict[str, dict[str, float]]] = {}
    for name, mine in by.items():
        if name == baseline:
            continue
        shared = sorted(set(mine) & set(base))
        entry: dict[str, dict[str, float]] = {}
        for rate in PAIRED_AGAINST:
            a = [bool(mine[t].get(rate, False)) for t in shared]
            b = [bool(base[t].get(rate, False)) for t in shared]
            only_a = sum(1 for x, y in zip(a, b, strict=True) if x and not y)
            only_b = sum(1 for x, y in zip(a, b, strict=True) if y and not x)
            entry[rate] = {
                "count": sum(a),
                "baseline_count": sum(b),
                "only_controller": only_a,
                "only_baseline": only_b,
                "p_value": mcnemar_exact(only_a, only_b),
            }
        out[name] = entry
    return out
