from biped.pedestrian.mpd import (
    Intent,
    MpdModel,
    MpdParameters,
    WalkerView,
    minimal_predicted_distance,
)
from biped.pedestrian.names import DECISION_MODELS
from biped.pedestrian.orca import (
    OrcaLine,
    OrcaModel,
    OrcaParameters,
    orca_line,
    orca_velocity,
)
from biped.pedestrian.perception import MAX_LATENCY_S, Percept, Perception, RobotSighting
from biped.pedestrian.reactive import (
    MIN_STEP_WIDTH_M,
    PedestrianDecision,
    PedestrianParameters,
    ReactivePedestrian,
    closest_approach,
)
from biped.pedestrian.social_force import (
    SocialForceModel,
    SocialForceParameters,
    interaction_force,
)
from biped.pedestrian.steering import (
    DecisionModel,
    Pedestrian,
    SteeringPedestrian,
    StepAdapter,
    decision_model,
    make_pedestrian,
)
from biped.pedestrian.yielding import Yielding, time_to_collision

__all__ = [
    "DECISION_MODELS",
    "MAX_LATENCY_S",
    "MIN_STEP_WIDTH_M",
    "DecisionModel",
    "Intent",
    "MpdModel",
    "MpdParameters",
    "OrcaLine",
    "OrcaModel",
    "OrcaParameters",
    "Pedestrian",
    "PedestrianDecision",
    "PedestrianParameters",
    "Percept",
    "Perception",
    "ReactivePedestrian",
    "RobotSighting",
    "SocialForceModel",
    "SocialForceParameters",
    "SteeringPedestrian",
    "StepAdapter",
    "WalkerView",
    "Yielding",
    "closest_approach",
    "decision_model",
    "interaction_force",
    "make_pedestrian",
    "minimal_predicted_distance",
    "orca_line",
    "orca_velocity",
    "time_to_collision",
]
