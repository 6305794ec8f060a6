"""TrajectoryPlannerROS in Python (base_local_planner): trajectory rollout or DWA sampling over
the generator and critics it shares with DWAPlannerROS (``local_planner``)."""
from .params import ALIASES, TrajectoryPlannerParams, trajectory_planner_params
from .planner import TrajectoryPlanner, make_critics

__all__ = ["ALIASES", "TrajectoryPlanner", "TrajectoryPlannerParams", "make_critics",
           "trajectory_planner_params"]
