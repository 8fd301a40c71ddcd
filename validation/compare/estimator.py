"""The estimator accuracy report: sampled walkers, scanned, tracked five ways, scored.

For each trial a walker (height, speed, or the seed's Fig. 4 strides) walks towards a standing
PowerBot; its legs are scanned at the laser's rate with the chosen sensor noise; the scans go
through five trackers (:data:`VARIANTS`) — the seed's filter with A_ave as eq. 13 writes it,
the same with the kinematically consistent A_ave, the constant-velocity baseline (u = 0), and
the seed's filter with pedlab's footprint and change landing rules instead of the seed's — and
each is scored against the ground truth with :mod:`validation.compare.metrics`. With
:func:`run_estimator_rates` the same walks are scanned and tracked again at other rates. The
report is ``report.html`` (plots embedded), the plots as PNG, and ``metrics.json``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from biped.gait import SIDES, AccelerationForm, GaitParameters
from biped.model import HumanModel
from biped.population import Population
from biped.swing import SwingCache
from biped.trajectory import GaitTrajectory
from biped.walk import Walker
from common.checks import check_in_range, check_integer
from estimation.stage import LandingRule, StageParameters
from estimation.tracker import PedestrianTracker, TrackerParameters
from robot.base import BaseState
from robot.laser import LaserSpec
from robot.model import PowerBot
from robot.survey import WalkScan, scan_walk
from validation.checks import check_walker_and_laser
from validation.compare.metrics import (
    EstimatorRun,
    landing_score,
    rmse,
    stage_confusion,
    swaps_per_100_scans,
)

__all__ = [
    "GOALS",
    "RATE_RANGE_HZ",
    "VARIANTS",
    "EstimatorTrial",
    "run_estimator_rates",
    "run_estimator_trial",
    "sample_trials",
    "summarise",
]

VARIANTS: dict[str, TrackerParameters] = {
    "seed eq. 13": TrackerParameters(stage=StageParameters(form=AccelerationForm.SEED)),
    "consistent A_ave": TrackerParameters(stage=StageParameters(form=AccelerationForm.CONSISTENT)),
    "constant velocity": TrackerParameters(use_stage_input=False),
    "footprint landing rule": TrackerParameters(
        stage=StageParameters(landing_rule=LandingRule.FOOTPRINT)
    ),
    "change landing rule": TrackerParameters(
        stage=StageParameters(landing_rule=LandingRule.CHANGE)
    ),
}
"""The trackers compared: the seed's filter with A_ave as written and consistent, the
constant-velocity baseline — all three with the seed's landing rule (speed below v_min) —
and the seed's filter with pedlab's footprint and change landing rules."""

GOALS = {
    "hidden_position_rmse_m": 0.03,
    "stage_accuracy": 0.95,
    "landing_latency_median_s": 0.04,
    "landing_precision": 0.98,
    "landing_recall": 0.98,
}
"""The issue's goals: hidden-leg RMSE ≤ 3 cm, stage accuracy ≥ 95 % in single support,
landing latency median ≤ 40 ms, precision and recall ≥ 98 %."""

FOLLOWED_S = 0.3
"""The followed landing figures score the heel strikes at least this long before a run's last
scan [s]: half a stance, time for any rule to see the foot stand."""

ROBOT_AHEAD_M = 5.0
"""The robot stands this far ahead of the walker's start, facing it [m]: the seed's experiment
(the walker starts at the robot's goal, 5 m ahead)."""


@dataclass(frozen=True)
class EstimatorTrial:
    """One sampled walker and sensor.

    Attributes:
        label: Short description.
        height_m: Subject's height [m].
        mass_kg: Subject's mass [kg].
        stride_m: Stride [m].
        period_s: Gait cycle [s].
        noise_sigma_m: Laser range noise σ [m].
        spec: Laser preset.
        steps: Steps walked.
        seed: Seed of the sensor noise.
    """

    label: str
    height_m: float
    mass_kg: float
    stride_m: float
    period_s: float
    noise_sigma_m: float
    spec: str
    steps: int
    seed: int

    def __post_init__(self) -> None:
        check_walker_and_laser(
            height_m=self.height_m, mass_kg=self.mass_kg, stride_m=self.stride_m,
            period_s=self.period_s, steps=self.steps, noise_sigma_m=self.noise_sigma_m,
            spec=self.spec, seed=self.seed,
        )  # fmt: skip


def sample_trials(
    count: int,
    rng: np.random.Generator,
    *,
    spec: str = "sick-lms200-1deg",
    noise_sigma_m: float = 0.005,
) -> list[EstimatorTrial]:
    """The seed's two Fig. 4 walks (strides 0.7 m and 0.4 m), then sampled normal walkers.

    The walkers are the ``report`` population (:data:`biped.population.POPULATIONS`: heights
    uniform in [1.55, 1.95] m, speeds in [0.9, 1.5] m/s, masses from a BMI uniform in [19, 27]),
    with the normative stride and period for them (:meth:`GaitParameters.normal`).

    Raises:
        ValueError: If ``count`` is not in [1, 10000], or the spec or the noise is not valid
            (before any walk is made).
    """
    check_integer("trials", count, 1, 10_000)
    LaserSpec.preset(spec, noise_sigma_m=noise_sigma_m)
    walkers = Population.preset("report")
    trials = [
        EstimatorTrial(
            "seed Fig. 4a: stride 0.7 m", 1.75, 70.0, 0.7, 1.2, noise_sigma_m, spec, 10, 0
        ),
        EstimatorTrial(
            "seed Fig. 4b: stride 0.4 m", 1.75, 70.0, 0.4, 1.4, noise_sigma_m, spec, 12, 1
        ),
    ][:count]
    for k in range(len(trials), count):
        height, mass, speed = walkers.draw(rng)
        gait = GaitParameters.normal(height_m=height, speed_mps=speed)
        steps = max(4, int((ROBOT_AHEAD_M - 1.2) / gait.step_length_m))
        trials.append(
            EstimatorTrial(
                f"walker {k}: {height:.2f} m, {speed:.2f} m/s",
                height,
                mass,
                gait.stride_m,
                gait.period_s,
                noise_sigma_m,
                spec,
                steps,
                k,
            )
        )
    return trials


def _truth_at(
    walk: GaitTrajectory, times: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], np.ndarray]:
    """Truth at the scan times.

    Centroids and their rates are interpolated; the stage is the latest sample's at or before
    each scan, as :func:`robot.survey.scan_walk` labels it.
    """
    latest = np.searchsorted(walk.time_s, times, side="right") - 1
    latest = np.clip(latest, 0, len(walk.time_s) - 1)
    position, velocity = {}, {}
    for side in SIDES:
        centroid = np.asarray(walk.section_centroid_m[side])
        rate = np.gradient(centroid, walk.time_s, axis=0)
        position[side] = np.column_stack(
            [np.interp(times, walk.time_s, centroid[:, k]) for k in range(2)]
        )
        velocity[side] = np.column_stack(
            [np.interp(times, walk.time_s, rate[:, k]) for k in range(2)]
        )
    return position, velocity, np.asarray(walk.stage)[latest]


