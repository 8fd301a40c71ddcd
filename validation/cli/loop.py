"""``pedlab demo``, ``encounter`` and ``evaluate``: the closed loop, once or by Monte Carlo."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import statistics
from pathlib import Path
from typing import Any, cast

from validation.cli.arguments import (
    CONTROLLER_NAMES,
    DEFAULT_HEIGHT_M,
    DEFAULT_MASS_KG,
    SCENARIO_NAMES,
    Outputs,
    Runner,
    add_force_argument,
    add_seed_argument,
    append_run_record,
)

__all__ = ["register"]


def register(commands: Any) -> dict[str, Runner]:
    """Add ``demo``, ``encounter``, ``evaluate`` to the CLI's subcommands; returns their runners."""
    _add_demo(commands)
    _add_encounter(commands)
    _add_evaluate(commands)
    return {"demo": _run_demo, "encounter": _run_encounter, "evaluate": _run_evaluate}


def _add_demo(commands: Any) -> None:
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
    add_force_argument(demo)


def _add_crowd(parser: Any) -> None:
    """``--scene`` and ``--walkers``, shared by ``encounter`` and ``evaluate``."""
    parser.add_argument(
        "--scene",
        default="empty",
        help="walls and furniture: empty, corridor, office, or a scene file (TOML; default "
        "%(default)s)",
    )
    parser.add_argument(
        "--walkers",
        type=int,
        default=1,
        help="people in the scene, in [1, 3]: the head-on pedestrian and up to two walking the "
        "scene's routes (default %(default)s)",
    )


def _add_walker_model(parser: Any, *, several: bool = False) -> None:
    """``--walker-model`` and ``--latency``, shared by ``encounter`` and ``evaluate``.

    With ``several``, each takes a comma-separated list (``evaluate``: one evaluation per
    model and latency).
    """
    from biped.pedestrian.names import DECISION_MODELS, DEFAULT_LATENCY_S, DEFAULT_MODEL

    lists = (
        "; comma separated, one evaluation per model and latency into OUTPUT/<model>-<τ>s/ "
        "and the table of them all in OUTPUT/models.md"
        if several
        else ""
    )
    parser.add_argument(
        "--walker-model",
        default=DEFAULT_MODEL,
        help="the pedestrian's decision model: seed (decides at its landings from the robot's "
        "turning, the seed's hypothesis), mpd (minimal predicted distance regulation, "
        "Olivier et al.: steers its heading and speed a step ahead), social-force "
        "(the social force model as Moussaïd et al. 2009 fitted it) or orca (optimal "
        f"reciprocal collision avoidance, van den Berg et al. 2011){lists} (default "
        "%(default)s: the model that meets the pedestrian targets)",
        **({} if several else {"choices": DECISION_MODELS}),
    )
    parser.add_argument(
        "--latency",
        type=str if several else float,
        default=str(DEFAULT_LATENCY_S) if several else DEFAULT_LATENCY_S,
        help="the pedestrian's perceptual latency, in [0, 1] s: it acts on the robot as it "
        f"was this long ago (people: ~0.15 s){lists and '; comma separated'} (default "
        "%(default)s)",
    )


def walker_settings(models: str, latencies: str) -> list[tuple[str, float]]:
    """The (model, latency) pairs of ``--walker-model a,b --latency x,y``, models first.

    Raises:
        ValueError: For an unknown model, a latency that is not a number in [0, 1] s, or
            one given twice.
    """
    from biped.pedestrian.names import DECISION_MODELS
    from common.checks import check_in_range

    names = [name.strip() for name in models.split(",")]
    for name in names:
        if name not in DECISION_MODELS:
            raise ValueError(
                f"--walker-model must be some of {', '.join(DECISION_MODELS)}, comma "
                f"separated, got {name!r}"
            )
    values = []
    for text in latencies.split(","):
        try:
            value = float(text)
        except ValueError:
            raise ValueError(
                f"--latency must be numbers in [0, 1] s, comma separated, got {text.strip()!r}"
            ) from None
        check_in_range("--latency", value, 0.0, 1.0, "s")
        values.append(value)
    if len(set(names)) < len(names) or len(set(values)) < len(values):
        raise ValueError(f"--walker-model {models} --latency {latencies}: a value given twice")
    return [(name, value) for name in names for value in values]


def walker_folder(model: str, latency_s: float) -> str:
    """The sub-folder of one model and latency in an evaluation of several."""
    return f"{model}-{latency_s:g}s"


