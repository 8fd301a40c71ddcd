"""What several ``pedlab`` commands share: the subject's arguments and the runner type."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from biped.model import HumanModel

__all__ = [
    "DEFAULT_HEIGHT_M",
    "DEFAULT_MASS_KG",
    "Runner",
    "add_subject_arguments",
    "named_options",
    "subject_model",
]

DEFAULT_HEIGHT_M = 1.75
DEFAULT_MASS_KG = 70.0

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
