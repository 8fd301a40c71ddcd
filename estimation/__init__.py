"""estimation: leg detection, the static world, many persons, the seed's stage-switched KF.

Scans in, one :class:`PedestrianEstimate` per person per scan out
(:class:`MultiPersonTracker`; :class:`PedestrianTracker` is the one-person view). The parts,
each with one job and visited once per scan: :func:`detect_legs` (range jumps, width gates),
:class:`StaticWorldModel` (the background learned online in the fixed frame),
:class:`Person` (the seed's two legs: one Kalman filter per leg with the stage-dependent
acceleration input, eqs. 5-16, :class:`LegFilter`, and the gait stage and learned T_i and d,
:class:`StageEstimator`, whose landing detector — :class:`SpeedLandingDetector`, the seed's
rule, or :class:`FootprintLandingDetector` — ends each swing), :func:`assign` (χ²-gated
global assignment of candidates to every person's legs), :class:`PersonInitiator` (a person
only from walking evidence) and :class:`PersonDeleter`. The estimator sees scans and the
sensor pose only.
"""

from estimation.association import (
    CHI2_2DOF_95,
    CHI2_2DOF_99,
    AssociationParameters,
    assign,
    associate,
    associate_with_stops,
    leg_costs,
)
from estimation.background import BackgroundParameters, StaticWorldModel
from estimation.deletion import DeletionParameters, PersonDeleter
from estimation.errors import EstimationError
from estimation.initiation import InitiationParameters, PersonInitiator
from estimation.kalman import (
    FilterParameters,
    LegFilter,
    LegPhase,
    seed_acceleration_input,
    transition_matrices,
)
from estimation.landing import (
    FootprintLandingDetector,
    Landing,
    LandingDetector,
    LandingRule,
    SpeedLandingDetector,
)
from estimation.legs import DetectorParameters, LegCandidate, detect_legs
from estimation.person import LegEstimate, PedestrianEstimate, Person, PersonParameters
from estimation.stage import (
    StageEstimator,
    StageParameters,
    StageState,
    side_by_eq19,
    side_by_walking_direction,
)
from estimation.tracker import (
    MultiPersonTracker,
    PedestrianTracker,
    TimestampError,
    TrackerParameters,
)

__all__ = [
    "CHI2_2DOF_95",
    "CHI2_2DOF_99",
    "AssociationParameters",
    "BackgroundParameters",
    "DeletionParameters",
    "DetectorParameters",
    "EstimationError",
    "FilterParameters",
    "FootprintLandingDetector",
    "InitiationParameters",
    "Landing",
    "LandingDetector",
    "LandingRule",
    "LegCandidate",
    "LegEstimate",
    "LegFilter",
    "LegPhase",
    "MultiPersonTracker",
    "PedestrianEstimate",
    "PedestrianTracker",
    "Person",
    "PersonDeleter",
    "PersonInitiator",
    "PersonParameters",
    "SpeedLandingDetector",
    "StageEstimator",
    "StageParameters",
    "StageState",
    "StaticWorldModel",
    "TimestampError",
    "TrackerParameters",
    "assign",
    "associate",
    "associate_with_stops",
    "detect_legs",
    "leg_costs",
    "seed_acceleration_input",
    "side_by_eq19",
    "side_by_walking_direction",
    "transition_matrices",
]