def run_estimator_trial(
    trial: EstimatorTrial, cache: SwingCache | None = None
) -> tuple[GaitTrajectory, dict[str, EstimatorRun]]:
    """Walk, scan and track one trial with every variant."""
    human = HumanModel.for_subject(trial.height_m, trial.mass_kg)
    gait = GaitParameters(
        stride_m=trial.stride_m, period_s=trial.period_s, step_width_m=0.055 * trial.height_m
    )
    laser_height = PowerBot.load().laser_height_m
    walk = Walker(human, gait, cache=cache, section_height_m=laser_height).walk(trial.steps)
    spec = LaserSpec.preset(trial.spec, noise_sigma_m=trial.noise_sigma_m)
    start = BaseState(ROBOT_AHEAD_M, 0.0, math.pi)
    scans = scan_walk(walk, spec, start, np.random.default_rng(trial.seed))
    runs = {name: _track(scans, walk, parameters) for name, parameters in VARIANTS.items()}
    return walk, runs


RATE_RANGE_HZ = (5.0, 100.0)
"""The scan rates a report may ask for [Hz]: the range drivers publish at (issue "Real
rooms…": 5-100 Hz)."""


def run_estimator_rates(
    trial: EstimatorTrial, walk: GaitTrajectory, rates_hz: Sequence[float]
) -> dict[float, dict[str, EstimatorRun]]:
    """The trial's walk scanned and tracked again with every variant at each rate.

    The laser is the trial's preset with only its rate changed (the beams, the range and the
    noise stay; each beam's time within the sweep follows the rate), from the same robot
    pose with the same noise seed, so the rates differ in their scan times alone.

    Raises:
        ValueError: For a rate outside :data:`RATE_RANGE_HZ`.
    """
    low, high = RATE_RANGE_HZ
    for rate in rates_hz:
        check_in_range("rate", rate, low, high, "Hz")
    start = BaseState(ROBOT_AHEAD_M, 0.0, math.pi)
    out = {}
    for rate in rates_hz:
        spec = LaserSpec.preset(trial.spec, noise_sigma_m=trial.noise_sigma_m, rate_hz=rate)
        scans = scan_walk(walk, spec, start, np.random.default_rng(trial.seed))
        out[float(rate)] = {
            name: _track(scans, walk, parameters) for name, parameters in VARIANTS.items()
        }
    return out


