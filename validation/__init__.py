"""validation: comparing estimates with the ground truth, reports, views and the CLI.

:mod:`validation.metrics` (estimator metrics), :mod:`validation.report` (the estimator
accuracy report), :mod:`validation.tracks` (tracker output as Parquet),
:mod:`validation.dataset` (gait datasets), :mod:`validation.viewer` (meshcat),
:mod:`validation.scenario`,
:mod:`validation.simulation` (the closed loop), :mod:`validation.outcome` (encounter metrics),
:mod:`validation.encounter` (one encounter's report), :mod:`validation.evaluation` (the Monte
Carlo comparison), :mod:`validation.bench` and :mod:`validation.cli` (``pedlab``).
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
