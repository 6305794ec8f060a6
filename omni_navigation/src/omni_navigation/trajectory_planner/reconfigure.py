"""TrajectoryPlannerROS's dynamic_reconfigure definition: ROS's base_local_planner/cfg/
BaseLocalPlanner.cfg, at ``/move_base/TrajectoryPlannerROS`` (the fields' declared ranges are the
.cfg's bounds already)."""
from __future__ import annotations

from omni_common.reconfigure import RESTORE, ReconfigureSpec, entries

from .params import TrajectoryPlannerParams

BASE_LOCAL_PLANNER = ReconfigureSpec("base_local_planner", "BaseLocalPlanner",
                                     TrajectoryPlannerParams, entries(
    "acc_lim_x", "acc_lim_y", "acc_lim_theta", "max_vel_x", "min_vel_x", "max_vel_theta",
    "min_vel_theta", "min_in_place_vel_theta", "sim_time", "sim_granularity",
    "angular_sim_granularity", "path_distance_bias", "goal_distance_bias", "occdist_scale",
    "oscillation_reset_dist", "escape_reset_dist", "escape_reset_theta", "vx_samples",
    "vtheta_samples", "heading_lookahead", "holonomic_robot", "escape_vel", "dwa",
    "heading_scoring", "heading_scoring_timestep", "simple_attractor", "y_vels", RESTORE),
    node="base_local_planner")
