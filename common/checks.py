"""Input checks shared by pedlab's parameter classes: one message format everywhere."""

from __future__ import annotations

import math
import numbers

__all__ = ["check_in_range", "check_integer", "check_interval"]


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


def check_integer(name: str, value: object, low: int, high: int) -> None:
    """Raise ``ValueError`` unless ``value`` is an integer (not a bool) in ``[low, high]``.

    E.g. ``"history must be an integer in [2, 100], got 2.5"``.
    """
    whole = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    if not whole or not low <= int(value) <= high:  # type: ignore[call-overload]
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")


def check_interval(
    name: str,
    interval: tuple[float, float],
    low: float,
    high: float,
    unit: str = "",
    *,
    open_low: bool = False,
) -> None:
    """Raise ``ValueError`` unless ``interval`` is (a, b) with ``low <= a < b <= high``.

    (``low < a`` if ``open_low``.) E.g. ``"stride_range_m must be (low, high) with
    0 < low < high <= 5 m, got (0.2, inf)"``. NaN is always refused.
    """
    suffix = f" {unit}" if unit else ""
    try:
        a, b = (float(v) for v in interval)
    except (TypeError, ValueError):
        a = b = math.nan
    above = a > low if open_low else a >= low
    if not (above and a < b <= high):
        sign = "<" if open_low else "<="
        raise ValueError(
            f"{name} must be (low, high) with {low:g} {sign} low < high <= {high:g}{suffix}, "
            f"got {tuple(interval)!r}"
        )
