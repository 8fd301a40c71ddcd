from biped.walk.frames import configuration_to_world
from biped.walk.live import LiveWalk
from biped.walk.placement import Step
from biped.walk.targets import PushOff, StanceKnee
from biped.walk.walker import Walker

__all__ = ["LiveWalk", "PushOff", "StanceKnee", "Step", "Walker", "configuration_to_world"]
