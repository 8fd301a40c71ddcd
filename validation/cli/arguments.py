"""What several ``pedlab`` commands share: the subject's arguments and the runner type."""

from __future__ import annotations

import argparse
import os
import shutil
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from biped.model import HumanModel

__all__ = [
    "CONTROLLER_NAMES",
    "DEFAULT_HEIGHT_M",
    "DEFAULT_MASS_KG",
    "SCENARIO_NAMES",
    "SEED_RANGE",
    "SPEC_NAMES",
    "Outputs",
    "Runner",
    "add_force_argument",
    "add_seed_argument",
    "add_spec_argument",
    "add_subject_arguments",
    "append_run_record",
    "check_seed",
    "command_options",
    "named_options",
    "subject_model",
]

DEFAULT_HEIGHT_M = 1.75
DEFAULT_MASS_KG = 70.0

# The registries' names, for --help: importing the registries (the controllers, the scenarios
# with the walker) would cost `pedlab --help` a second. tests/validation/test_cli.py holds
# them equal to robot.laser.PRESETS, control.CONTROLLERS and validation.run.scenario.SCENARIOS.
SPEC_NAMES = (
    "sick-lms200-1deg",
    "sick-lms200-0.5deg",
    "sick-lms200-0.25deg",
    "hokuyo-utm-30lx",
    "hokuyo-urg-04lx",
    "hokuyo-270deg-7.5hz",
)
CONTROLLER_NAMES = (
    "guidance",
    "cone-guidance",
    "immediate-turn",
    "speed-only",
    "potential-field",
    "none",
)
SCENARIO_NAMES = ("head-on", "offset", "crossing", "slow", "fast", "noisy")

Runner = Callable[[argparse.Namespace], int]
"""A command: its parsed arguments in, its exit status out."""


def add_subject_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--height`` and ``--mass``."""
    parser.add_argument(
        "--height",
        type=float,
        default=DEFAULT_HEIGHT_M,
        help="standing height, sole to head top, in [1.2, 2.2] m (default %(default)s)",
    )
    parser.add_argument(
        "--mass",
        type=float,
        default=DEFAULT_MASS_KG,
        help="body mass in [30, 150] kg (default %(default)s)",
    )


def subject_model(args: argparse.Namespace) -> HumanModel:
    """The human model of ``--height`` and ``--mass``."""
    from biped.model import HumanModel  # imported late: `pedlab --help` stays instant

    return HumanModel.for_subject(args.height, args.mass)


@contextmanager
def named_options(options: Mapping[str, str]) -> Iterator[None]:
    """Domain checks' errors, speaking of the command's options.

    A message that begins with a field's name (``v_mps must be …``) begins with its option
    instead (``--robot-speed must be …``). The checks stay in the domain's classes; the CLI
    only names what the user typed.
    """
    try:
        yield
    except ValueError as err:
        message = str(err)
        for field, option in options.items():
            if message.startswith(f"{field} "):
                raise ValueError(option + message[len(field) :]) from err
        raise


FIELD_OPTIONS = {
    "height": "--height",
    "mass": "--mass",
    "steps": "--steps",
    "step_length_m": "--step-length",
    "period_s": "--period",
    "step_width_m": "--width",
    "rate_hz": "--rate",
    "p_comply": "--p-comply",
    "p_right": "--p-right",
    "noise_sigma_m": "--noise",
    "trials": "--trials",
    "walkers": "--walkers",
    "workers": "--workers",
    "n": "-n",
    "seed": "--seed",
    "formats": "--formats",
    "controllers": "--controllers",
    "scene": "--scene",
}
"""The option that sets each field the domain's checks name (``step_length_m must be …``)."""


def command_options(args: argparse.Namespace) -> dict[str, str]:
    """:data:`FIELD_OPTIONS` for the options this command has.

    (``--rate`` only where it is one: another command's ``rate_hz`` is its laser's, which no
    option sets.)
    """
    given = vars(args)
    return {
        field: option
        for field, option in FIELD_OPTIONS.items()
        if option.lstrip("-").replace("-", "_") in given
    }


SEED_RANGE = "[0, 2^63)"
"""The seeds numpy takes (a non-negative integer; below 2^63 to fit the files' int64)."""


def add_seed_argument(parser: argparse.ArgumentParser, what: str = "seed") -> None:
    """Add ``--seed`` (default 0), its range in its help (:func:`check_seed` holds it)."""
    parser.add_argument(
        "--seed", type=int, default=0, help=f"{what}, in {SEED_RANGE} (default %(default)s)"
    )


