"""A static scene: walls and furniture in the scan plane, from a preset or a file.

A scene is a list of items (:mod:`world.items`). The laser casts its :attr:`Scene.circles` and
:attr:`Scene.segments` like the legs' outlines; :meth:`Scene.owner` says which item a beam's
hit belongs to (the per-beam ground truth); :meth:`Scene.distance` is the clearance of points
from every item, for walkers' routes and the robot's collisions. Frames: the world frame, its
origin at the robot's start, x along the robot's initial heading.

A scene file is TOML, one array of tables per kind of item, every field optional but the
position (see :func:`Scene.from_toml`)::

    name = "my office"

    [[wall]]
    start = [-1.0, -3.0]
    end = [8.0, -3.0]

    [[table]]
    centre = [3.0, 2.5]
    size = [1.6, 0.8]      # width, depth [m]
    yaw_deg = 0.0
    leg_m = 0.05           # leg side (square legs) or diameter [m]
    square_legs = true

    [[chair]]
    centre = [3.0, 1.8]
    yaw_deg = 90.0

    [[pole]]               # coat stands, pots, bins
    centre = [7.5, -2.5]
    radius_m = 0.15

    [[box]]                # cabinets, pillars
    centre = [0.0, 3.2]
    size = [0.8, 0.45]
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field, fields
from functools import cached_property
from pathlib import Path

import numpy as np

from common.files import write_atomic
from world.errors import SceneError
from world.items import ITEM_TYPES, Item

__all__ = ["Scene"]

_ANGLES = {"yaw_rad": "yaw_deg"}
"""Fields written in degrees in a scene file."""


@dataclass(frozen=True)
class Scene:
    """Walls and furniture.

    Attributes:
        name: Label.
        items: What it holds, in order (a beam's hit names its item by this order; a scene
            read from a file holds them kind by kind).
    """

    name: str
    items: tuple[Item, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        for item in self.items:
            if not isinstance(item, tuple(ITEM_TYPES.values())):
                raise ValueError(
                    f"a scene item must be one of {', '.join(ITEM_TYPES)}, got {item!r}"
                )

    @cached_property
    def _parts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        circles, segments, circle_owner, segment_owner = [], [], [], []
        for index, item in enumerate(self.items):
            c, s = item.geometry()
            circles.append(c)
            segments.append(s)
            circle_owner.append(np.full(len(c), index))
            segment_owner.append(np.full(len(s), index))
        parts = (
            np.concatenate([np.zeros((0, 3)), *circles]),
            np.concatenate([np.zeros((0, 2, 2)), *segments]),
            np.concatenate([np.zeros(0, np.int64), *circle_owner]).astype(np.int64),
            np.concatenate([np.zeros(0, np.int64), *segment_owner]).astype(np.int64),
        )
        for array in parts:
            array.setflags(write=False)
        return parts

    @property
    def circles(self) -> np.ndarray:
        """Round footprints, shape (n, 3): x, y, r [m]."""
        return self._parts[0]

    @property
    def segments(self) -> np.ndarray:
        """Straight footprints, shape (m, 2, 2): (start, end) × (x, y) [m]."""
        return self._parts[1]

    @property
    def kinds(self) -> tuple[str, ...]:
        """Each item's kind, ``"wall"`` or ``"furniture"``."""
        return tuple(item.kind for item in self.items)

    def owner(self, segment_hit: np.ndarray, circle_hit: np.ndarray) -> np.ndarray:
        """The item a hit belongs to: segment and circle indices (-1: none) → item (-1)."""
        segment_hit, circle_hit = np.asarray(segment_hit), np.asarray(circle_hit)
        out = np.full(segment_hit.shape, -1, dtype=np.int64)
        on_segment = segment_hit >= 0
        out[on_segment] = self._parts[3][segment_hit[on_segment]]
        on_circle = (circle_hit >= 0) & ~on_segment
        out[on_circle] = self._parts[2][circle_hit[on_circle]]
        return out

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each point, shape (k, 2), to the nearest item's surface [m].

        0 inside a circle; ``inf`` for an empty scene. Boxes are measured to their sides.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        best = np.full(len(points), np.inf)
        circles, segments = self.circles, self.segments
        if len(circles):
            gap = np.hypot(*(points[:, None, :] - circles[None, :, :2]).transpose(2, 0, 1))
            best = np.minimum(best, np.maximum(gap - circles[None, :, 2], 0.0).min(axis=1))
        if len(segments):
            a, e = segments[:, 0, :], segments[:, 1, :] - segments[:, 0, :]
            relative = points[:, None, :] - a[None]
            u = np.clip((relative * e[None]).sum(axis=2) / (e**2).sum(axis=1)[None], 0.0, 1.0)
            nearest = a[None] + u[..., None] * e[None]
            gap = np.hypot(*(points[:, None, :] - nearest).transpose(2, 0, 1))
            best = np.minimum(best, gap.min(axis=1))
        return best

    def polygon_clearance(self, corners: np.ndarray) -> float:
        """Distance from a convex polygon to the nearest item [m]; 0 when they touch or overlap.

        ``corners`` (k, 2), anticlockwise (a robot's footprint in the world). A circle is
        measured from its centre to the polygon, less its radius; a segment touches when it
        crosses a side or an end lies inside, else its distance is the least of its ends' to
        the sides and the corners' to it. ``inf`` for an empty scene.
        """
        corners = np.asarray(corners, dtype=float).reshape(-1, 2)
        if len(corners) < 3:
            raise ValueError(f"a polygon needs 3 corners or more, got {len(corners)}")
        sides = np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)
        best = math.inf
        circles, segments = self.circles, self.segments
        if len(circles):
            inside = _inside_convex(corners, circles[:, :2])
            gap = np.where(inside, 0.0, _to_segments(circles[:, :2], sides).min(axis=1))
            best = min(best, float(np.maximum(gap - circles[:, 2], 0.0).min()))
        if len(segments) and best > 0.0:
            ends = segments.reshape(-1, 2)
            if np.any(_inside_convex(corners, ends)) or np.any(_crossing(segments, sides)):
                return 0.0
            best = min(
                best,
                float(_to_segments(ends, sides).min()),
                float(_to_segments(corners, segments).min()),
            )
        return best

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of every item [m]; zeros for an empty scene."""
        points = [self.segments.reshape(-1, 2)]
        if len(self.circles):
            c = self.circles
            points += [c[:, :2] - c[:, 2:3], c[:, :2] + c[:, 2:3]]
        every = np.concatenate(points)
        if not len(every):
            return (0.0, 0.0, 0.0, 0.0)
        low, high = every.min(axis=0), every.max(axis=0)
        return (float(low[0]), float(low[1]), float(high[0]), float(high[1]))

    @classmethod
    def preset(cls, name: str) -> Scene:
        """A named scene (:data:`world.presets.SCENES`)."""
        from world.presets import scene

        return scene(name)

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Scene:
        """A scene from a file (module docstring).

        Raises:
            SceneError: Naming the file and the item for a file that is not TOML, an unknown
                kind of item or field, or a value out of its range.
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as err:
            raise SceneError(f"{path}: not a TOML scene file ({err})") from err
        return cls.from_text(text, path)

    @classmethod
    def from_text(cls, text: str, path: str | os.PathLike[str] = "scene") -> Scene:
        """A scene from a scene file's text.

        ``path`` names it in errors, and names the scene if the text does not.

        Raises:
            SceneError: As :meth:`from_toml`.
        """
        path = Path(path)
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise SceneError(f"{path}: not a TOML scene file ({err})") from err
        name = data.pop("name", path.stem)
        if not isinstance(name, str):
            raise SceneError(f"{path}: name must be a string, got {name!r}")
        unknown = sorted(set(data) - set(ITEM_TYPES))
        if unknown:
            raise SceneError(f"{path}: unknown items {unknown}; items: {', '.join(ITEM_TYPES)}")
        items: list[Item] = []
        for kind, entries in data.items():
            if not isinstance(entries, list):
                raise SceneError(f"{path}: {kind} must be an array of tables ([[{kind}]])")
            for number, entry in enumerate(entries, 1):
                items.append(_item(path, kind, number, entry))
        return cls(name, tuple(items))

    def to_toml(self) -> str:
        """The scene as a file :meth:`from_toml` reads back (to the float's last digit).

        Items are written kind by kind (a file holds one array per kind), in the order of each
        kind's first item; so is a scene read from a file.
        """
        lines = [f"name = {_value(self.name)}"]
        kind_of = {
            id(item): next(k for k, t in ITEM_TYPES.items() if isinstance(item, t))
            for item in self.items
        }
        order = list(dict.fromkeys(kind_of.values()))
        for item in sorted(self.items, key=lambda item: order.index(kind_of[id(item)])):
            kind = kind_of[id(item)]
            lines += ["", f"[[{kind}]]"]
            for f in fields(item):
                value = getattr(item, f.name)
                if f.name in _ANGLES:
                    lines.append(f"{_ANGLES[f.name]} = {_value(math.degrees(value))}")
                else:
                    lines.append(f"{f.name} = {_value(value)}")
        return "\n".join(lines) + "\n"

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write :meth:`to_toml` to ``path`` (atomically); returns the path."""
        path = Path(path)
        write_atomic(path, self.to_toml())
        return path


def _to_segments(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distances from points (k, 2) to segments (m, 2, 2), shape (k, m) [m]."""
    a, e = segments[:, 0, :], segments[:, 1, :] - segments[:, 0, :]
    relative = points[:, None, :] - a[None]
    length2 = np.maximum((e**2).sum(axis=1), 1e-300)
    u = np.clip((relative * e[None]).sum(axis=2) / length2[None], 0.0, 1.0)
    return np.hypot(*(relative - u[..., None] * e[None]).transpose(2, 0, 1))


