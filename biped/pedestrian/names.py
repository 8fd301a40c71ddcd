"""The walkers' decision models by name (no imports: the CLI lists them at start-up)."""

__all__ = ["DECISION_MODELS", "DEFAULT_LATENCY_S", "DEFAULT_MODEL"]

DECISION_MODELS = ("seed", "mpd", "social-force", "orca")
"""The walkers' decision models by name: ``seed`` is :class:`ReactivePedestrian` (the seed's
hypothesis: it decides at its landings, reading the robot's turning), ``mpd`` the minimal
predicted distance regulation of :mod:`biped.pedestrian.mpd` (Olivier et al. 2012, 2013),
``social-force`` the social force model of :mod:`biped.pedestrian.social_force` (Helbing &
Molnár 1995, as fitted by Moussaïd et al. 2009), ``orca`` optimal reciprocal collision
avoidance of :mod:`biped.pedestrian.orca` (van den Berg et al. 2011); the last three are
walked by :class:`~biped.pedestrian.steering.SteeringPedestrian`."""

DEFAULT_MODEL = "mpd"
"""The walkers' decision model unless one is asked for: the one that meets the most of the
pedestrian targets V1-V8 (``pedlab report pedestrian``: ``mpd`` meets all seven counted,
``orca`` five, ``seed`` four and ``social-force`` three; with yielding every model gives way
to a robot that drives through)."""

DEFAULT_LATENCY_S = 0.15
"""The walkers' perceptual latency unless one is asked for [s]: the fastest foot corrections
measured in people come ~155 ms after the cue (Zhang et al. 2020)."""
