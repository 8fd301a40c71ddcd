"""``pedlab report`` and ``dataset``: the estimator's accuracy report and gait datasets."""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import Any, cast

from validation.cli.arguments import (
    Outputs,
    Runner,
    add_force_argument,
    add_seed_argument,
    add_spec_argument,
    append_run_record,
    named_options,
)

__all__ = ["register"]


def register(commands: Any) -> dict[str, Runner]:
    """Add ``report``, ``dataset`` to the CLI's subcommands; returns their runners."""
    _add_report(commands)
    _add_dataset(commands)
    return {"report": _run_report, "dataset": _run_dataset}


def _add_report(commands: Any) -> None:
    report = commands.add_parser(
        "report",
        help="accuracy reports",
        description="report estimator: sample walkers (the seed's 0.7 m and 0.4 m strides "
        "first), scan them from a standing PowerBot, track them with the seed's filter (A_ave "
        "as written and consistent) and the constant-velocity baseline, and write report.html, "
        "the plots (PNG) and metrics.json to the output folder. report gait: walk the subject "
        "at several speeds and heights and compare its hip, knee and ankle angles over the "
        "cycle, its events and toe clearance with normative data (Schwartz et al. 2008), with "
        "what the laser's plane cuts of a leg through the cycle. report pedestrian: walk each "
        "decision model through the scenarios of the targets V1-V8 against a robot that does "
        "not react, and pairs of walkers that see each other (head-on, crossing), and write "
        "table.md, targets.json, runs.parquet, pairs.parquet, the plots and report.html.",
    )
    report.add_argument("what", choices=["estimator", "gait", "pedestrian"], help="which report")
    report.add_argument(
        "--trials",
        type=int,
        default=None,
        help="walkers, in [1, 10000]; pedestrian: per scenario and model (default 50; "
        "pedestrian 20)",
    )
    add_spec_argument(report)
    report.add_argument(
        "--noise",
        type=float,
        default=0.005,
        help="range noise sigma, in [0, 1] m (default %(default)s)",
    )
    add_seed_argument(report, "sampling seed")
    report.add_argument(
        "--scene",
        default="empty",
        help="with --walkers: the scene crowds walk in, empty, corridor or office "
        "(default %(default)s)",
    )
    report.add_argument(
        "--walkers",
        type=int,
        default=1,
        help="walkers at once, in [1, 5]; more than 1, or a scene, adds the multi-object "
        "section (default %(default)s)",
    )
    report.add_argument(
        "--crowd-runs",
        type=int,
        default=4,
        help="crowd runs per scanner, in [1, 1000] (default %(default)s)",
    )
    report.add_argument(
        "--real-log",
        action="append",
        default=[],
        metavar="LOG[:TOPIC]",
        help="estimator: also check each landing rule on a real log of a still sensor "
        "(landings per step counted from its scans); repeatable (default: none)",
    )
    report.add_argument(
        "--rates",
        default=None,
        help="estimator: also scan and track the same walks at these rates, comma separated, "
        "each in [5, 100] Hz, e.g. 75,37.5,10 (the laser's beams, range and noise kept; "
        "default: the laser's own rate only)",
    )
    report.add_argument(
        "--crowd-specs",
        default="hokuyo-urg-04lx,sick-lms200-1deg",
        help="laser presets of the crowd runs, comma separated (default %(default)s)",
    )
    report.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/report"),
        help="folder to write (default %(default)s)",
    )
    report.add_argument(
        "--speeds",
        default="1.0,1.3,1.6",
        help="gait: walking speeds at 1.75 m, comma separated, each in [0.3, 2.2] m/s; the "
        "comfortable 1.3 m/s is checked against the goals (default %(default)s)",
    )
    report.add_argument(
        "--heights",
        default="1.6,1.9",
        help="gait: more subjects' heights at 1.3 m/s, comma separated, each in [1.2, 2.2] m "
        "(default %(default)s)",
    )
    report.add_argument(
        "--steps",
        type=int,
        default=10,
        help="gait: steps per walk, in [4, 200] (default %(default)s)",
    )
    from biped.pedestrian.names import DECISION_MODELS

    report.add_argument(
        "--models",
        default=",".join(DECISION_MODELS),
        help="pedestrian: the decision models, comma separated, of "
        f"{', '.join(DECISION_MODELS)} (default %(default)s)",
    )
    report.add_argument(
        "--latency",
        type=float,
        default=0.15,
        help="pedestrian: the walkers' perceptual latency, in [0, 1] s (default %(default)s)",
    )
    report.add_argument(
        "--workers",
        type=int,
        default=max(1, min(4, os.cpu_count() or 1)),
        help="pedestrian: local processes, in [1, 64] (default %(default)s: this machine's "
        "cores, at most 4)",
    )
    add_force_argument(report)


