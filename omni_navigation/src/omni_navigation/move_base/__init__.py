"""move_base in Python: the PLANNING / CONTROLLING / CLEARING cycle and its recoveries."""
from .core import BackgroundPlanner, MoveBaseCore, Outcome, State, StepResult
from .params import ClearCostmapRecoveryParams, MoveBaseParams, RotateRecoveryParams
from .recovery import (
    ClearCostmapRecovery,
    Recovery,
    RecoverySpec,
    RotateRecovery,
    make_recoveries,
    recovery_specs,
)

__all__ = ["BackgroundPlanner", "ClearCostmapRecovery", "ClearCostmapRecoveryParams",
           "MoveBaseCore", "MoveBaseParams", "Outcome", "Recovery", "RecoverySpec",
           "RotateRecovery", "RotateRecoveryParams", "State", "StepResult", "make_recoveries",
           "recovery_specs"]
