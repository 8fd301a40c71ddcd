from estimation.association import (
    CHI2_2DOF_95,
    CHI2_2DOF_99,
    AssociationParameters,
    assign,
    associate,
    associate_with_stops,
    leg_costs,
)
from estimation.background import BackgroundParameters, LogFreeSpace, StaticWorldModel
from estimation.backward import BackwardExtension, BackwardParameters
from estimation.cut import CutModel, CutOffset
from estimation.deletion import DeletionParameters, PersonDeleter
from estimation.errors import EstimationError, TimestampError
from estimation.initiation import InitiationParameters, PersonInitiator
from estimation.kalman import (
    FilterParameters,
    LegFilter,
    LegPhase,
    seed_acceleration_input,
    transition_matrices,
)
from estimation.landing import (
    ChangeLandingDetector,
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
    TrackerParameters,
)

__all__ = [
    "CHI2_2DOF_95",
    "CHI2_2DOF_99",
    "AssociationParameters",
    "BackgroundParameters",
    "BackwardExtension",
    "BackwardParameters",
    "ChangeLandingDetector",
    "CutModel",
    "CutOffset",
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
    "LogFreeSpace",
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