def _add_dataset(commands: Any) -> None:
    dataset = commands.add_parser(
        "dataset",
        help="generate or verify a gait dataset",
        description="Generate N samples (a sampled walker, its ground truth, a robot and its "
        "laser scans) into OUTPUT/samples/NNNNNN/ and a manifest (sha256 and row counts) "
        "written last; `pedlab dataset verify DIR` checks a dataset against its manifest.",
    )
    dataset.add_argument("mode", nargs="?", choices=["verify"], help="verify instead of generating")
    dataset.add_argument("target", nargs="?", type=Path, help="with verify: the dataset folder")
    dataset.add_argument(
        "-n", type=int, default=20, help="samples, in [1, 1000000] (default %(default)s)"
    )
    dataset.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/dataset"),
        help="folder to write (default %(default)s)",
    )
    add_seed_argument(dataset)
    dataset.add_argument(
        "--workers", type=int, default=1, help="local processes, in [1, 64] (default %(default)s)"
    )
    add_spec_argument(dataset)
    dataset.add_argument(
        "--formats",
        default="parquet",
        help="scan formats, comma separated: parquet,mcap (default %(default)s)",
    )
    dataset.add_argument(
        "--scheduler",
        default=None,
        help="Dask distributed scheduler address (tcp://host:port) to run on",
    )
    dataset.add_argument(
        "--scene",
        default="empty",
        help="with it, or --walkers N > 1, every sample is the scene's crowd routes walked by N "
        "sampled walkers, each beam labelled with its walker, leg or item: empty, corridor, "
        "office or a scene file (default %(default)s)",
    )
    dataset.add_argument(
        "--walkers",
        type=int,
        default=1,
        help="walkers in a crowd sample, in [1, 5] (default %(default)s)",
    )
    dataset.add_argument("--resume", action="store_true", help="finish an interrupted dataset")
    dataset.add_argument("--force", action="store_true", help="replace an existing dataset")


