"""move_base's dynamic_reconfigure definition: ROS's move_base/cfg/MoveBase.cfg (``/move_base``)."""
from __future__ import annotations

from omni_common.reconfigure import RESTORE, ReconfigureSpec, entries

from .params import MoveBaseParams

MOVE_BASE = ReconfigureSpec("move_base", "MoveBase", MoveBaseParams, entries(
    "base_global_planner", "base_local_planner",
    ("planner_frequency", 0, 100), ("controller_frequency", 0, 100),
    ("planner_patience", 0, 100), ("controller_patience", 0, 100),
    ("max_planning_retries", -1, 1000), ("conservative_reset_dist", 0, 50),
    "recovery_behavior_enabled", "clearing_rotation_allowed", "shutdown_costmaps",
    ("oscillation_timeout", 0, 60), ("oscillation_distance", 0, 10),
    "make_plan_clear_costmap", "make_plan_add_unreachable_goal", RESTORE),
    node="move_base_node")