def _inside_convex(corners: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Whether each point lies inside (or on) an anticlockwise convex polygon, shape (k,)."""
    edge = np.roll(corners, -1, axis=0) - corners
    relative = points[:, None, :] - corners[None]
    cross = edge[None, :, 0] * relative[..., 1] - edge[None, :, 1] * relative[..., 0]
    return np.all(cross >= 0.0, axis=1)


def _crossing(segments: np.ndarray, sides: np.ndarray) -> np.ndarray:
    """Whether segments (m, 2, 2) and sides (k, 2, 2) properly cross, shape (m, k)."""
    p, r = segments[:, None, 0, :], (segments[:, 1, :] - segments[:, 0, :])[:, None, :]
    q, s = sides[None, :, 0, :], (sides[:, 1, :] - sides[:, 0, :])[None]
    denominator = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / denominator
        u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / denominator
    return (denominator != 0.0) & (t >= 0.0) & (t <= 1.0) & (u >= 0.0) & (u <= 1.0)


def _value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return repr(float(value))  # type: ignore[arg-type]


def _item(path: Path, kind: str, number: int, entry: object) -> Item:
    where = f"{path}: {kind} {number}"
    if not isinstance(entry, dict):
        raise SceneError(f"{where}: must be a table, got {entry!r}")
    item_type = ITEM_TYPES[kind]
    known = {f.name: f for f in fields(item_type)}
    degrees = {v: k for k, v in _ANGLES.items() if k in known}
    values: dict[str, object] = {}
    for key, value in entry.items():
        if key in degrees:
            if not isinstance(value, int | float) or isinstance(value, bool):
                raise SceneError(f"{where}: {key} must be a number, got {value!r}")
            values[degrees[key]] = math.radians(value)
        elif key in known:
            if isinstance(value, list):
                if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
                    raise SceneError(f"{where}: {key} must hold numbers, got {value!r}")
                value = tuple(float(v) for v in value)
            elif isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            values[key] = value
        else:
            names = sorted([n for n in known if n not in _ANGLES] + list(degrees))
            raise SceneError(f"{where}: unknown field {key!r}; fields: {', '.join(names)}")
    try:
        return item_type(**values)  # type: ignore[arg-type]
    except (TypeError, ValueError) as err:
        raise SceneError(f"{where}: {err}") from err
