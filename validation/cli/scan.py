"""``pedlab scan``: a recorded walk scanned by the PowerBot's laser, to MCAP."""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from validation.cli.arguments import (
    DEFAULT_HEIGHT_M,
    DEFAULT_MASS_KG,
    Outputs,
    Runner,
    add_force_argument,
    add_seed_argument,
    add_spec_argument,
    named_options,
)

if TYPE_CHECKING:
    from biped.trajectory import GaitTrajectory
    from robot.base import BaseState
    from robot.laser import LaserSpec
    from robot.log import LoggedScan
    from world.scene import Scene

__all__ = ["register"]

_START_OPTIONS = {
    "x_m": "--robot-x",
    "y_m": "--robot-y",
    "yaw_rad": "--robot-yaw",
    "v_mps": "--robot-speed",
    "omega_radps": "--robot-turn-rate",
    "noise_sigma_m": "--noise",
    "dropout_probability": "--dropout",
}


def register(commands: Any) -> dict[str, Runner]:
    """Add ``scan`` to the CLI's subcommands; returns their runners."""
    _add_scan(commands)
    return {"scan": _run_scan}


def _add_scan(commands: Any) -> None:
    scan = commands.add_parser(
        "scan",
        help="scan a recorded walk with the PowerBot's laser",
        description="Replay a gait file and scan it from the PowerBot's laser (0.1 m above the "
        "floor, from the URDF). The robot starts at --robot-x/--robot-y/--robot-yaw and keeps "
        "--robot-speed and --robot-turn-rate (a pose, or a straight or circular path). Writes "
        "ROS 2 LaserScan messages on /scan and the robot pose on /tf to FILE.mcap. With "
        "--scene the walls and furniture are scanned too; with --walkers N > 1 the scene's "
        "crowd walks instead of the gait file (the robot then starts at the origin facing +x, "
        "stands 2 s and keeps its speed, and --odometry-noise makes its tf drift).",
    )
    scan.add_argument(
        "--scene",
        default="empty",
        help="empty, corridor, office, or a scene file (TOML; default %(default)s)",
    )
    scan.add_argument(
        "--walkers",
        type=int,
        default=1,
        help="walkers, in [1, 5] (default %(default)s: the gait file)",
    )
    scan.add_argument(
        "--odometry-noise",
        action="store_true",
        help="with --walkers: the robot's tf from noisy odometry (1 cm and 0.6 deg per metre)",
    )
    scan.add_argument(
        "--gait",
        type=Path,
        default=None,
        help="gait file from `pedlab gait` (default: a normal walk of 6 steps, made now)",
    )
    add_spec_argument(scan)
    scan.add_argument(
        "--noise",
        type=float,
        default=None,
        help="range noise sigma, in [0, 1] m (default: the preset's)",
    )
    scan.add_argument(
        "--dropout",
        type=float,
        default=None,
        help="probability a beam returns nothing, in [0, 1) (default: the preset's)",
    )
    scan.add_argument(
        "--robot-x",
        type=float,
        default=None,
        help="start x, in [-1000, 1000] m (default 5, crowds 0)",
    )
    scan.add_argument(
        "--robot-y", type=float, default=None, help="start y, in [-1000, 1000] m (default 0)"
    )
    scan.add_argument(
        "--robot-yaw",
        type=float,
        default=None,
        help="start heading, in [-360, 360] deg (default 180, facing the walker; crowds 0)",
    )
    scan.add_argument(
        "--robot-speed",
        type=float,
        default=0.0,
        help="forward speed, in [-2, 2] m/s (default 0: standing)",
    )
    scan.add_argument(
        "--robot-turn-rate",
        type=float,
        default=0.0,
        help="turn rate, in [-360, 360] deg/s (default 0)",
    )
    add_seed_argument(scan, "noise seed")
    scan.add_argument(
        "--start-time",
        default=None,
        help="stamp the first scan at this wall-clock time: ISO 8601 (2026-12-16T12:00:00Z; "
        "UTC without a zone) or seconds since the Unix epoch (default: the simulation's clock, "
        "from 0 s)",
    )
    scan.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("scans.mcap"),
        help="MCAP file to write (default %(default)s)",
    )
    add_force_argument(scan)


def _run_scan(args: argparse.Namespace) -> int:
    import numpy as np

    from robot.laser import LaserSpec
    from robot.log import write_scans
    from robot.model import PowerBot

    # Without --gait the walk made here is the scans' ground truth: it is written beside them.
    made_walk = args.output.with_name(args.output.stem + ".gait.parquet")
    walk_made_here = args.gait is None and args.walkers == 1
    outputs = Outputs(
        [args.output] + ([made_walk] if walk_made_here else []),
        inputs=[args.gait] if args.gait else [],
        force=args.force,
    )
    _start_ns(args.start_time)  # a bad time fails before any work
    changes = {}
    if args.noise is not None:
        changes["noise_sigma_m"] = args.noise
    if args.dropout is not None:
        changes["dropout_probability"] = args.dropout
    with named_options(_START_OPTIONS):
        spec = LaserSpec.preset(args.spec, **changes)
    scene = _scene(args.scene)
    start = _start(args)
    rng = np.random.default_rng(args.seed)
    walk = None
    if args.walkers == 1:
        walk, logged = _scan_one(args, spec, scene, start, rng)
    else:
        logged = _scan_crowd(args, spec, scene, start, rng)
    offset = PowerBot.load().transform_laser_to_base[:3, 3]
    with outputs:
        path = write_scans(
            args.output,
            logged,
            laser_in_base=tuple(offset),
            start_ns=_start_ns(args.start_time),
            metadata={
                "laser_spec": json.dumps(dataclasses.asdict(spec), sort_keys=True),
                "scene": scene.name,
                "walkers": str(args.walkers),
                "seed": str(args.seed),
            },
        )
        if walk_made_here and walk is not None:
            walk.save(made_walk)
    print(f"wrote {path}: {len(logged)} scans of {spec.beams} beams at {spec.rate_hz:g} Hz")
    if walk_made_here:
        print(f"wrote {made_walk}: the walk scanned (its ground truth, as `pedlab gait` writes)")
    return 0


