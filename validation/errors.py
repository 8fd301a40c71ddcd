"""Errors raised by :mod:`validation` (scenarios, closed loop, reports, CLI), one base class."""

from __future__ import annotations

from collections.abc import Iterable

from common.errors import PicklesByArguments

__all__ = [
    "DatasetError",
    "DatasetExists",
    "UnknownScenario",
    "UnknownSchema",
    "ValidationError",
]


class ValidationError(Exception):
    """Base class of every error raised by :mod:`validation`."""


class DatasetError(ValidationError):
    """A dataset problem: the message says which file and what to do."""


class DatasetExists(DatasetError):
    """The output folder already holds a dataset (use --force, or --resume)."""


class UnknownSchema(DatasetError):
    """A dataset written with another schema version."""


class UnknownScenario(ValidationError, KeyError, PicklesByArguments):
    """No scenario has this name; the message lists the names there are.

    Attributes:
        name: The name asked for.
        available: The scenario names, sorted.
    """

    def __init__(self, name: str, available: Iterable[str]) -> None:
        super().__init__(name)
        self.arguments = (name, sorted(available))
        self.name = name
        self.available = sorted(available)

    def __str__(self) -> str:
        return f"unknown scenario {self.name!r}; scenarios: {', '.join(self.available)}"
