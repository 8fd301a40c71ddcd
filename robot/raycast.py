"""Ray casting in the scan plane, in closed form: segments, circles, and the incidence.

Per beam of direction d from the sensor origin o:

- segment a→b (e = b - a): o + t d = a + u e, with t = ((a - o) × e) / (d × e),
  u = ((a - o) × d) / (d × e); a hit when t > 0 and 0 ≤ u ≤ 1;
- circle (c, r): t = d·(c - o) - sqrt(r² - (d × (c - o))²) when the root is real (the cross
  product is the centre's distance from the beam's line).

:class:`Clutter` (or any :class:`Obstacles`, such as a :class:`world.Scene`) is what stands
still; :mod:`robot.laser` casts the legs' outlines with it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

__all__ = ["Clutter", "Obstacles", "cast_rays", "incidence_cosine"]


class Obstacles(Protocol):
    """Anything static the laser casts: a :class:`Clutter`, or a :class:`world.Scene`."""

    @property
    def circles(self) -> np.ndarray:
        """Shape (n, 3): x, y, r [m]."""
        ...

    @property
    def segments(self) -> np.ndarray:
        """Shape (m, 2, 2): (start, end) × (x, y) [m]."""
        ...


@dataclass(frozen=True)
class Clutter:
    """Static obstacles in the scan plane.

    Attributes:
        circles: Centres and radii, shape (n, 3): x, y, r [m] (poles, table legs).
        segments: Wall pieces, shape (m, 2, 2): (start, end) × (x, y) [m].
    """

    circles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    segments: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))

    def __post_init__(self) -> None:
        for name, shape in (("circles", (3,)), ("segments", (2, 2))):
            value = np.asarray(getattr(self, name))
            if value.ndim != 1 + len(shape) or value.shape[1:] != shape:
                raise ValueError(f"{name} must have shape (n, {', '.join(map(str, shape))}), "
                                 f"got {value.shape}")  # fmt: skip
            if not np.isfinite(value).all():
                raise ValueError(f"{name} must be finite, got {value.tolist()!r}")
        if (np.asarray(self.circles)[:, 2] <= 0.0).any():
            raise ValueError(f"circle radii must be > 0 m, got {self.circles[:, 2].tolist()!r}")


def cast_rays(
    origin: np.ndarray,
    directions: np.ndarray,
    segments: np.ndarray,
    circles: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest hit along each ray, exactly (module docstring).

    Args:
        origin: Ray origin (x, y) [m].
        directions: Unit directions, shape (B, 2).
        segments: Shape (S, 2, 2).
        circles: Shape (C, 3): x, y, r [m], or ``None``.

    Returns:
        ``(ranges, hit)``: the distance to the nearest hit [m] (``inf`` where none) and the index
        of what was hit (segments first, 0..S-1, then circles, S..S+C-1; -1 for none).
    """
    origin = np.asarray(origin, dtype=float)
    beams = len(directions)
    best = np.full(beams, np.inf)
    hit = np.full(beams, -1, dtype=np.int64)
    if len(segments):
        a = segments[:, 0, :] - origin  # (S, 2)
        e = segments[:, 1, :] - segments[:, 0, :]
        dx, dy = directions[:, 0:1], directions[:, 1:2]  # (B, 1)
        denominator = dx * e[:, 1] - dy * e[:, 0]  # d × e, (B, S)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a[:, 0] * e[:, 1] - a[:, 1] * e[:, 0]) / denominator
            u = (a[:, 0] * dy - a[:, 1] * dx) / denominator
        valid = (t > 0.0) & (u >= 0.0) & (u <= 1.0) & np.isfinite(t)
        t = np.where(valid, t, np.inf)
        index = np.argmin(t, axis=1)
        nearest = t[np.arange(beams), index]
        closer = nearest < best
        best[closer], hit[closer] = nearest[closer], index[closer]
    if circles is not None and len(circles):
        centre = circles[:, :2] - origin  # (C, 2)
        dx, dy = directions[:, 0:1], directions[:, 1:2]  # (B, 1)
        cx, cy = centre[:, 0], centre[:, 1]
        along = dx * cx + dy * cy  # d·(c - o), (B, C)
        # The squared distance of the centre from the beam's line as a cross product, not
        # |c - o|² - along², which cancels where a beam grazes a circle.
        across = dx * cy - dy * cx
        root = circles[:, 2] ** 2 - across * across
        with np.errstate(invalid="ignore"):
            s = np.sqrt(root)
        inside = cx * cx + cy * cy < circles[:, 2] ** 2
        t = np.where(inside, along + s, along - s)
        t = np.where((root >= 0.0) & (t > 0.0), t, np.inf)
        index = np.argmin(t, axis=1)
        nearest = t[np.arange(beams), index]
        closer = nearest < best
        best[closer], hit[closer] = nearest[closer], index[closer] + len(segments)
    return best, hit


def incidence_cosine(
    origin: np.ndarray,
    directions: np.ndarray,
    ranges: np.ndarray,
    hit: np.ndarray,
    segments: np.ndarray,
    circles: np.ndarray,
) -> np.ndarray:
    """|cos| of the angle between each beam and the normal of the surface it hit (1: square on).

    ``hit`` indexes the segments first, then the circles (as :func:`cast_rays`); beams that hit
    nothing give 1.
    """
    cosine = np.ones(len(directions))
    on_segment = (hit >= 0) & (hit < len(segments))
    if on_segment.any():
        e = segments[hit[on_segment], 1, :] - segments[hit[on_segment], 0, :]
        d = directions[on_segment]
        cross = np.abs(d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0])
        cosine[on_segment] = cross / np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-12)
    on_circle = hit >= len(segments)
    if on_circle.any():
        circle = circles[hit[on_circle] - len(segments)]
        point = origin + directions[on_circle] * ranges[on_circle, None]
        normal = (point - circle[:, :2]) / circle[:, 2:3]
        cosine[on_circle] = np.abs(np.sum(normal * directions[on_circle], axis=1))
    return cosine