def _start_ns(text: str | None) -> int:
    """``--start-time`` as nanoseconds since the Unix epoch (0 when not given).

    Raises:
        ValueError: Naming the value and the forms accepted, for a time that is neither, or
            outside what a ROS stamp holds (1970 to 2038).
    """
    import datetime
    import math

    if text is None:
        return 0
    try:
        seconds = float(text)
    except ValueError:
        try:
            when = datetime.datetime.fromisoformat(text.replace("Z", "+00:00"))
        except ValueError:
            raise ValueError(
                f"--start-time must be an ISO 8601 time (2026-12-16T12:00:00Z) or seconds "
                f"since the Unix epoch, got {text!r}"
            ) from None
        if when.tzinfo is None:
            when = when.replace(tzinfo=datetime.UTC)
        seconds = when.timestamp()
    if not (math.isfinite(seconds) and 0.0 <= seconds < 2**31 - 3600):
        raise ValueError(f"--start-time must be within 1970-2038 (a ROS stamp), got {text!r}")
    return round(seconds * 1e9)


def _scene(name: str) -> Scene:
    from world.presets import SCENES
    from world.scene import Scene

    if name in SCENES:
        return Scene.preset(name)
    path = Path(name)
    if not path.is_file():
        raise ValueError(
            f"--scene must be one of {', '.join(sorted(SCENES))} or a scene file, got {name!r}"
        )
    return Scene.from_toml(path)


def _start(args: argparse.Namespace) -> BaseState:
    import math

    from common.checks import check_in_range
    from robot.base import BaseState, DriveLimits

    crowd = args.walkers != 1
    x = args.robot_x if args.robot_x is not None else (0.0 if crowd else 5.0)
    y = args.robot_y if args.robot_y is not None else 0.0
    yaw = args.robot_yaw if args.robot_yaw is not None else (0.0 if crowd else 180.0)
    check_in_range("--robot-yaw", yaw, -360.0, 360.0, "deg")
    start = BaseState(x, y, math.radians(yaw), args.robot_speed, math.radians(args.robot_turn_rate))
    with named_options(_START_OPTIONS):
        DriveLimits().check(start)
    return start


def _scan_one(
    args: argparse.Namespace, spec: LaserSpec, scene: Scene, start: BaseState, rng: Any
) -> tuple[GaitTrajectory, list[LoggedScan]]:
    """The gait file's walk (or a normal one) scanned, with the scene."""
    from biped.trajectory import GaitTrajectory
    from robot.model import PowerBot
    from robot.survey import out_of_plane_fraction, rear_leg_hidden_fraction, scan_walk

    if args.odometry_noise:
        raise ValueError("--odometry-noise needs --walkers 2 or more (a crowd's robot drives)")
    if args.gait is None:
        from biped.gait import GaitParameters
        from biped.model import HumanModel
        from biped.walk import Walker

        walker = Walker(
            HumanModel.for_subject(DEFAULT_HEIGHT_M, DEFAULT_MASS_KG),
            GaitParameters.normal(height_m=DEFAULT_HEIGHT_M),
            section_height_m=PowerBot.load().laser_height_m,
        )
        walk = walker.walk(6)
    elif not args.gait.is_file():
        raise ValueError(f"--gait must be an existing gait file, got {args.gait}")
    else:
        walk = GaitTrajectory.load(args.gait)
    scans = scan_walk(walk, spec, start, rng, clutter=scene if scene.items else None)
    names = {0: "double support", 1: "stage 1", 2: "stage 2", 3: "stage 3", 4: "stage 4"}

    def by_stage(fractions: dict[int, float]) -> str:
        return ", ".join(f"{names[k]} {100 * v:.0f} %" for k, v in fractions.items())

    hidden = by_stage(rear_leg_hidden_fraction(scans))
    print(f"rear leg hidden (both feet in the scan plane): {hidden}")
    print(f"a foot above the scan plane: {by_stage(out_of_plane_fraction(scans))}")
    return walk, [s.logged for s in scans]


def _scan_crowd(
    args: argparse.Namespace, spec: LaserSpec, scene: Scene, start: BaseState, rng: Any
) -> list[LoggedScan]:
    """The scene's crowd routes walked by subjects drawn from ``rng``, scanned."""
    from biped.swing import SwingCache, default_cache_folder
    from robot.survey import OdometryNoise, scan_crowd
    from validation.run.crowd import LEAD_IN_S, ROUTES, crowd_walks

    if args.gait is not None:
        raise ValueError("--gait is one walk; with --walkers the scene's routes are walked")
    routes = "empty" if args.scene not in ROUTES else args.scene
    walks = crowd_walks(routes, args.walkers, rng, cache=SwingCache(default_cache_folder()))
    odometry = OdometryNoise() if args.odometry_noise else None
    scans = scan_crowd(walks, spec, start, rng, scene=scene, odometry=odometry, depart_s=LEAD_IN_S)
    seen = sum(int(s.beams_on.sum() > 0) for s in scans)
    print(f"{args.walkers} walkers ({routes} routes); a walker's leg in {seen} of the scans")
    return [s.logged for s in scans]
