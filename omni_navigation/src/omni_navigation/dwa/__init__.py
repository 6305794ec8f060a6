"""DWAPlannerROS in Python: dynamic-window sampling, batch roll-out, critics."""
from .params import ALIASES, DWAParams
from .planner import DWAPlanner

__all__ = ["ALIASES", "DWAParams", "DWAPlanner"]