def _add_encounter(commands: Any) -> None:
    encounter = commands.add_parser(
        "encounter",
        help="run one robot-pedestrian encounter in closed loop",
        description="Run one encounter in closed loop at the laser's rate: the "
        "pedestrian (whole body, its decision model seeing the robot 0.15 s late), the "
        "PowerBot's laser, the tracker "
        "(scans only) and a controller. With no arguments: the seed's experiment (goal 5 m "
        "ahead, the pedestrian starting there, face to face) with voluntary guidance. Prints "
        "the outcome and writes to the output folder report.html (top view, a Fig. 9-style "
        "plot, separation, the pedestrian's decisions), the PNGs, outcome.json, run.parquet + "
        "run.json (replay with `pedlab view DIR`), timing.json (the wall clock), replay.html "
        "(meshcat, offline) and a line in runs.jsonl (the command line).",
    )
    encounter.add_argument(
        "--scenario",
        default="head-on",
        help=f"scenario: {', '.join(SCENARIO_NAMES)} (default %(default)s)",
    )
    encounter.add_argument(
        "--controller",
        default="guidance",
        help=f"controller: {', '.join(CONTROLLER_NAMES)} (default %(default)s)",
    )
    add_seed_argument(encounter, "run seed")
    encounter.add_argument(
        "--p-comply",
        type=float,
        default=None,
        help="the pedestrian's compliance, in [0, 1] (the seed's walker; default: the scenario's)",
    )
    encounter.add_argument(
        "--p-right",
        type=float,
        default=None,
        help="its preference for the right, in [0, 1] (default: the scenario's)",
    )
    encounter.add_argument(
        "--noise",
        type=float,
        default=None,
        help="range noise sigma, in [0, 0.2] m (default: the preset's)",
    )
    _add_crowd(encounter)
    _add_walker_model(encounter)
    encounter.add_argument(
        "--estimator",
        choices=["tracker", "oracle"],
        default="tracker",
        help="tracker: the persons from the scans; oracle: the true legs, stages and landings "
        "from past gait events only, to tell the controller's failures from the estimator's "
        "(default %(default)s)",
    )
    encounter.add_argument(
        "--oracle-delay",
        type=float,
        default=0.0,
        help="with --estimator oracle: how late it learns of each gait event, in [0, 1] s "
        "(default %(default)s)",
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
    add_force_argument(encounter)


def _add_evaluate(commands: Any) -> None:
    evaluate = commands.add_parser(
        "evaluate",
        help="compare the controllers by Monte Carlo on shared seeds",
        description="Sample --trials encounters (walker, offset, angle, p_comply, p_right, "
        "noise) and run every controller on each with the same pedestrian and sensor noise. "
        "Prints the side-by-side table (rates with Clopper-Pearson 95 % intervals) and writes "
        "results.parquet (one row per run), summary.json, table.md, the sensitivity plots, "
        "report.html, timings.json and a line in runs.jsonl (the command line, the workers) "
        "to the output folder. Runs on local processes, or on a Dask cluster "
        "with --scheduler; the same seed gives the same table either way.",
    )
    evaluate.add_argument(
        "--trials",
        type=int,
        default=300,
        help="trials, in [1, 100000] (default %(default)s: 1500 runs, about 30 min on two cores)",
    )
    evaluate.add_argument(
        "--controllers",
        default="all",
        help=f"comma-separated, of {', '.join(CONTROLLER_NAMES)}; or 'all' (default %(default)s)",
    )
    add_seed_argument(evaluate)
    evaluate.add_argument(
        "--scenario",
        default="head-on",
        help=f"the scenario the trials vary: {', '.join(SCENARIO_NAMES)} (default %(default)s)",
    )
    _add_crowd(evaluate)
    _add_walker_model(evaluate, several=True)
    evaluate.add_argument(
        "--estimator",
        choices=["tracker", "oracle"],
        default="tracker",
        help="what estimates the persons in every run: tracker (the scans) or oracle (the true "
        "legs, stages and landings from past gait events) (default %(default)s)",
    )
    evaluate.add_argument(
        "--oracle-delay",
        type=float,
        default=0.0,
        help="with --estimator oracle: how late it learns of each gait event, in [0, 1] s "
        "(default %(default)s)",
    )
    evaluate.add_argument(
        "--landing-rule",
        choices=["speed", "footprint", "change"],  # LandingRule values (imported late)
        default=None,
        help="the tracker's landing rule (default: the tracker's default, the seed's speed rule)",
    )
    evaluate.add_argument(
        "--workers",
        type=int,
        default=max(1, min(4, os.cpu_count() or 1)),
        help="local processes, in [1, 64] (default %(default)s: this machine's cores, at most 4)",
    )
    evaluate.add_argument(
        "--scheduler",
        default=None,
        help="Dask distributed scheduler address (tcp://host:port) to run on",
    )
    evaluate.add_argument(
        "--resume",
        action="store_true",
        help="finish an interrupted evaluation in the output folder, or extend a finished one "
        "to more --trials (the settings but --trials must be the same): runs made are kept",
    )
    evaluate.add_argument(
        "--force", action="store_true", help="replace an evaluation in the output folder"
    )
    evaluate.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/evaluate"),
        help="folder to write (default %(default)s)",
    )


