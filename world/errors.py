"""Errors raised by :mod:`world` (scenes and their files), one base class."""

from __future__ import annotations

from common.errors import PicklesByArguments

__all__ = ["SceneError", "UnknownScene", "WorldError"]


class WorldError(Exception):
    """Base class of every error raised by :mod:`world`."""


class SceneError(WorldError, ValueError):
    """A scene file or a scene item that is not valid (the message names the file and item)."""


class UnknownScene(WorldError, KeyError, PicklesByArguments):
    """A scene preset that does not exist; the message lists the presets."""

    def __init__(self, name: str, presets: object) -> None:
        super().__init__(name)
        self.arguments = (name, sorted(presets))  # type: ignore[call-overload]
        self.name = name
        self.presets = sorted(presets)  # type: ignore[call-overload]

    def __str__(self) -> str:
        return f"no scene {self.name!r}; scenes: {', '.join(self.presets)}"
