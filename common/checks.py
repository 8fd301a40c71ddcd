"""Input checks shared by pedlab's parameter classes: one message format everywhere."""

from __future__ import annotations

import math

__all__ = ["check_in_range"]


def check_in_range(
    name: str, value: float, low: float, high: float, unit: str = "", *, open_low: bool = False
) -> None:
    """Raise ``ValueError`` unless ``low <= value <= high`` (``low < value`` if ``open_low``).

    The message names the quantity, the valid range and the value, e.g.
    ``"height must be in [1.2, 2.2] m, got -1 m"``. NaN is always refused.

    Args:
        name: The parameter's name as the user wrote it.
        value: Its value.
        low: Lower bound.
        high: Upper bound.
        unit: Unit shown after the range and the value (``""`` for none).
        open_low: Exclude ``low`` itself.
    """
    above = value > low if open_low else value >= low
    if not (above and value <= high) or math.isnan(value):
        suffix = f" {unit}" if unit else ""
        bracket = "(" if open_low else "["
        raise ValueError(
            f"{name} must be in {bracket}{low:g}, {high:g}]{suffix}, got {value:g}{suffix}"
        )
