"""move_base in Python: the PLANNING / CONTROLLING / CLEARING cycle and its recoveries."""
from .core import BackgroundPlanner, MoveBaseCore, Outcome, State, StepResult
from .params import (
    ClearCostmapRecoveryParams,
    MoveBaseParams,
    RecoverySpec,
    RotateRecoveryParams,
    recovery_specs,
)
from .recovery import ClearCostmapRecovery, Recovery, RotateRecovery, make_recoveries

__all__ = ["BackgroundPlanner", "ClearCostmapRecovery", "ClearCostmapRecoveryParams",
           "MoveBaseCore", "MoveBaseParams", "Outcome", "Recovery", "RecoverySpec",
           "RotateRecovery", "RotateRecoveryParams", "State", "StepResult", "make_recoveries",
           "recovery_specs"]
