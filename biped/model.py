"""The pedestrian's body: a scaled, z-up lower-body URDF built from example-robot-data's human.

The source is example-robot-data's ``human_description/robots/human.urdf`` (the Gepetto team's
"human_36dof_ISB_model": 74.7 kg, 1.79 m, frames after the ISB convention: x forward, y up,
z to the right). :class:`HumanModel` turns it into the model a walking pedestrian needs:

- a root link ``trunk`` on a free-flyer, z up and x forward, holding the source's pelvis through
  one fixed rotation of +90 deg about x (the only place the ISB frames are rotated);
- both legs free: hip Z/X/Y, knee Z, ankle Z/X (12 revolute joints, the source's names); every
  other joint of the source is made fixed at its neutral angle, so pinocchio lumps the upper
  body's mass and inertia into the trunk body while the meshes stay for display;
- the source's foot links renamed ``left_foot_segment`` / ``right_foot_segment``, and added
  frames ``left_sole`` / ``right_sole`` (z up, x forward, on the floor plane of the foot mesh,
  straight under the ankle) with aliases ``left_foot`` / ``right_foot`` at the same place, the
  names placo's humanoid tools look for (with ``trunk``, and ``left_hip_yaw`` /
  ``right_hip_yaw`` at the hip centres, from which placo measures the leg spacing);
- a subject's size: lengths, mesh scales and centre-of-mass offsets times ``H / H0``, masses
  times ``M / M0``, inertias times ``(M / M0) (H / H0)^2``, where ``H0`` and ``M0`` are the
  source's standing height and mass.

Frames are spelled out in names: ``transform_frame_to_world`` is the 4x4 homogeneous transform
taking coordinates in the frame to coordinates in the world frame ``W`` (z up).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np
import pinocchio as pin

from biped.anthropometry import check_subject
from biped.errors import FrameNotFound
from biped.gait import SIDES
from biped.source import (
    FREE_JOINTS,
    PELVIS_TO_TRUNK_RPY,
    ROOT_LINK,
    SOLE_IN_FOOT_RPY,
    SOURCE_ROOT_LINK,
    VisualMesh,
    add_fixed_frame,
    floats,
    fmt,
    link_visuals,
    rotation_rpy,
    scaled_source_tree,
    source_geometry,
    source_urdf_path,
)
from common.files import replace_folder, write_atomic
from common.interrupts import interrupts_kept

with interrupts_kept():  # trimesh's import would catch a Ctrl-C and lose it
    import trimesh

__all__ = [
    "FREE_JOINTS",
    "LEG_LINKS",
    "HumanModel",
    "VisualMesh",
    "source_urdf_path",
]


LEG_LINKS: dict[str, tuple[str, ...]] = {
    side: (f"{side}_upperleg", f"{side}_lowerleg", f"{side}_foot_segment") for side in SIDES
}
"""The links of each leg that carry meshes, hip to toe."""


class HumanModel:
    """The pedestrian's lower body on a free-flyer, for one subject's height and mass.

    Build one with :meth:`for_subject` (or :meth:`reference` for the unscaled source). The
    pinocchio :attr:`model` has ``nq = 19`` (free-flyer position and quaternion, then the 12 leg
    joints in :data:`FREE_JOINTS` order, left leg first) and ``nv = 18``.

    Attributes:
        height_m: Standing height, sole to top of the head at the neutral pose [m].
        mass_kg: Total mass [kg].
        length_scale: ``H / H0``, the factor applied to the source's lengths [-].
        mass_scale: ``M / M0``, the factor applied to the source's masses [-].
        model: The pinocchio model (upper body lumped into the trunk body).
        data: A pinocchio data for :attr:`model`, used by this object's own queries.
        visual_meshes: Every visual mesh in its link's frame, upper body included.
    """

    def __init__(self, height_m: float, mass_kg: float) -> None:
        """Build the model; prefer :meth:`for_subject`, which documents the arguments."""
        check_subject(height_m, mass_kg)
        source = source_geometry()
        self.height_m = float(height_m)
        self.mass_kg = float(mass_kg)
        self.length_scale = self.height_m / source.standing_height_m
        self.mass_scale = self.mass_kg / source.mass_kg
        self._ankle_height_m = source.ankle_height_m * self.length_scale
        self._mesh_dir = source_urdf_path().parent.parent / "meshes"
        self._tree = self._build_tree(lambda name: name)
        self.visual_meshes: tuple[VisualMesh, ...] = tuple(link_visuals(self._tree, self._mesh_dir))
        self.model = pin.buildModelFromXML(self.urdf_string(), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self._frame_names = [frame.name for frame in self.model.frames]

    @classmethod
    def for_subject(cls, height_m: float = 1.75, mass_kg: float = 70.0) -> HumanModel:
        """The model scaled to a subject.

        Args:
            height_m: Standing height, sole to top of the head, in [1.2, 2.2] m.
            mass_kg: Body mass, in [30, 150] kg.

        Raises:
            ValueError: If either is out of its range (the message names it and the range).
        """
        return cls(height_m, mass_kg)

    @classmethod
    def reference(cls) -> HumanModel:
        """The source model at its own size (about 1.79 m and 74.7 kg)."""
        source = source_geometry()
        return cls(source.standing_height_m, source.mass_kg)

    def __repr__(self) -> str:
        return f"HumanModel(height_m={self.height_m:.3f}, mass_kg={self.mass_kg:.2f})"

    # --- URDF ---------------------------------------------------------------------------

    def _build_tree(self, mesh_uri: Callable[[str], str]) -> ET.Element:
        robot = scaled_source_tree(self.length_scale, self.mass_scale, mesh_uri)
        ET.SubElement(robot, "link", name=ROOT_LINK)
        joint = ET.SubElement(robot, "joint", name=f"{ROOT_LINK}_to_pelvis", type="fixed")
        ET.SubElement(joint, "origin", xyz="0 0 0", rpy=fmt(PELVIS_TO_TRUNK_RPY))
        ET.SubElement(joint, "parent", link=ROOT_LINK)
        ET.SubElement(joint, "child", link=SOURCE_ROOT_LINK)
        # The root must come first for parsers that take the first link as the root.
        root_link = robot.findall("link")[-1]
        robot.remove(root_link)
        robot.insert(0, root_link)
        for side in SIDES:
            add_fixed_frame(
                robot,
                f"{side}_sole",
                f"{side}_foot_segment",
                np.array([0.0, -self._ankle_height_m, 0.0]),
                SOLE_IN_FOOT_RPY,
            )
            add_fixed_frame(robot, f"{side}_foot", f"{side}_sole", np.zeros(3), np.zeros(3))
            # placo's HumanoidRobot measures the leg spacing between "trunk" and "*_hip_yaw".
            hip = robot.find(f"joint[@name='{side}_hip_Z']/origin")
            hip_in_pelvis = floats(hip.get("xyz") if hip is not None else None)
            hip_in_trunk = rotation_rpy(PELVIS_TO_TRUNK_RPY) @ hip_in_pelvis
            add_fixed_frame(robot, f"{side}_hip_yaw", ROOT_LINK, hip_in_trunk, np.zeros(3))
        ET.indent(robot, space="  ")
        return robot

    def urdf_string(self, mesh_uri: Callable[[str], str] | None = None) -> str:
        """The model as URDF text.

        Args:
            mesh_uri: Maps a mesh file name (``"foot_mesh.STL"``) to the URI to write; by default
                the absolute path of the installed source mesh.
        """
        mesh_dir = self._mesh_dir
        robot = self._build_tree(mesh_uri or (lambda name: str(mesh_dir / name)))
        return ET.tostring(robot, encoding="unicode", xml_declaration=True)

    def export_urdf(self, path: str | os.PathLike[str]) -> Path:
        """Write a self-contained URDF, its meshes in a folder beside it.

        The meshes are the source STL files, copied to ``<stem>_meshes/`` next to the URDF and
        referenced by relative paths, with the subject's scale in each ``<mesh scale=...>``.
        Both the mesh folder and the URDF are written under temporary names and renamed, so an
        interrupted export leaves no half-written file.

        Args:
            path: The URDF file to write; its folder is created if missing.

        Returns:
            The URDF's path.
        """
        path = Path(path)
        if path.is_dir():
            raise IsADirectoryError(21, "the output is a folder, not a file", str(path))
        path.parent.mkdir(parents=True, exist_ok=True)
        mesh_folder = f"{path.stem}_meshes"
        files = sorted({visual.source_file for visual in self.visual_meshes})
        staging = Path(tempfile.mkdtemp(prefix=f".{mesh_folder}.", dir=path.parent))
        try:
            for name in files:
                shutil.copyfile(self._mesh_dir / name, staging / name)
            replace_folder(staging, path.parent / mesh_folder)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
        text = self.urdf_string(lambda name: f"{mesh_folder}/{name}")
        write_atomic(path, text)
        return path

    # --- Kinematics ---------------------------------------------------------------------

    @property
    def frame_names(self) -> list[str]:
        """Names of every pinocchio frame of the model."""
        return list(self._frame_names)

    def frame_id(self, name: str) -> int:
        """The pinocchio index of a frame.

        Raises:
            FrameNotFound: If there is no such frame (the error lists those there are).
        """
        if not self.model.existFrame(name):
            raise FrameNotFound(name, self._frame_names)
        return int(self.model.getFrameId(name))

    def neutral_configuration(self) -> np.ndarray:
        """Standing upright, legs straight, both soles flat on the floor z = 0.

        Returns:
            ``q`` of shape ``(19,)``: the trunk at the origin's vertical, identity orientation.
        """
        q = pin.neutral(self.model)
        pin.framesForwardKinematics(self.model, self.data, q)
        sole_z = self.data.oMf[self.frame_id("left_sole")].translation[2]
        q[2] = -sole_z
        return q

    def transform_frame_to_world(self, q: np.ndarray, frame: str) -> np.ndarray:
        """The 4x4 homogeneous transform from a frame to the world at configuration ``q``.

        Args:
            q: Configuration of shape ``(nq,)``.
            frame: A frame name (a link, a joint's child link, a sole, ``trunk``…).
        """
        frame_index = self.frame_id(frame)
        q = self._check_q(q)
        pin.forwardKinematics(self.model, self.data, q)
        return np.array(pin.updateFramePlacement(self.model, self.data, frame_index).homogeneous)

    def frame_positions(self, q: np.ndarray, frames: Iterable[str]) -> dict[str, np.ndarray]:
        """World positions [m] of several frames at configuration ``q``, one FK pass."""
        q = self._check_q(q)
        indices = {name: self.frame_id(name) for name in frames}
        pin.framesForwardKinematics(self.model, self.data, q)
        return {name: self.data.oMf[i].translation.copy() for name, i in indices.items()}

    def _check_q(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise ValueError(f"q must have shape ({self.model.nq},), got {q.shape}")
        return q

    # --- Geometry and masses ------------------------------------------------------------

    def leg_meshes(self) -> dict[str, trimesh.Trimesh]:
        """Each leg link's mesh in its own link frame [m], for slicing at the laser's height.

        Returns:
            ``{link name: mesh}`` for the links in :data:`LEG_LINKS` (a link with several visuals,
            the lower leg with its knee cap, gets them merged). Each call returns new copies.
        """
        names = [link for side in LEG_LINKS.values() for link in side]
        meshes: dict[str, trimesh.Trimesh] = {}
        for name in names:
            parts = [v.mesh for v in self.visual_meshes if v.link == name]
            offsets = np.cumsum([0] + [len(part.vertices) for part in parts[:-1]])
            meshes[name] = trimesh.Trimesh(
                np.concatenate([part.vertices for part in parts]),
                np.concatenate(
                    [part.faces + offset for part, offset in zip(parts, offsets, strict=True)]
                ),
                process=False,
            )
        return meshes

    def body_mass_kg(self, link: str) -> float:
        """Mass [kg] of the pinocchio body carrying ``link`` (the trunk's holds the upper body)."""
        joint = self.model.frames[self.frame_id(link)].parentJoint
        return float(self.model.inertias[joint].mass)

    def segment_masses_kg(self) -> dict[str, float]:
        """Mass [kg] of the left thigh, shank and foot, and the lumped trunk."""
        return {
            "thigh": self.body_mass_kg("left_upperleg"),
            "shank": self.body_mass_kg("left_lowerleg"),
            "foot": self.body_mass_kg("left_foot_segment"),
            "trunk": self.body_mass_kg(ROOT_LINK),
        }

    def total_mass_kg(self) -> float:
        """Sum of every body's mass [kg]."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    def segment_lengths_m(self) -> dict[str, float]:
        """Left-leg lengths at the neutral pose [m].

        Returns:
            ``thigh`` (hip to knee joint), ``shank`` (knee to ankle joint), ``ankle_height``
            (ankle joint to sole), ``foot`` (heel to toe: the foot mesh's extent along x).
        """
        q = self.neutral_configuration()
        p = self.frame_positions(
            q, ["left_upperleg", "left_lowerleg", "left_foot_segment", "left_sole"]
        )
        foot = self.transform_frame_to_world(q, "left_foot_segment")
        vertices = np.concatenate(
            [v.mesh.vertices for v in self.visual_meshes if v.link == "left_foot_segment"]
        )
        foot_x = vertices @ foot[:3, :3].T[:, 0]
        return {
            "thigh": float(np.linalg.norm(p["left_upperleg"] - p["left_lowerleg"])),
            "shank": float(np.linalg.norm(p["left_lowerleg"] - p["left_foot_segment"])),
            "ankle_height": float(p["left_foot_segment"][2] - p["left_sole"][2]),
            "foot": float(foot_x.max() - foot_x.min()),
        }

    def mesh_bounds_in_world(self, q: np.ndarray) -> np.ndarray:
        """Axis-aligned bounds of every visual mesh at ``q``: ``[[xmin ymin zmin], [max…]]`` [m]."""
        q = self._check_q(q)
        pin.framesForwardKinematics(self.model, self.data, q)
        lows, highs = [], []
        for visual in self.visual_meshes:
            placement = self.data.oMf[self.model.getFrameId(visual.link)]
            world = visual.mesh.vertices @ placement.rotation.T + placement.translation
            lows.append(world.min(axis=0))
            highs.append(world.max(axis=0))
        return np.array([np.min(lows, axis=0), np.max(highs, axis=0)])

    def standing_height_from_meshes_m(self) -> float:
        """Sole plane to the top of the head at :meth:`neutral_configuration` [m], from meshes."""
        bounds = self.mesh_bounds_in_world(self.neutral_configuration())
        return float(bounds[1, 2])
