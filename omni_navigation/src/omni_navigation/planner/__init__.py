"""Global planning on a costmap: Dijkstra and A* (navfn / global_planner-like)."""
from .global_planner import NAVFN_FIXED, GlobalPlanner, GlobalPlannerParams, PlanResult

__all__ = ["NAVFN_FIXED", "GlobalPlanner", "GlobalPlannerParams", "PlanResult"]
