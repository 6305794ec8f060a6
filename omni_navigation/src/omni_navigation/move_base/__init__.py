"""move_base in Python: the PLANNING / CONTROLLING / CLEARING cycle and its recoveries."""
from .params import MoveBaseParams, RotateRecoveryParams
from .recovery import ClearCostmapRecovery, Recovery, RotateRecovery
from .state_machine import MoveBaseCore, Outcome, State, StepResult

__all__ = ["MoveBaseParams", "RotateRecoveryParams", "ClearCostmapRecovery", "Recovery",
           "RotateRecovery", "MoveBaseCore", "Outcome", "State", "StepResult"]
