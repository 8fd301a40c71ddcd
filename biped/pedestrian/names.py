"""The walkers' decision models by name (no imports: the CLI lists them at start-up)."""

__all__ = ["DECISION_MODELS"]

DECISION_MODELS = ("seed", "mpd", "social-force")
"""The walkers' decision models by name: ``seed`` is :class:`ReactivePedestrian` (the seed's
hypothesis: it decides at its landings, reading the robot's turning), ``mpd`` the minimal
predicted distance regulation of :mod:`biped.pedestrian.mpd` (Olivier et al. 2012, 2013),
``social-force`` the social force model of :mod:`biped.pedestrian.social_force` (Helbing &
Molnár 1995, as fitted by Moussaïd et al. 2009); the last two are walked by
:class:`~biped.pedestrian.steering.SteeringPedestrian`."""
