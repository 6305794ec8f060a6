"""DWAPlannerROS's dynamic_reconfigure definition: ROS's dwa_local_planner/cfg/DWAPlanner.cfg, at
``/move_base/DWAPlannerROS``."""
from __future__ import annotations

from omni_common.reconfigure import RESTORE, ReconfigureSpec, entries

from .params import DWAParams

# base_local_planner's LocalPlannerLimits (shared by its local planners), then DWAPlanner.cfg's own
DWA_PLANNER = ReconfigureSpec("dwa_local_planner", "DWAPlanner", DWAParams, entries(
    ("max_vel_trans", 0, None), ("min_vel_trans", 0, None), "max_vel_x", "min_vel_x",
    "max_vel_y", "min_vel_y", ("max_vel_theta", 0, None), ("min_vel_theta", 0, None),
    ("acc_lim_x", 0, 20), ("acc_lim_y", 0, 20), ("acc_lim_theta", 0, 20),
    ("acc_lim_trans", 0, None), "prune_plan", "xy_goal_tolerance", "yaw_goal_tolerance",
    "trans_stopped_vel", "theta_stopped_vel",
    ("sim_time", 0, None), ("sim_granularity", 0, None), ("angular_sim_granularity", 0, None),
    ("path_distance_bias", 0, None), ("goal_distance_bias", 0, None),
    ("occdist_scale", 0, None), ("twirling_scale", 0, None), ("stop_time_buffer", 0, None),
    ("oscillation_reset_dist", 0, None), ("oscillation_reset_angle", 0, None),
    "forward_point_distance", ("scaling_speed", 0, None), ("max_scaling_factor", 0, None),
    ("vx_samples", 1, None), ("vy_samples", 1, None), ("vth_samples", 1, None),
    "use_dwa", RESTORE), node="dwa_local_planner")
