"""Errors raised by :mod:`biped`, under one base class."""

from __future__ import annotations

from common.errors import PicklesByArguments

__all__ = ["BipedError", "FrameNotFound", "GaitInfeasible", "UnsupportedJoint"]


class BipedError(Exception):
    """Base class of every error raised by :mod:`biped`."""


class FrameNotFound(BipedError, KeyError, PicklesByArguments):
    """A frame name that the human model does not have.

    Attributes:
        name: The name asked for.
        available: The frame names the model does have, sorted.
    """

    def __init__(self, name: str, available: list[str]) -> None:
        self.arguments = (name, available)
        self.name = name
        self.available = sorted(available)
        super().__init__(f"no frame named {name!r}; the model has: {', '.join(self.available)}")

    def __str__(self) -> str:
        return str(self.args[0])


class UnsupportedJoint(BipedError, PicklesByArguments):
    """A pinocchio joint type that :mod:`biped.dynamics` cannot express in CasADi.

    Attributes:
        joint_name: The joint's name in the pinocchio model.
        joint_type: Its pinocchio short name, e.g. ``"JointModelSpherical"``.
        supported: The joint types that are supported.
    """

    def __init__(self, joint_name: str, joint_type: str, supported: tuple[str, ...]) -> None:
        self.arguments = (joint_name, joint_type, supported)
        self.joint_name = joint_name
        self.joint_type = joint_type
        self.supported = supported
        super().__init__(
            f"joint {joint_name!r} is a {joint_type}; "
            f"biped.dynamics supports {', '.join(supported)}"
        )


class GaitInfeasible(BipedError, PicklesByArguments):
    """The swing optimal control problem has no solution IPOPT could find.

    Attributes:
        status: IPOPT's return status, e.g. ``"Infeasible_Problem_Detected"``.
        parameters: What was asked (a :class:`biped.swing.SwingSpec` or gait parameters).
    """

    def __init__(self, status: str, parameters: object) -> None:
        self.arguments = (status, parameters)
        self.status = status
        self.parameters = parameters
        super().__init__(f"no swing found for {parameters} (IPOPT: {status})")
