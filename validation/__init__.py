"""validation: run encounters, compare what came of them with the truth, report it.

- :mod:`validation.run`: one encounter — :mod:`~validation.run.scenario` (its set-up),
  :mod:`~validation.run.simulation` (the closed loop) and :mod:`~validation.run.outcome` (what
  came of it: the seed's taxonomy, proxemics).
- :mod:`validation.compare`: many runs against the truth or each other —
  :mod:`~validation.compare.metrics` (estimator metrics), :mod:`~validation.compare.estimator`
  (the accuracy report's trials and trackers) and :mod:`~validation.compare.evaluation` (the
  controllers on shared seeds).
- :mod:`validation.reports`: the files people read — ``<name>_plots`` and
  ``write_<name>_report`` for the estimator, an encounter and an evaluation, and the tracks of
  ``pedlab track`` (:mod:`~validation.reports.tracks`).
- :mod:`validation.datasets`: gait datasets (:mod:`~validation.datasets.samples`: what a
  sample is and how it is drawn; :mod:`~validation.datasets.dataset`: on disk).
- :mod:`validation.viewer` (meshcat), :mod:`validation.bench` and :mod:`validation.cli`
  (``pedlab``, one module per command group).
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
