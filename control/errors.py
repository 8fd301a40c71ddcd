"""Errors raised by :mod:`control` (the avoidance controllers), under one base class."""

from __future__ import annotations

from common.errors import PicklesByArguments

__all__ = ["ControlError", "SituationOutOfOrder", "UnknownController"]


class ControlError(Exception):
    """Base class of every error raised by :mod:`control`."""


class UnknownController(ControlError, KeyError, PicklesByArguments):
    """A controller name that is not in the registry.

    Attributes:
        name: The name asked for.
        valid: The registered names, sorted.
    """

    def __init__(self, name: str, valid: tuple[str, ...]) -> None:
        self.arguments = (name, valid)
        self.name = name
        self.valid = valid
        super().__init__(f"unknown controller {name!r}; valid names: {', '.join(valid)}")

    def __str__(self) -> str:
        # KeyError would show the message in quotes; this one is a sentence.
        return str(self.args[0])


class SituationOutOfOrder(ControlError, ValueError, PicklesByArguments):
    """A situation older than the one the controller saw before it.

    Attributes:
        time_s: The new situation's time [s].
        previous_s: The previous situation's time [s].
    """

    def __init__(self, time_s: float, previous_s: float) -> None:
        self.arguments = (time_s, previous_s)
        self.time_s = time_s
        self.previous_s = previous_s
        super().__init__(
            f"situation time {time_s!r} s is before the previous one's {previous_s!r} s; "
            "call reset() before replaying a run"
        )
