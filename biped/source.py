"""The source model: example-robot-data's human URDF, read, renamed and scaled.

What :class:`~biped.model.HumanModel` is built from: the source file, its meshes as
:class:`VisualMesh` objects, the tree scaled by length and mass, and the source's own standing
height, ankle height and mass measured on its meshes.
"""

from __future__ import annotations

import functools
import importlib.metadata
import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from biped.errors import BipedError
from biped.gait import SIDES
from common.interrupts import interrupts_kept

with interrupts_kept():  # trimesh's import would catch a Ctrl-C and lose it
    import trimesh

__all__ = [
    "FREE_JOINTS",
    "MATERIAL_RGBA",
    "PELVIS_TO_TRUNK_RPY",
    "RENAMED_LINKS",
    "ROOT_LINK",
    "SOLE_IN_FOOT_RPY",
    "SOURCE_DISTRIBUTION",
    "SOURCE_ROOT_LINK",
    "SOURCE_URDF_SUFFIX",
    "SourceGeometry",
    "VisualMesh",
    "add_fixed_frame",
    "floats",
    "fmt",
    "link_visuals",
    "load_stl",
    "rotation_rpy",
    "scaled_source_tree",
    "source_geometry",
    "source_urdf_path",
    "transform",
]

FREE_JOINTS: tuple[str, ...] = tuple(
    f"{side}_{joint}"
    for side in SIDES
    for joint in ("hip_Z", "hip_X", "hip_Y", "knee_Z", "ankle_Z", "ankle_X")
)
"""The 12 actuated leg joints, in pinocchio's order for one side, left side first."""

MATERIAL_RGBA: dict[str, tuple[float, float, float, float]] = {
    "body_color": (0.35, 0.45, 0.75, 1.0),
    "body_color_L": (0.25, 0.7, 0.35, 1.0),
    "body_color_R": (0.8, 0.3, 0.25, 1.0),
}

SOURCE_DISTRIBUTION = "example-robot-data"

SOURCE_URDF_SUFFIX = "example-robot-data/robots/human_description/robots/human.urdf"

RENAMED_LINKS = {"left_foot": "left_foot_segment", "right_foot": "right_foot_segment"}

ROOT_LINK = "trunk"

SOURCE_ROOT_LINK = "middle_pelvis"


@functools.cache
def source_urdf_path() -> Path:
    """Locate the source human URDF inside the installed ``example-robot-data`` distribution.

    The PyPI wheel has no Python module; its files live under ``cmeel.prefix/share``. The path is
    found from the distribution's file list, never assumed, once per process (the list holds
    thousands of files).

    Returns:
        Absolute path of ``human_description/robots/human.urdf``.

    Raises:
        BipedError: If the distribution is missing or does not contain the file.
    """
    try:
        dist = importlib.metadata.distribution(SOURCE_DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError as err:
        raise BipedError(
            f"the {SOURCE_DISTRIBUTION!r} distribution is not installed; pedlab depends on it"
        ) from err
    for file in dist.files or ():
        if file.as_posix().endswith(SOURCE_URDF_SUFFIX):
            return Path(str(dist.locate_file(file))).resolve()
    raise BipedError(f"{SOURCE_DISTRIBUTION!r} is installed but has no {SOURCE_URDF_SUFFIX}")


@dataclass(frozen=True)
class VisualMesh:
    """One visual mesh of the model, already scaled and placed in its link's frame.

    Attributes:
        link: Name of the link (and of its pinocchio body frame) the mesh is attached to.
        mesh: Triangle mesh with vertices in the link frame [m].
        rgba: Display colour, 4 values in [0, 1].
        source_file: File name of the source STL, e.g. ``"foot_mesh.STL"``.
    """

    link: str
    mesh: trimesh.Trimesh
    rgba: tuple[float, float, float, float]
    source_file: str


def floats(text: str | None, default: str = "0 0 0") -> np.ndarray:
    """A URDF attribute's space-separated numbers (``default`` when it is missing)."""
    return np.array([float(x) for x in (text or default).split()])


def fmt(values: Iterable[float]) -> str:
    """Numbers as a URDF attribute writes them."""
    return " ".join(repr(float(v)) for v in values)


def rotation_rpy(rpy: np.ndarray) -> np.ndarray:
    """The rotation matrix of URDF roll, pitch, yaw (fixed axes x, y, z)."""
    return np.asarray(pin.rpy.rpyToMatrix(*rpy))


@functools.lru_cache(maxsize=32)
def load_stl(path: str) -> tuple[np.ndarray, np.ndarray]:
    """Read an STL once; returns read-only vertex and face arrays (callers copy)."""
    mesh = trimesh.load_mesh(path, file_type="stl", process=True)
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    vertices.setflags(write=False)
    faces.setflags(write=False)
    return vertices, faces


def scaled_source_tree(
    length_scale: float, mass_scale: float, mesh_uri: Callable[[str], str]
) -> ET.Element:
    """The transformed URDF tree (see the module docstring) for a size.

    Args:
        length_scale: Factor on every length ``H / H0`` [-].
        mass_scale: Factor on every mass ``M / M0`` [-].
        mesh_uri: Maps a source mesh file name (``"foot_mesh.STL"``) to the URI written into the
            URDF.
    """
    robot = ET.fromstring(source_urdf_path().read_text(encoding="utf-8"))
    robot.set("name", "pedlab_human")
    inertia_scale = mass_scale * length_scale**2

    for link in robot.findall("link"):
        link.set("name", RENAMED_LINKS.get(link.get("name", ""), link.get("name", "")))
        inertial = link.find("inertial")
        if inertial is not None:
            mass = inertial.find("mass")
            if mass is not None:
                mass.set("value", repr(float(mass.get("value", "0")) * float(mass_scale)))
            origin = inertial.find("origin")
            if origin is not None:
                origin.set("xyz", fmt(floats(origin.get("xyz")) * length_scale))
            inertia = inertial.find("inertia")
            if inertia is not None:
                for key, value in list(inertia.attrib.items()):
                    inertia.set(key, repr(float(value) * float(inertia_scale)))
        for visual in link.findall("visual"):
            origin = visual.find("origin")
            if origin is not None:
                origin.set("xyz", fmt(floats(origin.get("xyz")) * length_scale))
            mesh = visual.find("geometry/mesh")
            if mesh is not None:
                mesh.set("scale", fmt(floats(mesh.get("scale"), "1 1 1") * length_scale))
                mesh.set("filename", mesh_uri(Path(mesh.get("filename", "")).name))

    for joint in robot.findall("joint"):
        for tag in ("parent", "child"):
            element = joint.find(tag)
            if element is not None:
                name = element.get("link", "")
                element.set("link", RENAMED_LINKS.get(name, name))
        origin = joint.find("origin")
        if origin is not None:
            origin.set("xyz", fmt(floats(origin.get("xyz")) * length_scale))
        if joint.get("name") not in FREE_JOINTS:
            # Lock the upper body at its neutral angle (0 for every source joint).
            joint.set("type", "fixed")
            for tag in ("axis", "limit"):
                for element in joint.findall(tag):
                    joint.remove(element)
    return robot


def add_fixed_frame(
    robot: ET.Element, name: str, parent: str, xyz: np.ndarray, rpy: np.ndarray
) -> None:
    """Add a link ``name`` fixed to ``parent`` at (xyz, rpy): a frame, with no mass."""
    ET.SubElement(robot, "link", name=name)
    joint = ET.SubElement(robot, "joint", name=f"{name}_fixed", type="fixed")
    ET.SubElement(joint, "origin", xyz=fmt(xyz), rpy=fmt(rpy))
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=name)


