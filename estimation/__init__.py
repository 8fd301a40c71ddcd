"""estimation: leg detection, association and the seed's stage-switched Kalman filter.

Scans in, a :class:`PedestrianEstimate` per scan out (:class:`PedestrianTracker`): leg
candidates from range jumps and width gates (:func:`detect_legs`), a track born from a moving
pair and fed by a χ²-gated global nearest neighbour (:mod:`estimation.association`), one
Kalman filter per leg with the seed's stage-dependent acceleration input (eqs. 5-16,
:class:`LegFilter`), and the gait stage, landings — from the legs' measured centres settling
into footprints, or by the seed's speed rule (:class:`LandingRule`) — and learned T_i and d
(:class:`StageEstimator`). The estimator sees scans and the sensor pose only.
"""

from estimation.association import (
    CHI2_2DOF_95,
    CHI2_2DOF_99,
    AssociationParameters,
    TrackInitiator,
    associate,
    associate_with_stops,
)
from estimation.errors import EstimationError
from estimation.kalman import (
    FilterParameters,
    LegFilter,
    LegPhase,
    seed_acceleration_input,
    transition_matrices,
)
from estimation.legs import DetectorParameters, LegCandidate, detect_legs
from estimation.stage import (
    Landing,
    LandingRule,
    StageEstimator,
    StageParameters,
    StageState,
    side_by_eq19,
    side_by_walking_direction,
)
from estimation.tracker import (
    LegEstimate,
    PedestrianEstimate,
    PedestrianTracker,
    TimestampError,
    TrackerParameters,
)

__all__ = [
    "CHI2_2DOF_95",
    "CHI2_2DOF_99",
    "AssociationParameters",
    "DetectorParameters",
    "EstimationError",
    "FilterParameters",
    "Landing",
    "LandingRule",
    "LegCandidate",
    "LegEstimate",
    "LegFilter",
    "LegPhase",
    "PedestrianEstimate",
    "PedestrianTracker",
    "StageEstimator",
    "StageParameters",
    "StageState",
    "TimestampError",
    "TrackInitiator",
    "TrackerParameters",
    "associate",
    "associate_with_stops",
    "detect_legs",
    "seed_acceleration_input",
    "side_by_eq19",
    "side_by_walking_direction",
    "transition_matrices",
]
