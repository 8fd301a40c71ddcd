from biped.anthropometry import (
    HEIGHT_RANGE_M,
    MASS_RANGE_KG,
    SEGMENT_LENGTH_FRACTIONS,
    SEGMENT_MASS_FRACTIONS,
    SegmentNorm,
)
from biped.dynamics import SUPPORTED_JOINTS, CasadiDynamics
from biped.errors import BipedError, FrameNotFound, GaitInfeasible, UnsupportedJoint
from biped.gait import (
    AccelerationForm,
    GaitEvent,
    GaitParameters,
    Stage,
    seed_acceleration_magnitude,
    seed_idling_acceleration,
    seed_idling_speed,
    seed_stage,
    stage_labels,
)
from biped.model import FREE_JOINTS, LEG_LINKS, HumanModel, VisualMesh, source_urdf_path
from biped.section import LegSection, LegSectioner
from biped.swing import (
    SegmentParameters,
    SwingCache,
    SwingProblem,
    SwingSolution,
    SwingSpec,
    SwingVerification,
    build_swing_problem,
    planar_swing_model,
    solve_swing,
)
from biped.trajectory import GaitTrajectory
from biped.walk import LiveWalk, Step, Walker, configuration_to_world

__all__ = [
    "FREE_JOINTS",
    "HEIGHT_RANGE_M",
    "LEG_LINKS",
    "MASS_RANGE_KG",
    "SEGMENT_LENGTH_FRACTIONS",
    "SEGMENT_MASS_FRACTIONS",
    "SUPPORTED_JOINTS",
    "AccelerationForm",
    "BipedError",
    "CasadiDynamics",
    "FrameNotFound",
    "GaitEvent",
    "GaitInfeasible",
    "GaitParameters",
    "GaitTrajectory",
    "HumanModel",
    "LegSection",
    "LegSectioner",
    "LiveWalk",
    "SegmentNorm",
    "SegmentParameters",
    "Stage",
    "Step",
    "SwingCache",
    "SwingProblem",
    "SwingSolution",
    "SwingSpec",
    "SwingVerification",
    "UnsupportedJoint",
    "VisualMesh",
    "Walker",
    "build_swing_problem",
    "configuration_to_world",
    "planar_swing_model",
    "seed_acceleration_magnitude",
    "seed_idling_acceleration",
    "seed_idling_speed",
    "seed_stage",
    "solve_swing",
    "source_urdf_path",
    "stage_labels",
]
