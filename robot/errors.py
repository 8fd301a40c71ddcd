"""Errors raised by :mod:`robot` (the PowerBot, its drive and its laser), under one base class."""

from __future__ import annotations

__all__ = ["LogError", "RobotError"]


class RobotError(Exception):
    """Base class of every error raised by :mod:`robot`."""


class LogError(RobotError, ValueError):
    """A laser log that cannot be read: not a log, damaged, no such topic, malformed scans."""
