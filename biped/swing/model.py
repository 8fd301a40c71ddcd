"""The swing's model: the walker's segments and the planar 3-link chain built from them."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from biped.model import HumanModel

__all__ = ["SegmentParameters", "planar_swing_model"]


@dataclass(frozen=True)
class SegmentParameters:
    """Sagittal-plane segment parameters of one subject, read from a :class:`HumanModel`.

    Centres of mass are given in the segment's joint frame at the neutral pose (x forward,
    z up): the thigh's relative to the hip, the shank-and-foot's relative to the knee.

    Attributes:
        thigh_length_m: Hip to knee [m].
        shank_length_m: Knee to ankle [m].
        ankle_height_m: Ankle to sole [m].
        heel_m: Heel behind the ankle, along the sole [m].
        toe_m: Toe tip ahead of the ankle, along the sole [m].
        hat_mass_kg: Head, arms and trunk (with the pelvis): a point mass at the hip [kg].
        thigh_mass_kg: One thigh [kg].
        thigh_com_m: (x, z) of the thigh's centre of mass [m].
        thigh_inertia_kgm2: Thigh inertia about the sagittal axis through its COM [kg m²].
        shank_mass_kg: One shank [kg].
        shank_com_m: (x, z) of the shank's centre of mass relative to the knee [m].
        shank_inertia_kgm2: Shank inertia about the sagittal axis through its COM [kg m²].
        foot_mass_kg: One foot [kg].
        foot_com_m: (x, z) of the foot's centre of mass relative to the knee [m].
        foot_inertia_kgm2: Foot inertia about the sagittal axis through its COM [kg m²].
    """

    thigh_length_m: float
    shank_length_m: float
    ankle_height_m: float
    heel_m: float
    toe_m: float
    hat_mass_kg: float
    thigh_mass_kg: float
    thigh_com_m: tuple[float, float]
    thigh_inertia_kgm2: float
    shank_mass_kg: float
    shank_com_m: tuple[float, float]
    shank_inertia_kgm2: float
    foot_mass_kg: float
    foot_com_m: tuple[float, float]
    foot_inertia_kgm2: float

    @property
    def leg_length_m(self) -> float:
        """Hip to ankle with the knee straight [m]."""
        return self.thigh_length_m + self.shank_length_m

    @classmethod
    def from_human(cls, human: HumanModel, side: str = "left") -> SegmentParameters:
        """Measure one leg of ``human`` at its neutral pose (both legs are alike)."""
        model, data = human.model, human.model.createData()
        q = human.neutral_configuration()
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)

        def body(joint: str) -> tuple[float, np.ndarray, float]:
            index = model.getJointId(joint)
            inertia = model.inertias[index]
            placement = data.oMi[index]
            com = placement.act(inertia.lever)
            rotational = placement.rotation @ inertia.inertia @ placement.rotation.T
            return float(inertia.mass), com, float(rotational[1, 1])

        hip = data.oMi[model.getJointId(f"{side}_hip_Z")].translation
        knee = data.oMi[model.getJointId(f"{side}_knee_Z")].translation
        ankle = data.oMi[model.getJointId(f"{side}_ankle_Z")].translation
        sole = data.oMf[human.frame_id(f"{side}_sole")].translation
        thigh_m, thigh_c, thigh_i = body(f"{side}_hip_Y")
        shank_m, shank_c, shank_i = body(f"{side}_knee_Z")
        foot_m, foot_c, foot_i = body(f"{side}_ankle_X")
        placement = data.oMf[human.frame_id(f"{side}_foot_segment")]
        vertices = np.concatenate(
            [v.mesh.vertices for v in human.visual_meshes if v.link == f"{side}_foot_segment"]
        )
        foot_x = (vertices @ placement.rotation.T + placement.translation)[:, 0] - ankle[0]
        hat = human.body_mass_kg("trunk")

        def xz(point: np.ndarray, origin: np.ndarray) -> tuple[float, float]:
            return float(point[0] - origin[0]), float(point[2] - origin[2])

        return cls(
            thigh_length_m=float(np.linalg.norm(hip - knee)),
            shank_length_m=float(np.linalg.norm(knee - ankle)),
            ankle_height_m=float(ankle[2] - sole[2]),
            heel_m=float(-foot_x.min()),
            toe_m=float(foot_x.max()),
            hat_mass_kg=hat,
            thigh_mass_kg=thigh_m,
            thigh_com_m=xz(thigh_c, hip),
            thigh_inertia_kgm2=thigh_i,
            shank_mass_kg=shank_m,
            shank_com_m=xz(shank_c, knee),
            shank_inertia_kgm2=shank_i,
            foot_mass_kg=foot_m,
            foot_com_m=xz(foot_c, knee),
            foot_inertia_kgm2=foot_i,
        )

    def key(self) -> tuple[float, ...]:
        """The parameters as a flat tuple rounded to 1e-9, for caching."""
        values: list[float] = []
        for item in dataclasses.astuple(self):
            values.extend(item if isinstance(item, tuple) else (item,))
        return tuple(round(float(v), 9) for v in values)


def _planar_inertia(mass: float, com_xz: tuple[float, float], inertia_yy: float) -> pin.Inertia:
    """A spatial inertia for the planar model: only I_yy acts in the sagittal plane."""
    lever = np.array([com_xz[0], 0.0, com_xz[1]])
    return pin.Inertia(mass, lever, np.diag([inertia_yy, inertia_yy, inertia_yy]))


def planar_swing_model(segments: SegmentParameters) -> pin.Model:
    """The 3-link sagittal model of the swing as a pinocchio model (see the module docstring).

    Frames: ``hip``, ``swing_knee``, ``swing_ankle``. The stance ankle is at (0, 0, ankle
    height) in the world. Heel and toe are placed by :func:`foot_points`, because the foot
    turns at the ankle in early swing (:func:`plantarflexion_rad`).
    """
    model = pin.Model()
    model.name = "ballistic_swing"
    leg = segments.leg_length_m
    s = segments
    ankle = model.addJoint(
        0,
        pin.JointModelRY(),
        pin.SE3(np.eye(3), np.array([0.0, 0.0, s.ankle_height_m])),
        "stance_ankle",
    )
    # The stance leg: the knee straight, the thigh's COM measured from the hip going down, so in
    # the ankle's frame it is at leg + z (z < 0); the shank's the same from the knee.
    model.appendBodyToJoint(
        ankle,
        _planar_inertia(
            s.thigh_mass_kg, (s.thigh_com_m[0], leg + s.thigh_com_m[1]), s.thigh_inertia_kgm2
        ),
        pin.SE3.Identity(),
    )
    model.appendBodyToJoint(
        ankle,
        _planar_inertia(
            s.shank_mass_kg,
            (s.shank_com_m[0], s.shank_length_m + s.shank_com_m[1]),
            s.shank_inertia_kgm2,
        ),
        pin.SE3.Identity(),
    )
    model.appendBodyToJoint(
        ankle,
        pin.Inertia(s.hat_mass_kg, np.array([0.0, 0.0, leg]), np.zeros((3, 3))),
        pin.SE3.Identity(),
    )
    hip = model.addJoint(
        ankle, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.0, leg])), "swing_hip"
    )
    model.appendBodyToJoint(
        hip,
        _planar_inertia(s.thigh_mass_kg, s.thigh_com_m, s.thigh_inertia_kgm2),
        pin.SE3.Identity(),
    )
    knee = model.addJoint(
        hip,
        pin.JointModelRY(),
        pin.SE3(np.eye(3), np.array([0.0, 0.0, -s.thigh_length_m])),
        "swing_knee",
    )
    model.appendBodyToJoint(
        knee,
        _planar_inertia(s.shank_mass_kg, s.shank_com_m, s.shank_inertia_kgm2),
        pin.SE3.Identity(),
    )
    model.appendBodyToJoint(
        knee,
        _planar_inertia(s.foot_mass_kg, s.foot_com_m, s.foot_inertia_kgm2),
        pin.SE3.Identity(),
    )
    for name, joint, xyz in (
        ("hip", hip, (0.0, 0.0, 0.0)),
        ("swing_knee", knee, (0.0, 0.0, 0.0)),
        ("swing_ankle", knee, (0.0, 0.0, -s.shank_length_m)),
    ):
        model.addFrame(
            pin.Frame(name, joint, pin.SE3(np.eye(3), np.array(xyz)), pin.FrameType.OP_FRAME)
        )
    return model
