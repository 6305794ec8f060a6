"""move_base in Python: the PLANNING / CONTROLLING / CLEARING cycle and its recoveries."""
from .core import MoveBaseCore, Outcome, State, StepResult
from .params import MoveBaseParams, RotateRecoveryParams
from .recovery import ClearCostmapRecovery, Recovery, RotateRecovery

__all__ = ["MoveBaseParams", "RotateRecoveryParams", "ClearCostmapRecovery", "Recovery",
           "RotateRecovery", "MoveBaseCore", "Outcome", "State", "StepResult"]