def check_seed(args: argparse.Namespace) -> None:
    """Refuse a ``--seed`` numpy would not take, naming the option and the range."""
    seed = getattr(args, "seed", 0)
    if seed is not None and not 0 <= seed < 2**63:
        raise ValueError(f"--seed must be an integer in {SEED_RANGE}, got {seed}")


RUNS_RECORD = "runs.jsonl"
"""In an output folder, one JSON line per command that wrote there: what differs between
equal runs (the command line, the worker count, the wall clock), kept out of the files that
equal runs give equal."""


def append_run_record(folder: Path, args: argparse.Namespace, **details: object) -> Path:
    """Append this command's line to ``folder``'s :data:`RUNS_RECORD`; returns its path.

    The line holds the command as typed, the pedlab version, when it ended (UTC) and
    ``details`` (worker count, scheduler, wall time ...).
    """
    import datetime
    import shlex

    from common.files import pedlab_version, strict_json, write_atomic

    line = {
        "command": shlex.join(["pedlab", *getattr(args, "argv", [args.command])]),
        "pedlab_version": pedlab_version(),
        "ended_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        **details,
    }
    path = folder / RUNS_RECORD
    before = path.read_text() if path.is_file() else ""
    return write_atomic(path, before + strict_json(line, indent=None) + "\n")


def add_force_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--force``: without it a command refuses to replace what is already there."""
    parser.add_argument(
        "--force",
        action="store_true",
        help="replace outputs that exist (without it the command refuses them and writes nothing)",
    )


def _same(a: Path, b: Path) -> bool:
    """Whether two paths name one file or folder (by its identity once both exist)."""
    if a.exists() and b.exists():
        return a.samefile(b)
    return a.resolve() == b.resolve()


class Outputs:
    """What a command writes, checked before it works and removed if it fails.

    Before any work: no output is an input or another output, and none exists unless
    ``force`` (a folder counts as existing when it holds anything). While the ``with`` block
    runs, a failure of any kind (an error, Ctrl-C, a signal turned into an exception) removes
    the outputs that were not there before it began, so a failed command leaves nothing
    half-made beside what was there before.

    Args:
        files: The files the command writes.
        folders: The folders it writes into (created if missing).
        inputs: The files or folders it reads.
        force: Whether existing outputs may be replaced.

    Raises:
        ValueError: One line naming the output, before anything is written.
    """

    def __init__(
        self,
        files: Sequence[Path] = (),
        *,
        folders: Sequence[Path] = (),
        inputs: Sequence[Path] = (),
        force: bool = False,
    ) -> None:
        self.files = [Path(f) for f in files]
        self.folders = [Path(f) for f in folders]
        everything = self.files + self.folders
        for k, output in enumerate(everything):
            for source in inputs:
                if _same(output, Path(source)):
                    raise ValueError(f"the output {output} is the input {source}; choose another")
            for other in everything[:k]:
                if _same(output, other):
                    raise ValueError(f"{output} is named for two outputs; give each its own")
        for output in self.files:
            if output.is_dir():
                raise ValueError(f"the output {output} is a folder, not a file")
        for output in self.folders:  # --force replaces what is in a folder, never a file by one
            if output.exists() and not output.is_dir():
                raise ValueError(f"the output {output} is a file, not a folder")
        for output in everything:
            ancestor = next(p for p in output.absolute().parents if p.exists())
            if not ancestor.is_dir():
                raise ValueError(f"cannot write {output}: {ancestor} is a file, not a folder")
            if not os.access(ancestor, os.W_OK | os.X_OK):
                raise ValueError(f"cannot write {output}: {ancestor} is not writable")
        if not force:
            for output in everything:
                if output.is_file() or (output.is_dir() and any(output.iterdir())):
                    raise ValueError(f"{output} exists; add --force to replace it")
        self._existed = {path for path in everything if path.exists()}

    def __enter__(self) -> Outputs:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if kind is None:
            return
        for path in self.files + self.folders:
            if path in self._existed:
                continue
            if path.is_dir():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)


def add_spec_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--spec``, listing the laser presets."""
    parser.add_argument(
        "--spec",
        default="sick-lms200-1deg",
        help=f"laser preset: {', '.join(SPEC_NAMES)} (default %(default)s)",
    )
