"""The PowerBot: its URDF, its footprint and where its laser sits, read in one place.

The URDF (``robot/urdf/powerbot.urdf``, shipped with the package) follows ARIA's robot
parameter file for ``powerbot``: 911 × 680 mm, the turning centre 369 mm behind the front, two
drive wheels and two casters, about 120 kg, and a SICK LMS200 251 mm ahead of the turning
centre, 0.1 m above the floor as the seed mounts it. Everything in pedlab that needs the laser's
height or the footprint reads it from :class:`PowerBot`, which reads it from the URDF.
"""

from __future__ import annotations

import functools
import importlib.resources
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from common.planar import to_world
from robot.errors import RobotError

if TYPE_CHECKING:
    import pinocchio as pin

__all__ = ["POWERBOT_URDF", "PowerBot"]

POWERBOT_URDF = "powerbot.urdf"
"""File name of the shipped URDF inside ``robot/urdf``."""


def _urdf_path() -> Path:
    return Path(str(importlib.resources.files("robot") / "urdf" / POWERBOT_URDF))


@dataclass(frozen=True)
class PowerBot:
    """The robot's geometry, from its URDF.

    Attributes:
        model: The pinocchio model (fixed base at ``base_footprint``; the wheels are joints).
        footprint_m: The chassis outline on the floor in the ``base_footprint`` frame,
            counter-clockwise, shape (4, 2) [m].
        transform_laser_to_base: 4x4 transform of the laser frame in ``base_footprint``.
        wheel_radius_m: Drive wheel radius [m].
        wheel_separation_m: Distance between the drive wheels [m].
        mass_kg: Total mass [kg].
    """

    model: pin.Model
    footprint_m: np.ndarray
    transform_laser_to_base: np.ndarray
    wheel_radius_m: float
    wheel_separation_m: float
    mass_kg: float

    @classmethod
    def load(cls) -> PowerBot:
        """Read the shipped URDF (cached: the file does not change)."""
        return _load()

    @property
    def laser_height_m(self) -> float:
        """Height of the scan plane above the floor [m] (0.1 in the seed)."""
        return float(self.transform_laser_to_base[2, 3])

    @property
    def laser_offset_m(self) -> float:
        """How far ahead of the turning centre the laser sits [m]."""
        return float(self.transform_laser_to_base[0, 3])

    @property
    def length_m(self) -> float:
        """Front to back [m]."""
        return float(np.ptp(self.footprint_m[:, 0]))

    @property
    def width_m(self) -> float:
        """Side to side [m]."""
        return float(np.ptp(self.footprint_m[:, 1]))

    def footprint_in_world(self, x_m: float, y_m: float, yaw_rad: float) -> np.ndarray:
        """The footprint polygon placed at a pose in the world frame, shape (4, 2) [m]."""
        return to_world((x_m, y_m, yaw_rad), self.footprint_m)

    @staticmethod
    def urdf_path() -> Path:
        """Where the shipped URDF is."""
        return _urdf_path()

    @staticmethod
    def export_urdf(path: str | Path) -> Path:
        """Copy the URDF to ``path`` (it has no meshes: its geometry is boxes and cylinders)."""
        from common.files import write_atomic

        return write_atomic(path, _urdf_path().read_bytes())


@functools.lru_cache(maxsize=1)
def _load() -> PowerBot:
    import pinocchio as pin  # here, not at import: a tracker user never builds the robot

    path = _urdf_path()
    if not path.is_file():
        raise RobotError(f"the PowerBot URDF is missing from the installed package: {path}")
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    laser = np.array(data.oMf[model.getFrameId("laser")].homogeneous)
    root = ET.fromstring(path.read_text(encoding="utf-8"))
    box = root.find("link[@name='base_link']/collision/geometry/box")
    origin = root.find("link[@name='base_link']/collision/origin")
    if box is None or origin is None:
        raise RobotError("the PowerBot URDF has no placed collision box on base_link")
    size = np.array([float(v) for v in box.get("size", "").split()])
    centre = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()])
    half = size[:2] / 2
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half + centre[:2]
    base = data.oMf[model.getFrameId("base_link")].translation
    footprint = corners + base[:2]
    left = data.oMf[model.getFrameId("left_wheel")].translation
    right = data.oMf[model.getFrameId("right_wheel")].translation
    wheel = root.find("link[@name='left_wheel']/collision/geometry/cylinder")
    radius = float(wheel.get("radius", "nan")) if wheel is not None else float("nan")
    footprint.setflags(write=False)
    laser.setflags(write=False)
    return PowerBot(
        model=model,
        footprint_m=footprint,
        transform_laser_to_base=laser,
        wheel_radius_m=radius,
        wheel_separation_m=float(np.linalg.norm(left - right)),
        mass_kg=float(sum(inertia.mass for inertia in model.inertias)),
    )
