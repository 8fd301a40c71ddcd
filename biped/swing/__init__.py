"""The swing as ballistic walking, with the seed's twist: muscles in the first half only.

Mochon & McMahon (1980) model the swing phase as a double pendulum (thigh; shank with the
foot) hung from the hip, and the stance leg as an inverted pendulum about the ankle, and show
that such a passive swing reproduces walking. The seed (§3.3) adds that muscle force acts in
the first half of the swing and the second half is passive, which is why a walker cannot turn
once a swing is half done. This module solves that swing as an optimal control problem:

- **model**: a planar (sagittal, x forward, z up) 3-link chain built as a pinocchio model from
  the :class:`~biped.model.HumanModel`'s segments — never typed in. Joint 1 is the stance ankle
  (stance leg: thigh + shank, straight, the upper body's mass as a point at the hip), joint 2
  the swing hip, joint 3 the swing knee; the swing foot
  is rigid with the shank, perpendicular to it. Angles rotate about +y (z towards x):
  ``q1`` is the stance leg's lean (+ forward), ``q2`` the swing thigh relative to the stance
  leg (hip flexion is negative), ``q3`` the knee (flexion is positive);
- **the forefoot rocker** (:attr:`SwingSpec.heel_rise_rad`): in terminal stance the stance
  heel rises, the foot rolling over its toe, so the stance ankle goes up and forward on a
  prescribed path (:func:`~biped.swing.problem.stance_ankle_motion`; the push-off is
  kinematic, as the swing foot's plantarflexion is). The chain is rooted at the ankle's
  flat-foot place and the root translates without turning, so its dynamics are a fixed
  root's under the effective gravity g - a (tested against pinocchio with the root on two
  prismatic joints); the world is the model's points plus the ankle's offset;
- **controls**: hip and knee torque, piecewise constant on each interval of the first half of
  the swing, zero in the second half; no stance-ankle torque;
- **cost**: ∫ (τ_hip² + τ_knee²) dt, plus, with a toe-off knee target (where the stance
  leaves the knee, :attr:`SwingSpec.toe_off_knee_rad`), its squared miss weighted;
- **boundary conditions**: at toe-off the swing toe is on the floor one step behind (it was
  just in contact, so its velocity is zero); at heel strike the heel is on the floor one step
  ahead and the knee is extended; over the swing the hip advances by the walking speed times
  the swing time (or up to :attr:`SwingSpec.hip_travel_slack` less: double support makes up
  the rest);
- **path constraints**: the swing foot's heel and toe stay above the floor, and above the toe
  clearance (1 cm by default) in the middle 60 % of the swing; the heel comes down at heel
  strike (it does not graze the floor); no knee hyperextension, and no more flexion than
  :attr:`SwingSpec.knee_max_rad` (the least-torque swing would fold it to 120°);
- **transcription**: Hermite–Simpson collocation (30 intervals by default), solved by IPOPT
  through CasADi with exact Hessians.

:func:`build_swing_problem` returns the inspectable problem; :func:`solve_swing` its
solution, or raises :class:`~biped.errors.GaitInfeasible` with IPOPT's status. A
:class:`SwingCache` keeps solutions by parameters, so many similar walkers solve once.
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
