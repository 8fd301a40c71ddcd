"""``pedlab bench``: pedlab's pieces timed against named peers."""

from __future__ import annotations

import argparse
from typing import Any

from validation.cli.arguments import Runner

__all__ = ["register"]


def register(commands: Any) -> dict[str, Runner]:
    """Add ``bench`` to the CLI's subcommands; returns their runners."""
    _add_bench(commands)
    return {"bench": _run_bench}


def _add_bench(commands: Any) -> None:
    commands.add_parser(
        "bench",
        help="time pedlab's pieces against named peers",
        description="Print benchmark figures (best of several rounds, one core) as a table.",
    )


def _run_bench(args: argparse.Namespace) -> int:
    from validation.bench import format_results, run_benchmarks

    print(format_results(run_benchmarks()))
    return 0