def _run_demo(args: argparse.Namespace) -> int:
    from biped.gait import GaitParameters
    from biped.model import HumanModel
    from biped.walk import Walker
    from validation import viewer
    from validation.progress import ProgressBar

    with Outputs(folders=[args.output], force=args.force):  # a failed demo leaves none
        human = HumanModel.for_subject(DEFAULT_HEIGHT_M, DEFAULT_MASS_KG)
        urdf = human.export_urdf(args.output / "human.urdf")
        page = viewer.write_human_page(human, args.output / "human.html")
        print(f"wrote {urdf}, {urdf.parent / 'human_meshes'}/ and {page}")
        from robot.model import PowerBot

        walker = Walker(
            human,
            GaitParameters.normal(height_m=DEFAULT_HEIGHT_M),
            section_height_m=PowerBot.load().laser_height_m,
        )
        walk = walker.walk(8, progress=ProgressBar())
        gait = walk.save(args.output / "gait.parquet")
        gait_page = viewer.write_gait_page(walk, args.output / "gait.html")
        print(f"wrote {gait} ({walk.time_s[-1]:.1f} s of walking) and {gait_page}")
        # The main job: the seed's experiment in closed loop, with voluntary guidance.
        parser = argparse.ArgumentParser(prog="pedlab")
        _add_encounter(parser.add_subparsers(dest="command"))
        # The demo's folder is checked: its encounter replaces the last demo's.
        encounter = parser.parse_args(
            ["encounter", "--force", "-o", str(args.output / "encounter")]
        )
        return _run_encounter(encounter)


def _run_encounter(args: argparse.Namespace) -> int:
    from biped.swing import SwingCache, default_cache_folder
    from common.checks import check_in_range
    from control import make_controller
    from validation.reports.encounter import write_encounter_report
    from validation.run.scenario import scenario
    from validation.run.simulation import run_encounter

    chosen = scenario(args.scenario, scene=args.scene, walkers=args.walkers)
    check_in_range("--latency", args.latency, 0.0, 1.0, "s")
    changes: dict[str, Any] = {"model": args.walker_model, "latency_s": args.latency}
    if args.p_comply is not None:
        changes["p_comply"] = args.p_comply
    if args.p_right is not None:
        changes["p_right"] = args.p_right
    chosen = dataclasses.replace(
        chosen, pedestrian=dataclasses.replace(chosen.pedestrian, **changes)
    )
    if args.noise is not None:
        # A negative noise means "the preset's" inside a scenario; typed, it is a mistake.
        check_in_range("--noise", args.noise, 0.0, 0.2, "m")
        chosen = dataclasses.replace(chosen, noise_sigma_m=args.noise)
    check_in_range("--oracle-delay", args.oracle_delay, 0.0, 1.0, "s")
    controller = make_controller(args.controller)
    outputs = Outputs(folders=[args.output], force=args.force)
    with outputs:
        # Solved swings are kept for every later run (biped.swing.default_cache_folder).
        cache = SwingCache(default_cache_folder())
        record = run_encounter(
            chosen,
            controller,
            seed=args.seed,
            cache=cache,
            estimator=args.estimator,
            oracle_delay_s=args.oracle_delay,
        )
        if args.no_replay:  # no replay of an earlier run is left beside this one
            (args.output / "replay.html").unlink(missing_ok=True)
        outcome = write_encounter_report(record, args.output, replay=not args.no_replay)
        append_run_record(args.output, args, wall_s=record.wall_s)
    turn = (
        f"turn start {outcome.turn_start_s:.2f} s, {outcome.turn_after_true_landing_s * 1000:+.0f}"
        f" ms from the true landing, {outcome.turn_after_estimated_landing_scans:.0f} scans "
        f"after the {record.estimator.split('+')[0]}'s"
        if math.isfinite(outcome.turn_start_s)
        else "no turn"
    )
    goal = (
        f"time to goal {outcome.time_to_goal_s:.2f} s"
        if math.isfinite(outcome.time_to_goal_s)
        else "the goal not reached"
    )
    print(
        f"{record.controller} in {chosen.name} (seed {args.seed}"
        f"{'' if record.estimator == 'tracker' else ', ' + record.estimator}): {outcome.outcome}"
        f" ({record.end}); minimum separation {outcome.min_separation_m:.2f} m, "
        f"{outcome.intimate_s:.2f} s intimate, {outcome.personal_s:.2f} s personal; {goal}; "
        f"{turn}; {outcome.dances} dances; "
        f"{record.duration_s:.1f} s simulated at {record.real_time_factor:.1f}x real time"
    )
    written = sorted(p.name for p in args.output.iterdir() if p.is_file())
    print(f"wrote {args.output}: {', '.join(written)}")
    return 0


