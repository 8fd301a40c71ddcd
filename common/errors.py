"""What every package's exceptions share."""

from __future__ import annotations

from typing import Any

__all__ = ["PicklesByArguments"]


class PicklesByArguments(Exception):
    """An exception that pickles by the arguments its constructor took.

    An exception whose ``__init__`` takes other arguments than its message cannot be
    unpickled by default (pickle calls the class with ``args``, the message), so one raised in
    a worker process breaks the process pool instead of reaching the caller. A subclass keeps
    its constructor's arguments in :attr:`arguments` and is rebuilt from them.
    """

    arguments: tuple[Any, ...] = ()

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), self.arguments)
