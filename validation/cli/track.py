"""``pedlab track``: the tracker on a laser log, as a robot recorded it or as pedlab wrote it."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from validation.cli.arguments import Outputs, Runner, add_force_argument

__all__ = ["add_parser", "register", "run"]

DESCRIPTION = (
    "Read one sensor_msgs/LaserScan topic from a ROS 1 bag, a ROS 2 bag (its folder, .db3 or "
    ".mcap) or an MCAP file (from pedlab scan or a real robot), with the sensor's pose from "
    "tf when the log has it (else the sensor frame is the world), run the multi-person leg "
    "tracker, and write one row per person per scan to FILE.parquet (person_id, both legs' "
    "position, velocity and hidden flag, the stage and the landings; by default every scan a "
    "person was in, as the whole log tells it, the rows known only later flagged retrodicted; "
    "with --online what the tracker knew at each scan), the parameters used to "
    "FILE.params.toml beside it, and with --plot a picture of the scan points with each "
    "person's legs and landings."
)


def register(commands: Any) -> dict[str, Runner]:
    """Add ``track`` to the CLI's subcommands; returns its runner."""
    add_parser(commands)
    return {"track": run}


def add_parser(commands: Any) -> None:
    """Add ``track`` to the CLI's subcommands."""
    track = commands.add_parser(
        "track", help="run the leg tracker on a laser log", description=DESCRIPTION
    )
    track.add_argument(
        "log",
        type=Path,
        nargs="?",
        default=Path("scans.mcap"),
        help="the log: .bag, a ROS 2 bag folder, .db3 or .mcap (default %(default)s, what "
        "`pedlab scan` writes)",
    )
    track.add_argument(
        "--topic",
        default=None,
        help="the LaserScan topic (default: the log's only one; with several, the error lists "
        "them)",
    )
    track.add_argument(
        "--fixed-frame",
        default=None,
        help="tf frame to track in (default: odom, map or world above the sensor, else the "
        "root of its tf tree; without tf the sensor frame)",
    )
    track.add_argument(
        "--sensor-frame",
        default=None,
        help="the scans' frame in tf (default: each scan's header.frame_id)",
    )
    track.add_argument(
        "--params",
        type=Path,
        default=None,
        help="tracker parameters as TOML (any subset; the full set is written beside the "
        "output as FILE.params.toml, a file to start from)",
    )
    track.add_argument("--baseline", action="store_true", help="constant-velocity filter (u = 0)")
    track.add_argument(
        "--landing-rule",
        choices=["speed", "footprint", "change"],  # LandingRule values (imported late)
        default=None,
        help="speed: the seed's (speed below v_min, the default); footprint: the legs' "
        "measured centres settling (finds more landings, reports them ~0.1 s later); change: "
        "a likelihood ratio test of standing against still swinging (see the README)",
    )
    track.add_argument(
        "--laser-height",
        type=float,
        default=0.1,
        help="the scan plane's height above the floor, in the cut model's [0.06, 0.3] m: the "
        "ankle columns are the legs' centres less the offset learned at that height "
        "(default %(default)s, the seed's)",
    )
    track.add_argument(
        "--unseen",
        action="store_true",
        help="also write the rows of persons not seen at a scan (both legs predicted, kept "
        "through an occlusion until deleted); by default a row means a leg was measured",
    )
    track.add_argument(
        "--online",
        action="store_true",
        help="only the rows the tracker knew at each scan, as a robot would have them; by "
        "default each person is also followed back from its first row through the scans "
        "before its confirmation (those rows flagged retrodicted)",
    )
    track.add_argument(
        "--plot", type=Path, default=None, help="also write a PNG of the scans, legs and landings"
    )
    track.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("tracks.parquet"),
        help="Parquet file to write (default %(default)s)",
    )
    add_force_argument(track)


def _parameters(args: argparse.Namespace) -> Any:
    import dataclasses

    from estimation.stage import LandingRule
    from estimation.tracker import TrackerParameters

    parameters = TrackerParameters()
    if args.params is not None:
        try:
            text = args.params.read_text(encoding="utf-8")
        except UnicodeDecodeError as err:
            raise ValueError(f"{args.params}: not a TOML text file") from err
        try:
            parameters = TrackerParameters.from_toml(text)
        except ValueError as err:
            raise ValueError(f"{args.params}: {err}") from err
    if args.landing_rule is not None:
        stage = dataclasses.replace(parameters.stage, landing_rule=LandingRule(args.landing_rule))
        parameters = dataclasses.replace(parameters, stage=stage)
    if args.baseline:
        parameters = dataclasses.replace(parameters, use_stage_input=False)
    return parameters


def run(args: argparse.Namespace) -> int:
    """Run ``pedlab track``; returns the exit status."""
    from common.checks import check_in_range
    from common.files import write_atomic
    from estimation.cut import CutModel
    from estimation.tracker import MultiPersonTracker
    from robot.recording import read_log
    from validation.progress import ProgressBar
    from validation.reports.tracks import tracks_figure, write_tracks

    params_path = args.output.with_name(args.output.stem + ".params.toml")
    outputs = Outputs(
        [args.output, params_path] + ([args.plot] if args.plot else []),
        inputs=[args.log] + ([args.params] if args.params else []),
        force=args.force,
    )
    parameters = _parameters(args)
    heights = CutModel.load().laser_heights_m
    check_in_range("--laser-height", args.laser_height, heights[0], heights[-1], "m")
    log = read_log(
        args.log, topic=args.topic, fixed_frame=args.fixed_frame, sensor_frame=args.sensor_frame
    )
    tracker = MultiPersonTracker(parameters, offline=not args.online)
    progress = ProgressBar()
    per_scan: list[list[Any]] = []
    for k, scan in enumerate(log.scans):
        if k % 200 == 0:
            progress("scan", k, len(log.scans))
        per_scan.append(tracker.step(scan))
    if not args.online:
        per_scan = tracker.offline_rows()
    per_scan = [[e for e in rows if args.unseen or e.seen] for rows in per_scan]
    progress("scan", len(log.scans), len(log.scans))
    metadata = {
        "source": args.log.name,
        "topic": log.topic,
        "frame": log.frame,
        "sensor_frame": log.sensor_frame,
        "frame_from_tf": log.has_tf,
        "frame_note": log.frame_note,
        "scans": len(log.scans),
        "rows": "every tracked person" if args.unseen else "persons with a leg measured",
        "retrodicted": not args.online,
        "parameters": parameters.to_toml(),
        "laser_height_m": args.laser_height,
    }
    picture = None
    if args.plot is not None:
        picture = tracks_figure(
            log.scans, per_scan, title=f"{args.log.name} [{log.topic}, {log.rate_hz:.1f} Hz]"
        )
    estimates = [e for scan_estimates in per_scan for e in scan_estimates]
    with outputs:
        write_atomic(params_path, parameters.to_toml())
        _, rows, landings = write_tracks(
            args.output, estimates, metadata, laser_height_m=args.laser_height
        )
        if picture is not None:
            write_atomic(args.plot, picture)
    persons = len({e.person_id for e in estimates})
    with_person = sum(1 for e in per_scan if e)
    plotted = f", {args.plot}" if args.plot is not None else ""
    print(
        f"wrote {args.output} ({rows} rows: {persons} persons over {with_person} of "
        f"{len(log.scans)} scans, {landings} landings), {params_path}{plotted}; "
        f"{log.frame_note}"
    )
    return 0
