"""Errors raised by :mod:`estimation` (leg detection, association, tracking), one base class."""

from __future__ import annotations

__all__ = ["EstimationError", "TimestampError"]


class EstimationError(Exception):
    """Base class of every error raised by :mod:`estimation`."""


class TimestampError(EstimationError, ValueError):
    """A scan, or a filter step, older than the one before it."""
