"""``pedlab learn``: what the estimator takes from the simulator (the cut model)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from validation.cli.arguments import Outputs, Runner, add_force_argument, add_seed_argument

__all__ = ["register"]


def register(commands: Any) -> dict[str, Runner]:
    """Add ``learn`` to the CLI's subcommands; returns their runners."""
    learn = commands.add_parser(
        "learn",
        help="learn the cut model (the leg centre's offset from the ankle) in simulation",
        description="learn cut-model: walk --walkers walkers of the report population towards "
        "a standing PowerBot, scan each with the laser's plane at every --laser-heights, "
        "detect the legs, and tabulate the detected centre's offset from the ankle (along "
        "and across the walk, median and robust SD) by each leg's stance and swing fraction. "
        "Writes cut_model.json (the table `PedestrianEstimate.ankles` reads; the shipped one "
        "is estimation/data/cut_model.json) and cut_model.png (the samples and the table) to "
        "the output folder.",
    )
    learn.add_argument("what", choices=["cut-model"], help="what to learn")
    learn.add_argument(
        "--walkers", type=int, default=8, help="walkers, in [1, 200] (default %(default)s)"
    )
    learn.add_argument(
        "--laser-heights",
        default="0.06,0.1,0.15,0.2,0.25,0.3",
        help="scan plane heights, comma separated, each in [0.03, 0.5] m (default %(default)s)",
    )
    learn.add_argument(
        "--bins", type=int, default=20, help="bins per phase, in [4, 100] (default %(default)s)"
    )
    add_seed_argument(learn, "sampling seed")
    learn.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("out/cut-model"),
        help="folder to write (default %(default)s)",
    )
    add_force_argument(learn)
    return {"learn": _run_learn}


def _run_learn(args: argparse.Namespace) -> int:
    from biped.swing import SwingCache, default_cache_folder
    from common.checks import check_integer
    from common.files import write_atomic
    from validation.cli.reports import _numbers
    from validation.compare.cut import learn_cut_model
    from validation.progress import ProgressBar
    from validation.reports.cut import cut_model_figure

    check_integer("--walkers", args.walkers, 1, 200)
    check_integer("--bins", args.bins, 4, 100)
    heights = _numbers("--laser-heights", args.laser_heights, 0.03, 0.5, "m")
    if len(set(heights)) != len(heights):
        raise ValueError(f"--laser-heights must be distinct, got {args.laser_heights!r}")
    with Outputs(folders=[args.output], force=args.force):
        model, samples = learn_cut_model(
            args.walkers,
            laser_heights_m=heights,
            bins=args.bins,
            seed=args.seed,
            cache=SwingCache(default_cache_folder()),
            progress=ProgressBar(),
        )
        table = write_atomic(args.output / "cut_model.json", model.to_json() + "\n")
        figure = write_atomic(args.output / "cut_model.png", cut_model_figure(model, samples))
    print(model.source)
    for h in model.laser_heights_m:
        heel = model.offset(True, 0.0, h)
        mid = model.offset(False, 0.5, h)
        print(
            f"{h:g} m: at the heel strike {heel.along_m * 100:+.1f} cm along "
            f"(SD {heel.along_sd_m * 100:.1f}), mid-swing {mid.along_m * 100:+.1f} cm "
            f"(SD {mid.along_sd_m * 100:.1f})"
        )
    print(f"wrote {table} and {figure}")
    return 0
