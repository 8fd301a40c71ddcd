"""biped: the pedestrian's body, its dynamics, its ballistic swing and its walk.

A z-up, scaled lower-body URDF of example-robot-data's human (:class:`HumanModel`); rigid body
dynamics written in CasADi from any pinocchio model (:class:`CasadiDynamics`); the seed's gait
model and gait events (:mod:`biped.gait`); the swing as a ballistic OCP (:mod:`biped.swing`);
the whole-body walk by placo (:class:`Walker`) and its ground truth (:class:`GaitTrajectory`),
with the legs' cross-sections at the laser's height (:class:`LegSectioner`).
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
