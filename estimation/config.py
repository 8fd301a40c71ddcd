"""Parameter dataclasses to and from TOML: nested tables for nested dataclasses.

Values are booleans, integers, floats (``inf`` and ``nan`` as TOML writes them), strings,
enums (by value) and tuples of numbers (as arrays). Reading starts from the defaults, so a file
may give only the fields it changes; an unknown field is refused with the valid names, and each
dataclass validates its own values.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from enum import Enum
from typing import Any, TypeVar

__all__ = ["from_mapping", "to_toml"]

D = TypeVar("D")


def _value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Enum):
        return _value(value.value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        escaped = value.replace("\\", "\\\\").replace('"', '\\"')
        return f'"{escaped}"'
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to TOML: {value!r}")


def _tables(instance: object, prefix: str, lines: list[str]) -> None:
    nested = []
    for f in dataclasses.fields(instance):  # type: ignore[arg-type]
        value = getattr(instance, f.name)
        if dataclasses.is_dataclass(value):
            nested.append((f.name, value))
        else:
            lines.append(f"{f.name} = {_value(value)}")
    for name, value in nested:
        table = f"{prefix}.{name}" if prefix else name
        lines += ["", f"[{table}]"]
        _tables(value, table, lines)


def to_toml(instance: object, title: str = "") -> str:
    """A dataclass instance as a TOML document (``title`` as a first comment line)."""
    lines = [f"# {title}"] if title else []
    _tables(instance, "", lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def from_mapping(
    cls: type[D], data: dict[str, Any], where: str = "", defaults: D | None = None
) -> D:
    """A dataclass from a (parsed TOML) mapping; ``defaults`` (or ``cls()``) for the rest.

    Raises:
        ValueError: For an unknown field (naming the valid ones) or a value of the wrong kind
            or out of range.
    """
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    hints = typing.get_type_hints(cls)
    unknown = sorted(set(data) - set(fields))
    if unknown:
        place = f" in [{where}]" if where else ""
        raise ValueError(f"unknown parameter {unknown[0]!r}{place}; valid: {sorted(fields)}")
    values: dict[str, Any] = {}
    defaults = defaults if defaults is not None else cls()
    for name, raw in data.items():
        kind = hints[name]
        current = getattr(defaults, name)
        label = f"{where}.{name}" if where else name
        if dataclasses.is_dataclass(current):
            if not isinstance(raw, dict):
                raise ValueError(f"{label} must be a table, got {raw!r}")
            values[name] = from_mapping(type(current), raw, label, current)
        elif isinstance(current, Enum):
            try:
                values[name] = type(current)(raw)
            except ValueError as err:
                valid = [m.value for m in type(current)]
                raise ValueError(f"{label} must be one of {valid}, got {raw!r}") from err
        elif isinstance(current, bool):
            if not isinstance(raw, bool):
                raise ValueError(f"{label} must be true or false, got {raw!r}")
            values[name] = raw
        elif isinstance(current, tuple):
            if not isinstance(raw, list) or len(raw) != len(current):
                raise ValueError(f"{label} must be an array of {len(current)} numbers, got {raw!r}")
            values[name] = tuple(float(v) for v in raw)
        elif isinstance(current, int) and kind is int:
            if not isinstance(raw, int) or isinstance(raw, bool):
                raise ValueError(f"{label} must be an integer, got {raw!r}")
            values[name] = raw
        elif isinstance(current, float):
            if not isinstance(raw, int | float) or isinstance(raw, bool):
                raise ValueError(f"{label} must be a number, got {raw!r}")
            values[name] = float(raw)
        else:
            values[name] = raw
    try:
        return dataclasses.replace(defaults, **values)  # type: ignore[type-var]
    except ValueError as err:
        raise ValueError(f"{where + ': ' if where else ''}{err}") from err
