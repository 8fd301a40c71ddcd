from biped.pedestrian.mpd import (
    Intent,
    MpdModel,
    MpdParameters,
    WalkerView,
    minimal_predicted_distance,
)
from biped.pedestrian.perception import MAX_LATENCY_S, Percept, Perception, RobotSighting
from biped.pedestrian.reactive import (
    DECISION_MODELS,
    MIN_STEP_WIDTH_M,
    PedestrianDecision,
    PedestrianParameters,
    ReactivePedestrian,
    closest_approach,
)
from biped.pedestrian.steering import (
    Pedestrian,
    SteeringPedestrian,
    StepAdapter,
    make_pedestrian,
)

__all__ = [
    "DECISION_MODELS",
    "MAX_LATENCY_S",
    "MIN_STEP_WIDTH_M",
    "Intent",
    "MpdModel",
    "MpdParameters",
    "Pedestrian",
    "PedestrianDecision",
    "PedestrianParameters",
    "Percept",
    "Perception",
    "ReactivePedestrian",
    "RobotSighting",
    "SteeringPedestrian",
    "StepAdapter",
    "WalkerView",
    "closest_approach",
    "make_pedestrian",
    "minimal_predicted_distance",
]