def _run_evaluate(args: argparse.Namespace) -> int:
    from common.files import write_atomic
    from control import CONTROLLERS
    from validation.compare.evaluation import check_evaluation
    from validation.reports.evaluation import format_models
    from validation.run.scenario import scenario

    names = list(CONTROLLERS) if args.controllers == "all" else args.controllers.split(",")
    scenario(args.scenario, scene=args.scene, walkers=args.walkers)  # bad values end here,
    walkers = walker_settings(args.walker_model, args.latency)  # before any file
    for model, latency in walkers:
        check_evaluation(
            args.trials,
            names,
            args.workers,
            args.scheduler,
            estimator=args.estimator,
            oracle_delay_s=args.oracle_delay,
            landing_rule=args.landing_rule,
            walker_model=model,
            latency_s=latency,
        )
    if len(walkers) == 1:
        model, latency = walkers[0]
        return _evaluate_one(args, names, args.output, model, latency)
    for model, latency in walkers:  # a folder that would be refused is refused before any run
        folder = args.output / walker_folder(model, latency)
        _earlier_runs(
            folder, _settings(args, names, model, latency), resume=args.resume, force=args.force
        )
    summaries = {}
    for model, latency in walkers:
        folder = args.output / walker_folder(model, latency)
        print(f"--- walker model {model}, latency {latency:g} s: {folder}")
        _evaluate_one(args, names, folder, model, latency)
        summaries[(model, latency)] = json.loads((folder / "summary.json").read_text())
    table = format_models(summaries)
    write_atomic(args.output / "models.md", table)
    print(table, end="")
    print(f"wrote {args.output / 'models.md'}")
    return 0


def _evaluate_one(
    args: argparse.Namespace, names: list[str], output: Path, model: str, latency: float
) -> int:
    """One evaluation (one walker model and latency) into ``output``."""
    from biped.swing import default_cache_folder
    from validation.compare.evaluation import evaluate
    from validation.progress import ProgressBar
    from validation.reports.evaluation import write_evaluation_report

    settings = _settings(args, names, model, latency)
    done = _earlier_runs(output, settings, resume=args.resume, force=args.force)
    if done:
        print(f"{len(done)} runs kept from {output}")
    cache = default_cache_folder()
    with _Journal(output / JOURNAL, settings) as journal:
        rows, timings = evaluate(
            args.trials,
            names,
            seed=args.seed,
            workers=args.workers,
            scheduler=args.scheduler,
            cache_dir=str(cache),
            base=args.scenario,
            scene=args.scene,
            walkers=args.walkers,
            estimator=args.estimator,
            oracle_delay_s=args.oracle_delay,
            landing_rule=args.landing_rule,
            walker_model=model,
            latency_s=latency,
            done=done,
            journal=journal.add,
            progress=ProgressBar(),
        )
        write_evaluation_report(output, rows, settings=settings, timings=timings)
        journal.close(remove=True)
    append_run_record(
        output, args, workers=args.workers, scheduler=args.scheduler, resumed=len(done)
    )
    print((output / "table.md").read_text(encoding="utf-8"), end="")  # with the pairing
    factors = [float(cast(float, t["real_time_factor"])) for t in timings if t["real_time_factor"]]
    print(f"closed loop: median {statistics.median(factors):.1f}x real time per run")
    written = sorted(p.name for p in output.iterdir() if p.is_file())
    print(f"wrote {output}: {', '.join(written)}")
    return 0


