"""``pedlab urdf``, ``view`` and ``gait``: the models, written, shown and walked."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from validation.cli.arguments import (
    Outputs,
    Runner,
    add_force_argument,
    add_subject_arguments,
    subject_model,
)

if TYPE_CHECKING:
    from meshcat import Visualizer

__all__ = ["register"]


def register(commands: Any) -> dict[str, Runner]:
    """Add ``urdf``, ``view``, ``gait`` to the CLI's subcommands; returns their runners."""
    _add_urdf(commands)
    _add_view(commands)
    _add_gait(commands)
    return {"urdf": _run_urdf, "view": _run_view, "gait": _run_gait}


def _add_urdf(commands: Any) -> None:
    urdf = commands.add_parser(
        "urdf",
        help="write a model's URDF",
        description="Write a self-contained URDF: FILE, and its meshes in FILE's folder under "
        "<stem>_meshes/.",
    )
    urdf.add_argument("model", choices=["human", "powerbot"], help="which model")
    add_subject_arguments(urdf)
    urdf.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        help="URDF file to write (default: human.urdf or powerbot.urdf)",
    )
    add_force_argument(urdf)


def _add_view(commands: Any) -> None:
    view = commands.add_parser(
        "view",
        help="show a model in meshcat",
        description="Show a model in meshcat: live in the browser (the URL is printed; Ctrl-C "
        "stops), or with --html as one self-contained page that opens offline.",
    )
    view.add_argument(
        "target",
        help="'human' for the model, a gait file (.parquet) to replay its walk, an "
        "encounter folder (from `pedlab encounter`) to replay the closed loop, or a scene "
        "(empty, corridor, office, or a scene file .toml) to see its walls and furniture",
    )
    add_subject_arguments(view)
    view.add_argument("--html", type=Path, default=None, help="write this page instead of serving")
    add_force_argument(view)


def _add_gait(commands: Any) -> None:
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
        help="step length, heel to opposite heel, in (0, 2.5] m (default %(default)s)",
    )
    gait.add_argument(
        "--period",
        type=float,
        default=1.1,
        help="gait cycle, two steps, in [0.6, 3] s (default %(default)s)",
    )
    gait.add_argument(
        "--steps", type=int, default=10, help="number of steps, in [2, 200] (default %(default)s)"
    )
    gait.add_argument(
        "--width", type=float, default=0.1, help="step width, in [0, 0.4] m (default %(default)s)"
    )
    add_subject_arguments(gait)
    gait.add_argument(
        "--rate",
        type=float,
        default=100.0,
        help="samples per second, in [50, 1000] Hz (default %(default)s)",
    )
    gait.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("gait.parquet"),
        help="Parquet file to write (default %(default)s)",
    )
    gait.add_argument("--html", type=Path, default=None, help="also write an animated page")
    add_force_argument(gait)


def _run_urdf(args: argparse.Namespace) -> int:
    if args.model == "powerbot":
        from robot.model import PowerBot

        target = args.output or Path("powerbot.urdf")
        with Outputs([target], force=args.force):
            path = PowerBot.export_urdf(target)
        robot = PowerBot.load()
        print(
            f"wrote {path} ({robot.mass_kg:.0f} kg, {robot.length_m:.3f} x {robot.width_m:.3f} m, "
            f"laser {robot.laser_height_m:.3f} m above the floor)"
        )
        return 0
    human = subject_model(args)
    target = args.output or Path("human.urdf")
    meshes = target.parent / f"{target.stem}_meshes"
    with Outputs([target], folders=[meshes], force=args.force):
        path = human.export_urdf(target)
    print(
        f"wrote {path} ({human.total_mass_kg():.2f} kg, {human.height_m:.3f} m) "
        f"and {path.parent / (path.stem + '_meshes')}/"
    )
    return 0


def _run_view(args: argparse.Namespace) -> int:
    from validation import viewer
    from world.presets import SCENES

    if args.target == "human":
        human = subject_model(args)

        def pose(vis: Visualizer) -> None:
            viewer.add_human(vis, human)
            viewer.set_human_pose(vis, human, human.neutral_configuration())

        return _show(args, lambda out: viewer.write_human_page(human, out), pose, "the human")
    path = Path(args.target)
    if args.target in SCENES or path.suffix == ".toml":
        from world.scene import Scene

        if path.suffix == ".toml" and not path.is_file():
            raise ValueError(f"view target {path} is no file: give an existing scene file")
        scene = Scene.from_toml(path) if path.suffix == ".toml" else Scene.preset(args.target)
        return _show(
            args,
            lambda out: viewer.write_scene_page(scene, out),
            lambda vis: viewer.add_scene(vis, scene),
            f"the scene {scene.name}",
        )
    if path.is_dir():
        from validation.run.simulation import load_record

        if not (path / "run.json").is_file():
            raise ValueError(f"{path} holds no encounter (run.json): run `pedlab encounter -o DIR`")
        record = load_record(path)
        return _show(
            args,
            lambda out: viewer.write_encounter_page(record, out),
            lambda vis: viewer.add_encounter_animation(vis, record),
            f"the encounter in {path}",
        )
    if path.suffix != ".parquet" or not path.is_file():
        raise ValueError(
            f"view target must be 'human', an existing .parquet file, an encounter folder or "
            f"a scene (empty, corridor, office, a .toml file), got {path}"
        )
    from biped.model import HumanModel
    from biped.trajectory import GaitTrajectory

    trajectory = GaitTrajectory.load(path)
    human = HumanModel.for_subject(trajectory.height_m, trajectory.mass_kg)
    return _show(
        args,
        lambda out: viewer.write_gait_page(trajectory, out),
        lambda vis: viewer.add_gait_animation(vis, human, trajectory),
        f"the walk in {path}",
    )


def _show(
    args: argparse.Namespace,
    write: Callable[[Path], Path],
    add: Callable[[Visualizer], object],
    what: str,
) -> int:
    """With ``--html``, write the page; otherwise serve the scene ``add`` builds, live."""
    from validation import viewer

    if args.html is not None:
        target = Path(args.target)
        with Outputs([args.html], inputs=[target] if target.exists() else [], force=args.force):
            print(f"wrote {write(args.html)}")
        return 0
    with viewer.open_visualizer(quiet=True) as vis:
        add(vis)
        return _serve(vis, what)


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
    from biped.walk import Walker
    from validation.progress import ProgressBar

    gait = GaitParameters.from_step(args.step_length, args.period, step_width_m=args.width)
    outputs = Outputs([args.output] + ([args.html] if args.html else []), force=args.force)
    from robot.model import PowerBot

    laser_height = PowerBot.load().laser_height_m
    walker = Walker(subject_model(args), gait, rate_hz=args.rate, section_height_m=laser_height)
    trajectory = walker.walk(walker.straight_plan(args.steps), progress=ProgressBar())
    with outputs:  # the page failing takes the Parquet file with it
        path = trajectory.save(args.output)
        if args.html is not None:
            from validation import viewer

            page = viewer.write_gait_page(trajectory, args.html)
    strikes = len(trajectory.events_of("heel_strike"))
    print(
        f"wrote {path}: {len(trajectory.time_s)} samples, {trajectory.time_s[-1]:.2f} s, "
        f"{strikes} heel strikes, {gait.speed_mps:.2f} m/s"
    )
    if args.html is not None:
        print(f"wrote {page}")
    return 0