def _run_report(args: argparse.Namespace) -> int:
    from common.checks import check_in_range, check_integer

    # Every option is checked whichever report uses it: a value out of range is a mistake.
    if args.trials is None:
        args.trials = 20 if args.what == "pedestrian" else 50
    check_integer("--trials", args.trials, 1, 10000)
    check_in_range("--latency", args.latency, 0.0, 1.0, "s")
    check_integer("--workers", args.workers, 1, 64)
    check_in_range("--noise", args.noise, 0.0, 1.0, "m")
    check_integer("--walkers", args.walkers, 1, 5)
    check_integer("--crowd-runs", args.crowd_runs, 1, 1000)
    check_integer("--steps", args.steps, 4, 200)
    speeds = _numbers("--speeds", args.speeds, 0.3, 2.2, "m/s")
    heights = _numbers("--heights", args.heights, 1.2, 2.2, "m")
    rates = [] if args.rates is None else _numbers("--rates", args.rates, 5.0, 100.0, "Hz")
    if args.what == "gait":
        return _run_gait_report(args, speeds, heights)
    if args.what == "pedestrian":
        return _run_pedestrian_report(args)
    import numpy as np

    from biped.swing import SwingCache, default_cache_folder
    from robot.laser import LaserSpec
    from validation.compare.estimator import (
        run_estimator_rates,
        run_estimator_trial,
        sample_trials,
    )
    from validation.compare.metrics import EstimatorRun
    from validation.progress import ProgressBar
    from validation.reports.crowd import build_crowd_report
    from validation.reports.estimator import write_estimator_report

    outputs = Outputs(folders=[args.output], force=args.force)
    with named_options({"noise_sigma_m": "--noise", "trials": "--trials"}):
        trials = sample_trials(
            args.trials, np.random.default_rng(args.seed), spec=args.spec, noise_sigma_m=args.noise
        )
    crowd_specs = [s.strip() for s in args.crowd_specs.split(",") if s.strip()]
    with_crowd = args.scene != "empty" or args.walkers != 1
    if with_crowd:  # the checks, before any walk is made
        build_crowd_report(args.scene, args.walkers, args.crowd_runs, crowd_specs, dry_run=True)
    real_logs = [_log_and_topic(text) for text in args.real_log]
    for path, _ in real_logs:
        if not path.exists():
            raise ValueError(f"--real-log: no such file or folder: {path}")
    progress = ProgressBar()
    cache = SwingCache(default_cache_folder())
    own_rate = LaserSpec.preset(args.spec).rate_hz
    others = [rate for rate in dict.fromkeys(rates) if not math.isclose(rate, own_rate)]
    by_rate: dict[float, list[dict[str, EstimatorRun]]] = {rate: [] for rate in others}
    walks, runs = [], []
    for k, trial in enumerate(trials):
        progress("trial", k, len(trials))
        walk, run = run_estimator_trial(trial, cache)
        walks.append(walk)
        runs.append(run)
        for rate, at in run_estimator_rates(trial, walk, others).items():
            by_rate[rate].append(at)
    progress("trial", len(trials), len(trials))
    if rates:  # the laser's own rate is the main runs'
        by_rate[own_rate] = runs
    crowd = None
    if with_crowd:
        crowd = build_crowd_report(
            args.scene, args.walkers, args.crowd_runs, crowd_specs, cache=cache, progress=progress
        )
    cadence = None
    if real_logs:
        from validation.compare.cadence import real_log_cadence

        progress("real logs", 0, len(real_logs))
        cadence = real_log_cadence([(str(path), topic) for path, topic in real_logs])
        progress("real logs", len(real_logs), len(real_logs))
    with outputs:
        metrics = write_estimator_report(
            args.output,
            trials,
            walks,
            runs,
            crowd=crowd,
            real_logs=cadence,
            rates=by_rate or None,
        )
    written = sorted(p.name for p in args.output.iterdir() if p.is_file())
    print(f"wrote {args.output}: {', '.join(written)}")
    variants = cast("dict[str, dict[str, float]]", metrics["variants"])
    for name, values in variants.items():
        print(
            f"{name:>18}: hidden RMSE {values['hidden_position_rmse_m'] * 100:.1f} cm (ankle "
            f"{values['hidden_ankle_rmse_m'] * 100:.1f} cm, measured "
            f"{values['visible_ankle_rmse_m'] * 100:.1f} cm), "
            f"stage {values['stage_accuracy'] * 100:.1f} %, landing latency median "
            f"{values['landing_latency_median_s'] * 1000:.0f} ms, precision "
            f"{values['landing_precision'] * 100:.0f} %, "
            f"recall {values['landing_recall'] * 100:.0f} %"
        )
    rate_figures = cast("dict[str, dict[str, dict[str, float]]]", metrics.get("rates", {}))
    for label, by_variant in rate_figures.items():
        cells = ", ".join(
            f"{name} {v['landing_precision']:.2f}/{v['landing_recall']:.2f}"
            for name, v in by_variant.items()
        )
        print(f"{label} Hz landing precision/recall: {cells}")
    for row in cadence or []:
        r = row.result
        print(
            f"{row.log} · {row.rule}: {r.landings} landings for {r.steps} steps counted in "
            f"{r.walking_s:.0f} s of walking ({r.ratio:.2f} a step, {r.on_crest} within 0.1 s "
            "of a step's crest)"
        )
    if crowd is not None:
        for spec, conditions in crowd.pooled.items():
            for condition, figures in conditions.items():
                print(
                    f"{spec} · {condition}: MOTA {figures['mota']:.3f}, ID switches "
                    f"{figures['id_switches_per_1000_scans']:.1f} / 1000 scans, false persons "
                    f"{figures['false_persons']} ({figures['false_persons_on_furniture']} on "
                    "furniture)"
                )
    return 0


def _log_and_topic(text: str) -> tuple[Path, str | None]:
    """``LOG[:TOPIC]``: a log's path and its LaserScan topic (``None``: its only one)."""
    path, colon, topic = text.rpartition(":")
    if not colon or not path or not topic:
        return Path(text), None
    return Path(path), topic


def _numbers(option: str, text: str, low: float, high: float, unit: str) -> list[float]:
    """A comma-separated list of numbers, each in [low, high] (errors name the option)."""
    values = []
    for item in (part.strip() for part in text.split(",")):
        try:
            value = float(item)
        except ValueError:
            raise ValueError(
                f"{option} must be numbers separated by commas, got {text!r}"
            ) from None
        if not (low <= value <= high):
            raise ValueError(f"{option} must be in [{low:g}, {high:g}] {unit}, each, got {value:g}")
        values.append(value)
    return values


