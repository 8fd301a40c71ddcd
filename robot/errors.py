"""Errors raised by :mod:`robot` (the PowerBot, its drive and its laser), under one base class."""

from __future__ import annotations

from collections.abc import Iterable

from common.errors import PicklesByArguments

__all__ = ["LogError", "RobotError", "UnknownPreset"]


class RobotError(Exception):
    """Base class of every error raised by :mod:`robot`."""


class LogError(RobotError, ValueError):
    """A laser log that cannot be read: not a log, damaged, no such topic, malformed scans."""


class UnknownPreset(RobotError, KeyError, PicklesByArguments):
    """A laser preset name that does not exist; lists those that do.

    Attributes:
        name: The name asked for.
        available: The preset names, sorted.
    """

    def __init__(self, name: str, available: Iterable[str]) -> None:
        self.arguments = (name, sorted(available))
        self.name = name
        self.available = sorted(available)
        super().__init__(f"no laser preset {name!r}; presets: {', '.join(self.available)}")

    def __str__(self) -> str:
        return str(self.args[0])
