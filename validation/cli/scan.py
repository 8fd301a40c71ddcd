"""``pedlab scan``: a recorded walk scanned by the PowerBot's laser, to MCAP."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from validation.cli.arguments import DEFAULT_HEIGHT_M, DEFAULT_MASS_KG, Runner, named_options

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
    with named_options(_START_OPTIONS):
        spec = LaserSpec.preset(args.spec, **changes)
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
    start = BaseState(
        args.robot_x,
        args.robot_y,
        math.radians(args.robot_yaw),
        args.robot_speed,
        math.radians(args.robot_turn_rate),
    )
    with named_options(_START_OPTIONS):
        DriveLimits().check(start)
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