def _run_gait_report(args: argparse.Namespace, speeds: list[float], heights: list[float]) -> int:
    from biped.gait import COMFORTABLE_SPEED_MPS, GaitParameters
    from biped.model import HumanModel
    from biped.swing import SwingCache, default_cache_folder
    from biped.walk import Walker
    from robot.model import PowerBot
    from validation.cli.arguments import DEFAULT_HEIGHT_M, DEFAULT_MASS_KG
    from validation.compare.gait import load_normative, measure_walk
    from validation.progress import ProgressBar
    from validation.reports.gait import write_gait_report

    outputs = Outputs(folders=[args.output], force=args.force)
    # The comfortable walk first (the goals are about it), then the other speeds and heights.
    walks = [(DEFAULT_HEIGHT_M, COMFORTABLE_SPEED_MPS)]
    walks += [(DEFAULT_HEIGHT_M, v) for v in speeds]
    walks += [(h, COMFORTABLE_SPEED_MPS) for h in heights]
    walks = list(dict.fromkeys((round(h, 6), round(v, 6)) for h, v in walks))
    normative = load_normative()
    plane = PowerBot.load().laser_height_m
    cache = SwingCache(default_cache_folder())
    progress = ProgressBar()
    figures, trajectories, humans = [], [], []
    for k, (height, speed) in enumerate(walks):
        progress("walk", k, len(walks))
        mass = DEFAULT_MASS_KG * (height / DEFAULT_HEIGHT_M) ** 2  # the same body mass index
        human = HumanModel.for_subject(height, mass)
        gait = GaitParameters.normal(height_m=height, speed_mps=speed)
        walk = Walker(human, gait, cache=cache, section_height_m=plane).walk(args.steps)
        figures.append(measure_walk(human, walk, normative, f"{height:.2f} m at {speed:.1f} m/s"))
        trajectories.append(walk)
        humans.append(human)
    # Before: the plain ballistic walker (a straight stance leg, the stance foot flat until
    # toe-off, the OCP's own toe-off knee), for the laser's view before and after.
    plain = Walker(
        humans[0],
        GaitParameters.normal(height_m=walks[0][0], speed_mps=walks[0][1]),
        cache=cache,
        section_height_m=plane,
        stance_knee=None,
        push_off=None,
    )
    plain_walk = plain.walk(args.steps)
    before = (measure_walk(humans[0], plain_walk, normative, "plain ballistic walker"), plain_walk)
    progress("walk", len(walks), len(walks))
    with outputs:
        metrics = write_gait_report(
            args.output, figures, trajectories, humans[0], normative, before=before
        )
    written = sorted(p.name for p in args.output.iterdir() if p.is_file())
    print(f"wrote {args.output}: {', '.join(written)}")
    for check in metrics["checks"]:
        verdict = "met" if check["met"] else "NOT met"
        print(f"{check['name']}: {check['measured']} (goal {check['goal']}): {verdict}")
    return 0


def _run_dataset(args: argparse.Namespace) -> int:
    from validation.datasets.dataset import DatasetError, generate_dataset, verify_dataset
    from validation.progress import ProgressBar

    try:
        if args.mode == "verify":
            target = args.target or args.output
            problems = verify_dataset(target)
            for problem in problems:
                print(f"{target}/{problem}", file=sys.stderr)
            if problems:
                return 1
            print(f"{target}: every file matches the manifest")
            return 0
        manifest = generate_dataset(
            args.output, args.n, seed=args.seed, workers=args.workers, spec=args.spec,
            formats=[f.strip() for f in args.formats.split(",") if f.strip()],
            resume=args.resume, force=args.force, scheduler=args.scheduler, scene=args.scene,
            walkers=args.walkers, progress=ProgressBar(),
        )  # fmt: skip
    except DatasetError as err:
        raise ValueError(str(err)) from err
    append_run_record(Path(args.output), args, workers=args.workers, scheduler=args.scheduler)
    files = manifest["files"]
    print(f"wrote {args.output}: {args.n} samples, {len(files)} files and manifest.json")  # type: ignore[arg-type]
    return 0


def _run_pedestrian_report(args: argparse.Namespace) -> int:
    from biped.pedestrian.names import DECISION_MODELS
    from biped.swing import default_cache_folder
    from validation.compare.pedestrian import run_pair_validation, run_pedestrian_validation
    from validation.progress import ProgressBar
    from validation.reports.pedestrian import format_targets, write_pedestrian_report

    models = [m.strip() for m in args.models.split(",") if m.strip()]
    unknown = [m for m in models if m not in DECISION_MODELS]
    if unknown or not models:
        raise ValueError(
            f"--models must be some of {', '.join(DECISION_MODELS)}, got {args.models!r}"
        )
    settings: dict[str, object] = {
        "models": models,
        "runs_per_scenario": args.trials,
        "latency_s": args.latency,
        "seed": args.seed,
    }
    with Outputs(folders=[args.output], force=args.force):
        common = {
            "runs": args.trials,
            "seed": args.seed,
            "latency_s": args.latency,
            "workers": args.workers,
            "cache_dir": str(default_cache_folder()),
        }
        rows = run_pedestrian_validation(models, progress=ProgressBar(), **common)
        pairs = run_pair_validation(models, progress=ProgressBar(), **common)
        targets = write_pedestrian_report(args.output, rows, settings=settings, pairs=pairs)
        append_run_record(args.output, args, workers=args.workers)
    print(format_targets(targets), end="")
    written = sorted(p.name for p in args.output.iterdir() if p.is_file())
    print(f"wrote {args.output}: {', '.join(written)}")
    return 0