def _track(
    scans: list[WalkScan], walk: GaitTrajectory, parameters: TrackerParameters
) -> EstimatorRun:
    tracker = PedestrianTracker(parameters)
    rows = []
    landings = []
    reported = []
    for walk_scan in scans:
        estimate = tracker.step(walk_scan.scan)
        if estimate is None:
            continue
        rows.append(estimate)
        if estimate.stage.landing is not None:
            landings.append((estimate.stage.landing.time_s, estimate.stage.landing.side))
            reported.append(estimate.time_s)
    times = np.array([e.time_s for e in rows])
    if len(rows) == 0:
        empty = {side: np.zeros((0, 2)) for side in SIDES}
        return EstimatorRun(
            times,
            empty,
            empty,
            {s: np.zeros((0, 4, 4)) for s in SIDES},
            {s: np.zeros(0, bool) for s in SIDES},
            {s: np.zeros(0) for s in SIDES},
            np.zeros(0, int),
            empty,
            empty,
            np.zeros(0, int),
            scans=len(scans),
        )
    position, velocity, stage = _truth_at(walk, times)
    laser_height = PowerBot.load().laser_height_m
    ankles = [e.ankles(laser_height_m=laser_height) for e in rows]
    start, end = times[0], times[-1]
    strikes = [
        (e.time_s, e.side) for e in walk.events_of("heel_strike") if start <= e.time_s <= end
    ]
    # Scored over the tracked time, both ways: a landing the tracker dates before its first
    # row (a person confirmed mid-step, its evidence replayed) has no heel strike to meet.
    kept = [i for i, (t, _) in enumerate(landings) if t >= start]
    landings, reported = [landings[i] for i in kept], [reported[i] for i in kept]
    return EstimatorRun(
        time_s=times,
        position={s: np.array([e.legs[s].position for e in rows]) for s in SIDES},
        velocity={s: np.array([e.legs[s].velocity for e in rows]) for s in SIDES},
        covariance={s: np.array([e.legs[s].covariance for e in rows]) for s in SIDES},
        hidden={s: np.array([e.legs[s].hidden for e in rows]) for s in SIDES},
        nis={s: np.array([e.nis[s] for e in rows]) for s in SIDES},
        stage=np.array([e.stage.stage for e in rows]),
        true_position=position,
        true_velocity=velocity,
        true_stage=stage,
        landings=landings,
        reported_s=reported,
        heel_strikes=strikes,
        scans=len(scans),
        first_heel_strike_s=min(
            (e.time_s for e in walk.events_of("heel_strike")), default=float("nan")
        ),
        ankle={s: np.array([a[s] for a in ankles]) for s in SIDES},
        true_ankle={
            s: np.column_stack(
                [np.interp(times, walk.time_s, walk.ankle_m[s][:, k]) for k in range(2)]
            )
            for s in SIDES
        },
    )


def _pooled_landings(
    runs: list[EstimatorRun],
    keep_landing: Callable[[EstimatorRun, float], bool],
    keep_strike: Callable[[EstimatorRun, float], bool],
) -> tuple[float, float]:
    """Landing precision and recall pooled over runs, on the landings and heel strikes kept."""
    scores = [
        landing_score(
            [(t, side) for t, side in r.landings if keep_landing(r, t)],
            [(t, side) for t, side in r.heel_strikes if keep_strike(r, t)],
        )
        for r in runs
    ]
    matched = sum(len(s.latencies_s) for s in scores)
    estimated = sum(s.estimated for s in scores)
    true = sum(s.true for s in scores)
    return (
        matched / estimated if estimated else float("nan"),
        matched / true if true else float("nan"),
    )


