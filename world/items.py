"""What a scene is made of, as the laser sees it 0.1 m above the floor.

Each item knows its footprint in the scan plane: circles (round legs, poles, pots) and
segments (walls, the sides of square legs and boxes, anticlockwise so that they face out).
The sizes are those of real furniture: a desk 1.6 × 0.8 m on four 5 cm square legs set 4 cm in
from its edges, a meeting table on four round legs of 6 cm, a four-legged chair 0.45 m square
on 2.8 cm steel tubes (its seat and back are above the laser), a cabinet or a bin that reaches
the floor, a coat stand's 5 cm pole.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.checks import check_in_range
from common.planar import to_world

__all__ = ["ITEM_TYPES", "Box", "Chair", "Item", "Pole", "Table", "Wall"]

_SPAN_M = 1e3
"""Scenes lie within ±1 km of the origin."""


def _check_xy(name: str, xy: tuple[float, float]) -> None:
    if len(xy) != 2:
        raise ValueError(f"{name} must be (x, y), got {xy!r}")
    for axis, value in zip("xy", xy, strict=True):
        check_in_range(f"{name} {axis}", value, -_SPAN_M, _SPAN_M, "m")


def _rectangle(centre: tuple[float, float], size: tuple[float, float], yaw: float) -> np.ndarray:
    """The four sides of a rectangle, anticlockwise, shape (4, 2, 2)."""
    w, d = size[0] / 2, size[1] / 2
    corners = to_world((centre[0], centre[1], yaw), np.array([[-w, -d], [w, -d], [w, d], [-w, d]]))
    return np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)


def _corners(
    centre: tuple[float, float], size: tuple[float, float], yaw: float, inset: float
) -> np.ndarray:
    """Where the legs of a rectangular piece stand, shape (4, 2)."""
    w, d = size[0] / 2 - inset, size[1] / 2 - inset
    local = np.array([[-w, -d], [w, -d], [w, d], [-w, d]])
    return to_world((centre[0], centre[1], yaw), local)


@dataclass(frozen=True)
class Wall:
    """A straight wall from ``start`` to ``end`` [m] (a line: both faces return)."""

    start: tuple[float, float]
    end: tuple[float, float]
    kind = "wall"

    def __post_init__(self) -> None:
        _check_xy("wall start", self.start)
        _check_xy("wall end", self.end)
        if math.dist(self.start, self.end) < 1e-3:
            raise ValueError(f"a wall must be at least 1 mm long, got {self.start} → {self.end}")

    def geometry(self) -> tuple[np.ndarray, np.ndarray]:
        """(circles (n, 3), segments (m, 2, 2)) in the scan plane [m]."""
        return np.zeros((0, 3)), np.array([[self.start, self.end]], dtype=float)


@dataclass(frozen=True)
class Pole:
    """A round thing standing on the floor: a coat stand, a plant pot, a bin [m]."""

    centre: tuple[float, float]
    radius_m: float = 0.025
    kind = "furniture"

    def __post_init__(self) -> None:
        _check_xy("pole centre", self.centre)
        check_in_range("pole radius_m", self.radius_m, 0.0, 2.0, "m", open_low=True)

    def geometry(self) -> tuple[np.ndarray, np.ndarray]:
        """(circles (n, 3), segments (m, 2, 2)) in the scan plane [m]."""
        return np.array([[*self.centre, self.radius_m]], dtype=float), np.zeros((0, 2, 2))


@dataclass(frozen=True)
class Box:
    """A box standing on the floor: a cabinet, a printer, a pillar [m, rad]."""

    centre: tuple[float, float]
    size: tuple[float, float] = (0.8, 0.45)
    yaw_rad: float = 0.0
    kind = "furniture"

    def __post_init__(self) -> None:
        _check_xy("box centre", self.centre)
        for axis, value in zip(("width", "depth"), self.size, strict=True):
            check_in_range(f"box {axis}", value, 0.0, 50.0, "m", open_low=True)
        check_in_range("box yaw_rad", self.yaw_rad, -2 * math.pi, 2 * math.pi, "rad")

    def geometry(self) -> tuple[np.ndarray, np.ndarray]:
        """(circles (n, 3), segments (m, 2, 2)) in the scan plane [m]."""
        return np.zeros((0, 3)), _rectangle(self.centre, self.size, self.yaw_rad)


@dataclass(frozen=True)
class Table:
    """A table or desk on four legs: round (``leg_m`` their diameter) or square (side) [m, rad].

    Attributes:
        centre: Middle of the top [m].
        size: Width and depth of the top [m].
        yaw_rad: Its width's direction [rad].
        leg_m: Leg diameter or side [m].
        square_legs: Square legs (desks) instead of round ones.
        inset_m: From the top's edge to a leg's centre [m].
    """

    centre: tuple[float, float]
    size: tuple[float, float] = (1.6, 0.8)
    yaw_rad: float = 0.0
    leg_m: float = 0.05
    square_legs: bool = True
    inset_m: float = 0.065
    kind = "furniture"

    def __post_init__(self) -> None:
        _check_xy("table centre", self.centre)
        check_in_range("table leg_m", self.leg_m, 0.0, 0.3, "m", open_low=True)
        for axis, value in zip(("width", "depth"), self.size, strict=True):
            check_in_range(f"table {axis}", value, 2 * self.inset_m, 10.0, "m", open_low=True)
        check_in_range("table inset_m", self.inset_m, self.leg_m / 2, 1.0, "m")
        check_in_range("table yaw_rad", self.yaw_rad, -2 * math.pi, 2 * math.pi, "rad")

    def geometry(self) -> tuple[np.ndarray, np.ndarray]:
        """(circles (n, 3), segments (m, 2, 2)) in the scan plane [m]."""
        legs = _corners(self.centre, self.size, self.yaw_rad, self.inset_m)
        if not self.square_legs:
            return np.column_stack([legs, np.full(4, self.leg_m / 2)]), np.zeros((0, 2, 2))
        sides = [_rectangle((x, y), (self.leg_m, self.leg_m), self.yaw_rad) for x, y in legs]
        return np.zeros((0, 3)), np.concatenate(sides)


@dataclass(frozen=True)
class Chair:
    """A four-legged chair: round tubes at the corners of a square seat [m, rad]."""

    centre: tuple[float, float]
    yaw_rad: float = 0.0
    size_m: float = 0.45
    leg_m: float = 0.028
    kind = "furniture"

    def __post_init__(self) -> None:
        _check_xy("chair centre", self.centre)
        check_in_range("chair size_m", self.size_m, 0.2, 1.0, "m")
        check_in_range("chair leg_m", self.leg_m, 0.005, 0.1, "m")
        check_in_range("chair yaw_rad", self.yaw_rad, -2 * math.pi, 2 * math.pi, "rad")

    def geometry(self) -> tuple[np.ndarray, np.ndarray]:
        """(circles (n, 3), segments (m, 2, 2)) in the scan plane [m]."""
        size = (self.size_m, self.size_m)
        legs = _corners(self.centre, size, self.yaw_rad, 0.02 + self.leg_m / 2)
        return np.column_stack([legs, np.full(4, self.leg_m / 2)]), np.zeros((0, 2, 2))


Item = Wall | Pole | Box | Table | Chair
"""Anything a scene holds."""

ITEM_TYPES: dict[str, type[Wall] | type[Pole] | type[Box] | type[Table] | type[Chair]] = {
    "wall": Wall,
    "pole": Pole,
    "box": Box,
    "table": Table,
    "chair": Chair,
}
"""The items by the name a scene file gives them."""
