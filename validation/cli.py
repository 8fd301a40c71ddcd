"""The ``pedlab`` command.

Every subcommand has defaults that work with no arguments and finish in seconds; ``--help``
says what it writes where. Bad input ends the command with one line on standard error naming
the value and the valid range, exit status 2, and no file written.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import statistics
import sys
import time
from collections.abc import Sequence
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from biped.errors import BipedError
from control.errors import ControlError
from robot.errors import RobotError
from validation import cli_track
from validation.errors import ValidationError

if TYPE_CHECKING:
    from meshcat import Visualizer

    from biped.model import HumanModel

__all__ = ["main"]

_DEFAULT_HEIGHT_M = 1.75
_DEFAULT_MASS_KG = 70.0


def _add_subject_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--height",
        type=float,
        default=_DEFAULT_HEIGHT_M,
        help="standing height, sole to head top, in [1.2, 2.2] m (default %(default)s)",
    )
    parser.add_argument(
        "--mass",
        type=float,
        default=_DEFAULT_MASS_KG,
        help="body mass in [30, 150] kg (default %(default)s)",
    )


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pedlab",
        description="A lab for robot-pedestrian interactive avoidance.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    urdf = commands.add_parser(
        "urdf",
        help="write a model's URDF",
        description="Write a self-contained URDF: FILE, and its meshes in FILE's folder under "
        "<stem>_meshes/.",
    )
    urdf.add_argument("model", choices=["human", "powerbot"], help="which model")
    _add_subject_arguments(urdf)
    urdf.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        help="URDF file to write (default: human.urdf or powerbot.urdf)",
    )

    view = commands.add_parser(
        "view",
        help="show a model in meshcat",
        description="Show a model in meshcat: live in the browser (the URL is printed; Ctrl-C "
        "stops), or with --html as one self-contained page that opens offline.",
    )
    view.add_argument(
        "target",
        help="'human' for the model, a gait file (.parquet) to replay its walk, or an "
        "encounter folder (from `pedlab encounter`) to replay the closed loop",
    )
    _add_subject_arguments(view)
    view.add_argument("--html", type=Path, default=None, help="write this page instead of serving")

    gait = commands.add_parser(
        "gait",
        help="generate a walk: whole-body ground truth from ballistic swings",
        description="Walk a subject from standing through --steps steps (a half step first "
        "and last) and write the ground truth to FILE.parquet: q(t), ankle paths, the legs' "
        "sections at 0.1 m, gait events and stages. --html also writes an animated page.",
    )
    gait.add_argument(
        "--step-length",
        type=float,
        default=0.7,
        help="step length, heel to opposite heel [m] (default %(default)s)",
    )
    gait.add_argument(
        "--period", type=float, default=1.1, help="gait cycle, two steps [s] (default %(default)s)"
    )
    gait.add_argument("--steps", type=int, default=10, help="number of steps (default %(default)s)")
    gait.add_argument(
        "--width", type=float, default=0.1, help="step width [m] (default %(default)s)"
    )
    _add_subject_arguments(gait)
    gait.add_argument(
        "--rate", type=float, default=100.0, help="samples per second (default %(default)s)"
    )
    gait.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("gait.parquet"),
        help="Parquet file to write (default %(default)s)",
    )
    gait.add_argument("--html", type=Path, default=None, help="also write an animated page")

    cli_track.add_parser(commands)

    report = commands.add_parser(
        "report",
        help="accuracy reports",
        description="report estimator: sample walkers (the seed's 0.7 m and 0.4 m strides "
        "first), scan them from a standing PowerBot, track them with the seed's filter (A_ave "
        "as written and consistent) and the constant-velocity baseline, and write report.html, "
        "the plots (PNG) and metrics.json to the output folder.",
    )
    report.add_argument("what", choices=["estimator"], help="which report")
    report.add_argument("--trials", type=int, default=50, help="walkers (default %(default)s)")
    report.add_argument(
        "--spec", default="sick-lms200-1deg", help="laser preset (default %(default)s)"
    )
    report.add_argument(
        "--noise", type=float, default=0.005, help="range noise sigma [m] (default %(default)s)"
    )
    report.add_argument("--seed", type=int, default=0, help="sampling seed (default %(default)s)")
    report.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/report"),
        help="folder to write (default %(default)s)",
    )

    dataset = commands.add_parser(
        "dataset",
        help="generate or verify a gait dataset",
        description="Generate N samples (a sampled walker, its ground truth, a robot and its "
        "laser scans) into OUTPUT/samples/NNNNNN/ and a manifest (sha256 and row counts) "
        "written last; `pedlab dataset verify DIR` checks a dataset against its manifest.",
    )
    dataset.add_argument("mode", nargs="?", choices=["verify"], help="verify instead of generating")
    dataset.add_argument("target", nargs="?", type=Path, help="with verify: the dataset folder")
    dataset.add_argument("-n", type=int, default=20, help="samples (default %(default)s)")
    dataset.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/dataset"),
        help="folder to write (default %(default)s)",
    )
    dataset.add_argument("--seed", type=int, default=0, help="seed (default %(default)s)")
    dataset.add_argument(
        "--workers", type=int, default=1, help="local processes (default %(default)s)"
    )
    dataset.add_argument(
        "--spec", default="sick-lms200-1deg", help="laser preset (default %(default)s)"
    )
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
    dataset.add_argument("--resume", action="store_true", help="finish an interrupted dataset")
    dataset.add_argument("--force", action="store_true", help="replace an existing dataset")

    scan = commands.add_parser(
        "scan",
        help="scan a recorded walk with the PowerBot's laser",
        description="Replay a gait file and scan it from the PowerBot's laser (0.1 m above the "
        "floor, from the URDF). The robot starts at --robot-x/--robot-y/--robot-yaw and keeps "
        "--robot-speed and --robot-turn-rate (a pose, or a straight or circular path). Writes "
        "ROS 2 LaserScan messages on /scan and the robot pose on /tf to FILE.mcap.",
    )
    scan.add_argument(
        "--gait",
        type=Path,
        default=None,
        help="gait file from `pedlab gait` (default: a normal walk of 6 steps, made now)",
    )
    scan.add_argument(
        "--spec", default="sick-lms200-1deg", help="laser preset (default %(default)s)"
    )
    scan.add_argument("--noise", type=float, default=None, help="range noise sigma [m]")
    scan.add_argument("--dropout", type=float, default=None, help="dropout probability")
    scan.add_argument(
        "--robot-x", type=float, default=5.0, help="start x [m] (default %(default)s)"
    )
    scan.add_argument(
        "--robot-y", type=float, default=0.0, help="start y [m] (default %(default)s)"
    )
    scan.add_argument(
        "--robot-yaw",
        type=float,
        default=180.0,
        help="start heading [deg], 180 faces the walker (default %(default)s)",
    )
    scan.add_argument("--robot-speed", type=float, default=0.0, help="forward speed [m/s]")
    scan.add_argument("--robot-turn-rate", type=float, default=0.0, help="turn rate [deg/s]")
    scan.add_argument("--seed", type=int, default=0, help="noise seed (default %(default)s)")
    scan.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("scans.mcap"),
        help="MCAP file to write (default %(default)s)",
    )

    demo = commands.add_parser(
        "demo",
        help="run the main job",
        description="The main job: the seed's experiment in closed loop with voluntary "
        "guidance (`pedlab encounter`, into OUTPUT/encounter/: report.html, replay.html, ...), "
        "after the default human's URDF (human.urdf, human_meshes/) and its meshcat page "
        "(human.html), and a normal walk of 8 steps (gait.parquet) with its animated page "
        "(gait.html), all in the output folder.",
    )
    demo.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/demo"),
        help="folder to write (default %(default)s)",
    )

    encounter = commands.add_parser(
        "encounter",
        help="run one robot-pedestrian encounter in closed loop",
        description="Run one encounter in closed loop at the laser's rate: the reactive "
        "pedestrian (whole body, deciding at its landings), the PowerBot's laser, the tracker "
        "(scans only) and a controller. With no arguments: the seed's experiment (goal 5 m "
        "ahead, the pedestrian starting there, face to face) with voluntary guidance. Prints "
        "the outcome and writes to the output folder report.html (top view, a Fig. 9-style "
        "plot, separation, the pedestrian's decisions), the PNGs, outcome.json, run.parquet + "
        "run.json (replay with `pedlab view DIR`) and replay.html (meshcat, offline).",
    )
    encounter.add_argument(
        "--scenario", default="head-on", help="scenario name (default %(default)s)"
    )
    encounter.add_argument(
        "--controller", default="guidance", help="controller name (default %(default)s)"
    )
    encounter.add_argument("--seed", type=int, default=0, help="run seed (default %(default)s)")
    encounter.add_argument(
        "--p-comply", type=float, default=None, help="the pedestrian's compliance, in [0, 1]"
    )
    encounter.add_argument(
        "--p-right", type=float, default=None, help="its preference for the right, in [0, 1]"
    )
    encounter.add_argument(
        "--noise", type=float, default=None, help="range noise sigma [m] (default: the preset's)"
    )
    encounter.add_argument(
        "--no-replay", action="store_true", help="skip replay.html (the slowest file)"
    )
    encounter.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/encounter"),
        help="folder to write (default %(default)s)",
    )

    evaluate = commands.add_parser(
        "evaluate",
        help="compare the controllers by Monte Carlo on shared seeds",
        description="Sample --trials encounters (walker, offset, angle, p_comply, p_right, "
        "noise) and run every controller on each with the same pedestrian and sensor noise. "
        "Prints the side-by-side table (rates with Clopper-Pearson 95 %% intervals) and writes "
        "results.parquet (one row per run), summary.json, table.md, the sensitivity plots "
        "and report.html to the output folder. Runs on local processes, or on a Dask cluster "
        "with --scheduler; the same seed gives the same table either way.",
    )
    evaluate.add_argument(
        "--trials",
        type=int,
        default=300,
        help="trials (default %(default)s: 1500 runs, about 25 min on two cores)",
    )
    evaluate.add_argument(
        "--controllers",
        default="all",
        help="comma-separated names, or 'all' (default %(default)s)",
    )
    evaluate.add_argument("--seed", type=int, default=0, help="seed (default %(default)s)")
    evaluate.add_argument(
        "--scenario", default="head-on", help="the scenario the trials vary (default %(default)s)"
    )
    evaluate.add_argument(
        "--workers",
        type=int,
        default=max(1, min(4, os.cpu_count() or 1)),
        help="local processes (default %(default)s: this machine's cores, at most 4)",
    )
    evaluate.add_argument(
        "--scheduler",
        default=None,
        help="Dask distributed scheduler address (tcp://host:port) to run on",
    )
    evaluate.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/evaluate"),
        help="folder to write (default %(default)s)",
    )

    commands.add_parser(
        "bench",
        help="time pedlab's pieces against named peers",
        description="Print benchmark figures (best of several rounds, one core) as a table.",
    )
    return parser


def _human(args: argparse.Namespace) -> HumanModel:
    from biped.model import HumanModel  # imported late: `pedlab --help` stays instant

    return HumanModel.for_subject(args.height, args.mass)


def _run_urdf(args: argparse.Namespace) -> int:
    if args.model == "powerbot":
        from robot.model import PowerBot

        path = PowerBot.export_urdf(args.output or Path("powerbot.urdf"))
        robot = PowerBot.load()
        print(
            f"wrote {path} ({robot.mass_kg:.0f} kg, {robot.length_m:.3f} x {robot.width_m:.3f} m, "
            f"laser {robot.laser_height_m:.3f} m above the floor)"
        )
        return 0
    human = _human(args)
    path = human.export_urdf(args.output or Path("human.urdf"))
    print(
        f"wrote {path} ({human.total_mass_kg():.2f} kg, {human.height_m:.3f} m) "
        f"and {path.parent / (path.stem + '_meshes')}/"
    )
    return 0


def _run_view(args: argparse.Namespace) -> int:
    from validation import viewer

    if args.target == "human":
        human = _human(args)
        if args.html is not None:
            print(f"wrote {viewer.write_human_page(human, args.html)}")
            return 0
        with viewer.open_visualizer(quiet=True) as vis:
            viewer.add_human(vis, human)
            viewer.set_human_pose(vis, human, human.neutral_configuration())
            return _serve(vis, "the human")
    path = Path(args.target)
    if path.is_dir():
        from validation.simulation import load_record

        if not (path / "run.json").is_file():
            raise ValueError(f"{path} holds no encounter (run.json): run `pedlab encounter -o DIR`")
        record = load_record(path)
        if args.html is not None:
            print(f"wrote {viewer.write_encounter_page(record, args.html)}")
            return 0
        with viewer.open_visualizer(quiet=True) as vis:
            viewer.add_encounter_animation(vis, record)
            return _serve(vis, f"the encounter in {path}")
    if path.suffix != ".parquet" or not path.is_file():
        raise ValueError(
            f"view target must be 'human', an existing .parquet file or an encounter folder, "
            f"got {path}"
        )
    from biped.model import HumanModel
    from biped.trajectory import GaitTrajectory

    trajectory = GaitTrajectory.load(path)
    if args.html is not None:
        print(f"wrote {viewer.write_gait_page(trajectory, args.html)}")
        return 0
    with viewer.open_visualizer(quiet=True) as vis:
        human = HumanModel.for_subject(trajectory.height_m, trajectory.mass_kg)
        viewer.add_gait_animation(vis, human, trajectory)
        return _serve(vis, f"the walk in {path}")


def _serve(vis: Visualizer, what: str) -> int:
    print(f"meshcat is showing {what} at {vis.url()}  (Ctrl-C stops)")
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    return 0


def _run_gait(args: argparse.Namespace) -> int:
    from biped.gait import GaitParameters
    from biped.walker import Walker
    from validation.progress import ProgressBar

    gait = GaitParameters.from_step(args.step_length, args.period, step_width_m=args.width)
    from robot.model import PowerBot

    laser_height = PowerBot.load().laser_height_m
    walker = Walker(_human(args), gait, rate_hz=args.rate, section_height_m=laser_height)
    trajectory = walker.walk(walker.straight_plan(args.steps), progress=ProgressBar())
    path = trajectory.save(args.output)
    strikes = len(trajectory.events_of("heel_strike"))
    print(
        f"wrote {path}: {len(trajectory.time_s)} samples, {trajectory.time_s[-1]:.2f} s, "
        f"{strikes} heel strikes, {gait.speed_mps:.2f} m/s"
    )
    if args.html is not None:
        from validation import viewer

        print(f"wrote {viewer.write_gait_page(trajectory, args.html)}")
    return 0


def _run_demo(args: argparse.Namespace) -> int:
    from biped.gait import GaitParameters
    from biped.model import HumanModel
    from biped.walker import Walker
    from validation import viewer
    from validation.progress import ProgressBar

    human = HumanModel.for_subject(_DEFAULT_HEIGHT_M, _DEFAULT_MASS_KG)
    urdf = human.export_urdf(args.output / "human.urdf")
    page = viewer.write_human_page(human, args.output / "human.html")
    print(f"wrote {urdf}, {urdf.parent / 'human_meshes'}/ and {page}")
    from robot.model import PowerBot

    walker = Walker(
        human,
        GaitParameters.normal(height_m=_DEFAULT_HEIGHT_M),
        section_height_m=PowerBot.load().laser_height_m,
    )
    walk = walker.walk(8, progress=ProgressBar())
    gait = walk.save(args.output / "gait.parquet")
    gait_page = viewer.write_gait_page(walk, args.output / "gait.html")
    print(f"wrote {gait} ({walk.time_s[-1]:.1f} s of walking) and {gait_page}")
    # The main job: the seed's experiment in closed loop, with voluntary guidance.
    encounter = _build_parser().parse_args(["encounter", "-o", str(args.output / "encounter")])
    return _run_encounter(encounter)


def _run_encounter(args: argparse.Namespace) -> int:
    from biped.ballistic import SwingCache
    from control import make_controller
    from validation.encounter import write_encounter_report
    from validation.scenario import scenario
    from validation.simulation import run_encounter

    chosen = scenario(args.scenario)
    changes: dict[str, Any] = {}
    if args.p_comply is not None:
        changes["p_comply"] = args.p_comply
    if args.p_right is not None:
        changes["p_right"] = args.p_right
    if changes:
        chosen = dataclasses.replace(
            chosen, pedestrian=dataclasses.replace(chosen.pedestrian, **changes)
        )
    if args.noise is not None:
        chosen = dataclasses.replace(chosen, noise_sigma_m=args.noise)
    controller = make_controller(args.controller)
    # Swing solutions are kept in the output folder: a second run there skips the OCPs.
    cache = SwingCache(args.output / "swing-cache")
    record = run_encounter(chosen, controller, seed=args.seed, cache=cache)
    outcome = write_encounter_report(record, args.output, replay=not args.no_replay)
    turn = (
        f"turn start {outcome.turn_start_s:.2f} s, {outcome.turn_after_true_landing_s * 1000:+.0f}"
        f" ms from the true landing, {outcome.turn_after_estimated_landing_scans:.0f} scans "
        f"after the tracker's"
        if math.isfinite(outcome.turn_start_s)
        else "no turn"
    )
    print(
        f"{record.controller} in {chosen.name} (seed {args.seed}): {outcome.outcome}"
        f" ({record.end}); minimum separation {outcome.min_separation_m:.2f} m, "
        f"{outcome.intimate_s:.2f} s intimate, {outcome.personal_s:.2f} s personal; time to "
        f"goal {outcome.time_to_goal_s:.2f} s; {turn}; {outcome.dances} dances; "
        f"{record.duration_s:.1f} s simulated at {record.real_time_factor:.1f}x real time"
    )
    print(f"wrote {args.output / 'report.html'}")
    return 0


def _run_evaluate(args: argparse.Namespace) -> int:
    from control import CONTROLLERS
    from validation.evaluation import evaluate, format_table, write_evaluation_report
    from validation.progress import ProgressBar

    names = list(CONTROLLERS) if args.controllers == "all" else args.controllers.split(",")
    cache = args.output / "swing-cache"
    rows, timings = evaluate(
        args.trials,
        names,
        seed=args.seed,
        workers=args.workers,
        scheduler=args.scheduler,
        cache_dir=str(cache),
        base=args.scenario,
        progress=ProgressBar(),
    )
    settings = {
        "trials": args.trials,
        "controllers": names,
        "seed": args.seed,
        "base": args.scenario,
    }
    summary = write_evaluation_report(args.output, rows, settings=settings, timings=timings)
    print(format_table(summary), end="")
    factors = [float(cast(float, t["real_time_factor"])) for t in timings if t["real_time_factor"]]
    print(f"closed loop: median {statistics.median(factors):.1f}x real time per run")
    print(f"wrote {args.output / 'report.html'}")
    return 0


def _run_bench(args: argparse.Namespace) -> int:
    from validation.bench import format_results, run_benchmarks

    print(format_results(run_benchmarks()))
    return 0


def _run_scan(args: argparse.Namespace) -> int:
    import math

    import numpy as np

    from biped.trajectory import GaitTrajectory
    from robot.base import BaseState, DriveLimits
    from robot.laser import LaserSpec
    from robot.log import write_scans
    from robot.model import PowerBot
    from robot.survey import out_of_plane_fraction, rear_leg_hidden_fraction, scan_walk

    changes = {}
    if args.noise is not None:
        changes["noise_sigma_m"] = args.noise
    if args.dropout is not None:
        changes["dropout_probability"] = args.dropout
    spec = LaserSpec.preset(args.spec, **changes)
    if args.gait is None:
        from biped.gait import GaitParameters
        from biped.model import HumanModel
        from biped.walker import Walker

        walker = Walker(
            HumanModel.for_subject(_DEFAULT_HEIGHT_M, _DEFAULT_MASS_KG),
            GaitParameters.normal(height_m=_DEFAULT_HEIGHT_M),
            section_height_m=PowerBot.load().laser_height_m,
        )
        walk = walker.walk(6)
    elif not args.gait.is_file():
        raise ValueError(f"--gait must be an existing gait file, got {args.gait}")
    else:
        walk = GaitTrajectory.load(args.gait)
    for option, value in (
        ("--robot-x", args.robot_x),
        ("--robot-y", args.robot_y),
        ("--robot-yaw", args.robot_yaw),
    ):
        if not math.isfinite(value):
            raise ValueError(f"{option} must be a finite number, got {value}")
    limits = DriveLimits()
    if abs(args.robot_speed) > limits.max_speed_mps:
        raise ValueError(
            f"--robot-speed must be in [-{limits.max_speed_mps:g}, {limits.max_speed_mps:g}] "
            f"m/s, got {args.robot_speed:g}"
        )
    max_turn = math.degrees(limits.max_turn_rate_radps)
    if abs(args.robot_turn_rate) > max_turn:
        raise ValueError(
            f"--robot-turn-rate must be in [-{max_turn:g}, {max_turn:g}] deg/s, "
            f"got {args.robot_turn_rate:g}"
        )
    start = BaseState(
        args.robot_x,
        args.robot_y,
        math.radians(args.robot_yaw),
        args.robot_speed,
        math.radians(args.robot_turn_rate),
    )
    scans = scan_walk(walk, spec, start, np.random.default_rng(args.seed))
    offset = PowerBot.load().transform_laser_to_base[:3, 3]
    path = write_scans(args.output, [s.logged for s in scans], laser_in_base=tuple(offset))
    names = {0: "double support", 1: "stage 1", 2: "stage 2", 3: "stage 3", 4: "stage 4"}

    def by_stage(fractions: dict[int, float]) -> str:
        return ", ".join(f"{names[k]} {100 * v:.0f} %" for k, v in fractions.items())

    print(f"wrote {path}: {len(scans)} scans of {spec.beams} beams at {spec.rate_hz:g} Hz")
    hidden = by_stage(rear_leg_hidden_fraction(scans))
    print(f"rear leg hidden (both feet in the scan plane): {hidden}")
    print(f"a foot above the scan plane: {by_stage(out_of_plane_fraction(scans))}")
    return 0


def _run_dataset(args: argparse.Namespace) -> int:
    from validation.dataset import DatasetError, generate_dataset, verify_dataset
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
            resume=args.resume, force=args.force, scheduler=args.scheduler,
            progress=ProgressBar(),
        )  # fmt: skip
    except DatasetError as err:
        raise ValueError(str(err)) from err
    files = manifest["files"]
    print(f"wrote {args.output}: {args.n} samples, {len(files)} files and manifest.json")  # type: ignore[arg-type]
    return 0


def _run_report(args: argparse.Namespace) -> int:
    import numpy as np

    from biped.ballistic import SwingCache
    from robot.laser import LaserSpec
    from validation.progress import ProgressBar
    from validation.report import run_estimator_trial, sample_trials, write_estimator_report

    if not (1 <= args.trials <= 10_000):
        raise ValueError(f"trials must be in [1, 10000], got {args.trials}")
    LaserSpec.preset(args.spec, noise_sigma_m=args.noise)  # refuse a bad spec before the work
    trials = sample_trials(
        args.trials, np.random.default_rng(args.seed), spec=args.spec, noise_sigma_m=args.noise
    )
    progress = ProgressBar()
    cache = SwingCache()
    walks, runs = [], []
    for k, trial in enumerate(trials):
        progress("trial", k, len(trials))
        walk, run = run_estimator_trial(trial, cache)
        walks.append(walk)
        runs.append(run)
    progress("trial", len(trials), len(trials))
    metrics = write_estimator_report(args.output, trials, walks, runs)
    print(f"wrote {args.output / 'report.html'}, metrics.json and the plots")
    variants = cast("dict[str, dict[str, float]]", metrics["variants"])
    for name, values in variants.items():
        print(
            f"{name:>18}: hidden RMSE {values['hidden_position_rmse_m'] * 100:.1f} cm, "
            f"stage {values['stage_accuracy'] * 100:.1f} %, landing latency median "
            f"{values['landing_latency_median_s'] * 1000:.0f} ms, precision "
            f"{values['landing_precision'] * 100:.0f} %, "
            f"recall {values['landing_recall'] * 100:.0f} %"
        )
    return 0


_COMMANDS = {
    "dataset": _run_dataset,
    "track": cli_track.run,
    "report": _run_report,
    "urdf": _run_urdf,
    "scan": _run_scan,
    "view": _run_view,
    "gait": _run_gait,
    "demo": _run_demo,
    "bench": _run_bench,
    "encounter": _run_encounter,
    "evaluate": _run_evaluate,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``pedlab`` with ``argv`` (default: the process's arguments); returns the exit status."""
    args = _build_parser().parse_args(argv)
    try:
        return _COMMANDS[args.command](args)
    except (ValueError, BipedError, RobotError, ControlError, ValidationError) as err:
        print(f"pedlab {args.command}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # an output path that is a folder, a read-only disk, a lost socket
        where = f": {err.filename}" if err.filename else ""
        print(f"pedlab {args.command}: error: {err.strerror or err}{where}", file=sys.stderr)
        return 2
    except BrokenProcessPool as err:  # a worker process died (killed, out of memory)
        print(f"pedlab {args.command}: error: a worker process died: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