def _settings(
    args: argparse.Namespace, names: list[str], model: str, latency: float
) -> dict[str, object]:
    """An evaluation's settings, as its summary and journal record them."""
    return {
        "trials": args.trials,
        "controllers": names,
        "seed": args.seed,
        "base": args.scenario,
        "scene": args.scene,
        "walkers": args.walkers,
        "estimator": args.estimator,
        "oracle_delay_s": args.oracle_delay,
        "landing_rule": args.landing_rule,
        "walker_model": model,
        "latency_s": latency,
    }


JOURNAL = "journal.jsonl"
"""An evaluation's runs as they finish, one JSON line each after a line of its settings;
removed once the results are written (``--resume`` reads it after an interruption)."""

_SAME = (
    "seed", "base", "scene", "walkers", "estimator", "oracle_delay_s", "landing_rule",
    "walker_model", "latency_s",
)  # fmt: skip
"""The settings a resumed or extended evaluation must share with the runs it keeps."""


def _earlier_runs(
    folder: Path, settings: dict[str, object], *, resume: bool, force: bool
) -> dict[tuple[int, str], tuple[dict[str, object], dict[str, object]]]:
    """The runs to keep from ``folder``: (row, timing) by (trial, controller).

    Raises:
        ValueError: If the folder holds an evaluation and neither ``resume`` nor ``force``
            is given, or ``resume`` meets other settings.
    """
    import json

    from validation.run.outcome import rescore_success

    results, journal = folder / "results.parquet", folder / JOURNAL
    if not (results.exists() or journal.exists()):
        return {}
    if not resume:
        if force:
            return {}
        raise ValueError(
            f"{folder} holds an evaluation: add --resume to finish or extend it, or --force "
            "to replace it"
        )
    wanted = {key: settings[key] for key in _SAME}
    done: dict[tuple[int, str], tuple[dict[str, object], dict[str, object]]] = {}
    if results.exists():
        import pyarrow.parquet as pq

        summary = json.loads((folder / "summary.json").read_text())
        before = {key: summary["settings"].get(key, _DEFAULTS.get(key)) for key in _SAME}
        _check_same(folder, before, wanted)
        rows = pq.read_table(results).to_pylist()
        timings = json.loads((folder / "timings.json").read_text())
        for row, timing in zip(rows, timings, strict=True):
            done[(int(row["trial"]), str(row["controller"]))] = (row, timing)
    if journal.exists():
        lines = journal.read_text().splitlines()
        header = json.loads(lines[0]) if lines else {}
        _check_same(folder, {key: header.get(key, _DEFAULTS.get(key)) for key in _SAME}, wanted)
        for line in lines[1:]:
            try:
                row, timing = json.loads(line)
            except (json.JSONDecodeError, ValueError):
                continue  # the line being written when the run was stopped
            done[(int(row["trial"]), str(row["controller"]))] = (row, timing)
    for row, _ in done.values():  # rows written before the estimator was recorded
        row.setdefault("estimator", "tracker")
        rescore_success(folder, row)
    return done


_DEFAULTS: dict[str, object] = {
    "scene": "empty",
    "walkers": 1,
    "estimator": "tracker",
    "oracle_delay_s": 0.0,
    "landing_rule": None,
    "walker_model": "seed",
    "latency_s": 0.0,
}
"""Settings results written before they were recorded had."""


def _check_same(folder: Path, before: dict[str, object], wanted: dict[str, object]) -> None:
    if before != wanted:
        raise ValueError(
            f"{folder} holds an evaluation of {before}; --resume must ask the same, got {wanted}"
        )


class _Journal:
    """Appends each run to the journal as it finishes (flushed, so a kill loses at most one)."""

    def __init__(self, path: Path, settings: dict[str, object]) -> None:
        import json

        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        fresh = not path.exists()
        self._file = path.open("a", encoding="utf-8")
        if fresh:
            self._file.write(json.dumps({key: settings[key] for key in _SAME}) + "\n")
            self._file.flush()

    def add(self, row: dict[str, object], timing: dict[str, object]) -> None:
        import json

        self._file.write(json.dumps([row, timing]) + "\n")
        self._file.flush()

    def close(self, *, remove: bool = False) -> None:
        if not self._file.closed:
            self._file.close()
        if remove:
            self.path.unlink(missing_ok=True)

    def __enter__(self) -> _Journal:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
