from biped.swing.cache import SwingCache, default_cache_folder
from biped.swing.model import SegmentParameters, planar_swing_model
from biped.swing.problem import SwingProblem, SwingSpec, build_swing_problem
from biped.swing.solution import SwingSolution, SwingVerification, solve_swing

__all__ = [
    "SegmentParameters",
    "SwingCache",
    "SwingProblem",
    "SwingSolution",
    "SwingSpec",
    "SwingVerification",
    "build_swing_problem",
    "default_cache_folder",
    "planar_swing_model",
    "solve_swing",
]