def summarise(runs: list[EstimatorRun]) -> dict[str, object]:
    """Aggregate metrics of one variant over trials (see :mod:`validation.compare.metrics`)."""

    def gather(function: Callable[[EstimatorRun, str], np.ndarray]) -> np.ndarray:
        parts = [function(run, side) for run in runs for side in SIDES]
        parts = [p for p in parts if len(p)]
        return np.concatenate(parts) if parts else np.zeros((0, 2))

    confusion = sum((stage_confusion(r.true_stage, r.stage) for r in runs), np.zeros((5, 5), int))
    single = confusion[1:, :]
    stage_accuracy = (
        float(np.trace(confusion[1:, 1:]) / single.sum()) if single.sum() else float("nan")
    )
    landings = [landing_score(r.landings, r.heel_strikes) for r in runs]
    latencies = np.concatenate([s.latencies_s for s in landings]) if landings else np.zeros(0)
    estimated = sum(s.estimated for s in landings)
    true = sum(s.true for s in landings)
    matched = len(latencies)
    delays = np.array(
        [
            run.reported_s[i] - run.heel_strikes[k][0]
            for run, score in zip(runs, landings, strict=True)
            if len(run.reported_s) == len(run.landings)
            for i, k in score.matches
        ]
    )
    # In steady gait: the heel strikes after the walk's first (its start from standing, where
    # the two feet stand side by side and a lift-off is hardest to tell), and the landings
    # dated after it by more than the match window.
    steady_precision, steady_recall = _pooled_landings(
        runs,
        lambda r, t: t > r.first_heel_strike_s + 0.1,
        lambda r, t: t > r.first_heel_strike_s + 0.05,
    )

    # Followed by the scans: the heel strikes (and the landings dated) at least FOLLOWED_S
    # before the run's last scan. A landing is confirmed on standing centres after it, and a
    # walk's last heel strike comes 0.1-0.3 s before its scans end — at 10 Hz one or two
    # scans, on which no detector can tell a footprint.
    def before_end(run: EstimatorRun, time_s: float) -> bool:
        return time_s <= run.time_s[-1] - FOLLOWED_S

    followed_precision, followed_recall = _pooled_landings(
        [r for r in runs if len(r.time_s)], before_end, before_end
    )
    nis = np.concatenate([r.nis[s][np.isfinite(r.nis[s])] for r in runs for s in SIDES])
    nees = np.concatenate([r.nees(s) for r in runs for s in SIDES])
    swaps = [swaps_per_100_scans(r) for r in runs]
    tracked = sum(len(r.time_s) for r in runs)
    scans = sum(r.scans for r in runs)
    return {
        "position_rmse_m": rmse(gather(lambda r, s: r.position_errors(s))),
        "hidden_position_rmse_m": rmse(gather(lambda r, s: r.position_errors(s, True))),
        "ankle_rmse_m": rmse(gather(lambda r, s: r.ankle_errors(s))),
        "visible_ankle_rmse_m": rmse(gather(lambda r, s: r.ankle_errors(s, "visible"))),
        "hidden_ankle_rmse_m": rmse(gather(lambda r, s: r.ankle_errors(s, "hidden"))),
        "hidden_centre_to_ankle_rmse_m": rmse(
            gather(lambda r, s: r.ankle_errors(s, "hidden", through_cut=False))
        ),
        "velocity_rmse_mps": rmse(gather(lambda r, s: r.velocity_errors(s))),
        "hidden_velocity_rmse_mps": rmse(gather(lambda r, s: r.velocity_errors(s, True))),
        "hidden_fraction": float(
            np.mean([np.mean(r.hidden[s]) for r in runs for s in SIDES if len(r.hidden[s])])
        ),
        "stage_accuracy": stage_accuracy,
        "stage_confusion": confusion.tolist(),
        "landing_latency_median_s": float(np.median(np.abs(latencies)))
        if matched
        else float("nan"),
        "landing_bias_median_s": float(np.median(latencies)) if matched else float("nan"),
        "landing_latency_p90_s": float(np.quantile(np.abs(latencies), 0.9))
        if matched
        else float("nan"),
        "landing_latencies_s": latencies.tolist(),
        "landing_report_delay_median_s": float(np.median(delays)) if len(delays) else float("nan"),
        "landing_precision": matched / estimated if estimated else float("nan"),
        "landing_recall": matched / true if true else float("nan"),
        "steady_landing_precision": steady_precision,
        "steady_landing_recall": steady_recall,
        "followed_landing_precision": followed_precision,
        "followed_landing_recall": followed_recall,
        "swaps_per_100_scans": float(np.nanmean(swaps)) if swaps else float("nan"),
        "nis_mean": float(np.mean(nis)) if len(nis) else float("nan"),
        "nees_mean": float(np.mean(nees)) if len(nees) else float("nan"),
        "tracked_fraction": tracked / scans if scans else float("nan"),
    }
