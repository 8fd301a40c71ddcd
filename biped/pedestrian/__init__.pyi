from biped.pedestrian.reactive import (
    MIN_STEP_WIDTH_M,
    PedestrianDecision,
    PedestrianParameters,
    ReactivePedestrian,
    RobotSighting,
    closest_approach,
)

__all__ = [
    "MIN_STEP_WIDTH_M",
    "PedestrianDecision",
    "PedestrianParameters",
    "ReactivePedestrian",
    "RobotSighting",
    "closest_approach",
]
