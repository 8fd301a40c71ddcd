"""The ``pedlab`` command.

Every subcommand has defaults that work with no arguments and finish in seconds; ``--help``
says what it writes where. Bad input ends the command with one line on standard error naming
the value and the valid range, exit status 2, and no file written.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence
from concurrent.futures.process import BrokenProcessPool

from biped.errors import BipedError
from control.errors import ControlError
from robot.errors import RobotError
from validation.cli import bench, compare, learn, loop, models, reports, scan, track
from validation.cli.arguments import Runner, check_seed, command_options, named_options
from validation.errors import ValidationError

__all__ = ["build_parser", "main"]

_GROUPS = (
    models,
    track,
    reports,
    learn,
    scan,
    loop,
    compare,
    bench,
)  # in the order --help lists them


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, Runner]]:
    """The ``pedlab`` parser, and each command's runner by name."""
    parser = argparse.ArgumentParser(
        prog="pedlab",
        description="A lab for robot-pedestrian interactive avoidance.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    runners: dict[str, Runner] = {}
    for group in _GROUPS:
        runners.update(group.register(commands))
    return parser, runners


class _Terminated(BaseException):
    """SIGTERM, raised where the command is, so that its clean-ups run as for Ctrl-C."""


def _terminate(signum: int, frame: object) -> None:
    raise _Terminated


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``pedlab`` with ``argv`` (default: the process's arguments); returns the exit status."""
    parser, runners = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # for the folder's run record
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if in_main else None
    try:
        return _run(runners[args.command], args)
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)


def _run(runner: Runner, args: argparse.Namespace) -> int:
    """The command, its errors as one line and an exit status."""
    try:
        check_seed(args)
        with named_options(command_options(args)):
            return runner(args)
    except KeyboardInterrupt:
        print(f"pedlab {args.command}: stopped (Ctrl-C)", file=sys.stderr)
        return 130
    except _Terminated:
        print(f"pedlab {args.command}: stopped (SIGTERM)", file=sys.stderr)
        return 143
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
