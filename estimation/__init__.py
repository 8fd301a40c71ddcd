"""estimation: leg detection, the static world, many persons, the seed's stage-switched KF.

Scans in, one :class:`PedestrianEstimate` per person per scan out
(:class:`MultiPersonTracker`; :class:`PedestrianTracker` is the one-person view). The parts,
each with one job and visited once per scan: :func:`detect_legs` (range jumps, width gates),
:class:`StaticWorldModel` (the background learned online in the fixed frame),
:class:`Person` (the seed's two legs: one Kalman filter per leg with the stage-dependent
acceleration input, eqs. 5-16, :class:`LegFilter`, and the gait stage and learned T_i and d,
:class:`StageEstimator`, whose landing detector — :class:`SpeedLandingDetector`, the seed's
rule, :class:`FootprintLandingDetector` or :class:`ChangeLandingDetector`, a likelihood ratio
test — ends each swing), :func:`assign` (χ²-gated global assignment of candidates to every
person's legs), :class:`PersonInitiator` (a person only from walking evidence) and
:class:`PersonDeleter`. The estimator sees scans and the sensor pose only; offline, a log read
whole, :class:`BackwardExtension` carries each person back through the scans before it was
confirmed.
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