def link_visuals(robot: ET.Element, mesh_dir: Path) -> list[VisualMesh]:
    """Visual meshes of every link in its link frame, from a URDF tree whose URIs are names."""
    visuals = []
    for link in robot.findall("link"):
        for visual in link.findall("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            file_name = mesh.get("filename", "")
            vertices, faces = load_stl(str(mesh_dir / file_name))
            origin = visual.find("origin")
            xyz = floats(origin.get("xyz") if origin is not None else None)
            rpy = floats(origin.get("rpy") if origin is not None else None)
            scaled = vertices * floats(mesh.get("scale"), "1 1 1")
            in_link = scaled @ rotation_rpy(rpy).T + xyz
            material = visual.find("material")
            material_name = material.get("name", "") if material is not None else ""
            colour = MATERIAL_RGBA.get(material_name, (0.6, 0.6, 0.6, 1.0))
            visuals.append(
                VisualMesh(
                    link=link.get("name", ""),
                    mesh=trimesh.Trimesh(in_link, faces.copy(), process=False),
                    rgba=colour,
                    source_file=file_name,
                )
            )
    return visuals


@dataclass(frozen=True)
class SourceGeometry:
    """Dimensions of the source model that the scaled models derive from."""

    standing_height_m: float
    ankle_height_m: float
    mass_kg: float


def transform(xyz: np.ndarray, rpy: np.ndarray) -> np.ndarray:
    """The 4 × 4 transform of a URDF origin (xyz, rpy)."""
    transform = np.eye(4)
    transform[:3, :3] = rotation_rpy(rpy)
    transform[:3, 3] = xyz
    return transform


PELVIS_TO_TRUNK_RPY = np.array([math.pi / 2, 0.0, 0.0])
"""ISB y-up pelvis in the z-up trunk: +90 deg about x takes y (up) to z and z (right) to -y."""

SOLE_IN_FOOT_RPY = -PELVIS_TO_TRUNK_RPY
"""A z-up sole frame in the ISB foot frame (the inverse rotation)."""


@functools.lru_cache(maxsize=1)
def source_geometry() -> SourceGeometry:
    """Standing height, ankle height and mass of the unscaled source, measured on its meshes."""
    tree = scaled_source_tree(1.0, 1.0, lambda name: name)
    mesh_dir = source_urdf_path().parent.parent / "meshes"
    visuals = link_visuals(tree, mesh_dir)
    foot = np.concatenate([v.mesh.vertices for v in visuals if v.link == "left_foot_segment"])
    ankle_height = float(-foot[:, 1].min())
    model = pin.buildModelFromXML(ET.tostring(tree, encoding="unicode"))
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    top = -math.inf
    for visual in visuals:
        placement = data.oMf[model.getFrameId(visual.link)]
        # In the source's ISB frames "up" is y.
        top = max(
            top,
            float(
                (visual.mesh.vertices @ placement.rotation.T)[:, 1].max() + placement.translation[1]
            ),
        )
    ankle_y = data.oMf[model.getFrameId("left_foot_segment")].translation[1]
    sole_y = ankle_y - ankle_height
    if not top > sole_y:
        raise BipedError("the source human's meshes give a non-positive standing height")
    mass = float(sum(inertia.mass for inertia in model.inertias))
    return SourceGeometry(
        standing_height_m=float(top - sole_y), ankle_height_m=ankle_height, mass_kg=mass
    )
