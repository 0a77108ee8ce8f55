"""The subtasks of Sec. III-B: what a term of eq. (21)-(23) is, and the built-in ones.

To write your own, subclass ``Subtask``, set its ``name`` and ``level`` (a ``Level``) and return a
20-vector from ``torque(ctx)``, reading this cycle's state from the ``CycleContext``; see docs/subtasks.md.
"""

from .arm_singularity import ArmSingularityAvoidance, ArmSingularityParams
from .base import CycleContext, InPlaceSubtask, Level, Subtask, paper_norm
from .damping import NullSpaceDamping, NullSpaceDampingParams
from .end_stops import END_STOPS_I, END_STOPS_II, EndStopParams, EndStops
from .platform_collision import PLATFORM_LEVEL_I, PLATFORM_LEVEL_II, PlatformCollisionAvoidance, PlatformCollisionParams
from .platform_singularity import PlatformSingularityAvoidance, PlatformSingularityParams
from .self_collision import LEVEL_I, LEVEL_II, SelfCollisionAvoidance, SelfCollisionParams, SelfCollisionScene
from .torso_base import BaseImpedance, BaseImpedanceParams, TorsoImpedance, TorsoImpedanceParams

__all__ = (
    # Writing a subtask
    "CycleContext",
    "InPlaceSubtask",
    "Level",
    "Subtask",
    "paper_norm",
    # The built-in subtasks, their parameters and the two levels' defaults
    "ArmSingularityAvoidance",
    "ArmSingularityParams",
    "BaseImpedance",
    "BaseImpedanceParams",
    "END_STOPS_I",
    "END_STOPS_II",
    "EndStopParams",
    "EndStops",
    "LEVEL_I",
    "LEVEL_II",
    "NullSpaceDamping",
    "NullSpaceDampingParams",
    "PLATFORM_LEVEL_I",
    "PLATFORM_LEVEL_II",
    "PlatformCollisionAvoidance",
    "PlatformCollisionParams",
    "PlatformSingularityAvoidance",
    "PlatformSingularityParams",
    "SelfCollisionAvoidance",
    "SelfCollisionParams",
    "SelfCollisionScene",
    "TorsoImpedance",
    "TorsoImpedanceParams",
)
