"""The registries of move_base's planners: what ``base_global_planner`` and
``base_local_planner`` load (pluginlib lookup names, as move_base takes them).

- global planners: ``navfn/NavfnROS`` (navfn's fixed neutral 50, factor 0.8, lethal 253) and
  ``global_planner/GlobalPlanner``, both ``planner.GlobalPlanner`` with ``GlobalPlannerParams``;
  factory(params) -> the core planner; ROS side ``move_base.global_planner_ros`` (its ``plan``,
  ``potential`` and ``make_plan``), built as ``binding(class name, planner, costmap, goal_pose)``.
- local planners: ``base_local_planner/TrajectoryPlannerROS`` (``TrajectoryPlannerParams``,
  BaseLocalPlanner.cfg) and ``dwa_local_planner/DWAPlannerROS`` (``DWAParams``, DWAPlanner.cfg);
  factory(params) -> the core planner; ROS side ``move_base.local_planner_ros``, built as
  ``binding(plugin, planner, local costmap, global frame)``.

A planner reads its parameters in ``~<class name>/`` (``NavfnROS``, ``DWAPlannerROS``, ...); a
local planner's controller_frequency defaults to move_base's. ``move_base.config`` reads them,
``move_base.planners_ros.load_planners`` builds them. ``PLANNER_*``: their part of move_base's
ROS API (``move_base_node.API``).
"""
from __future__ import annotations

from omni_common.api import ParamSet, Topic
from omni_common.params import from_mapping

from ..dwa import ALIASES as DWA_ALIASES
from ..dwa import DWAParams, DWAPlanner
from ..dwa.reconfigure import DWA_PLANNER
from ..planner import NAVFN_FIXED, GlobalPlanner, GlobalPlannerParams
from ..pluginlib import Plugin, Registry
from ..trajectory_planner import ALIASES as TPR_ALIASES
from ..trajectory_planner import (
    TrajectoryPlanner,
    TrajectoryPlannerParams,
    trajectory_planner_params,
)
from ..trajectory_planner.reconfigure import BASE_LOCAL_PLANNER

ROS_SIDE = "omni_navigation.move_base."


def _navfn_params(ns: dict) -> GlobalPlannerParams:
    """GlobalPlannerParams with navfn's fixed costs (whatever the namespace says)."""
    return from_mapping(GlobalPlannerParams, {**ns, **NAVFN_FIXED}).validate()


GLOBAL_PLANNERS = Registry("global planner", (
    Plugin(("navfn/NavfnROS",), "navfn", GlobalPlannerParams, GlobalPlanner, read=_navfn_params,
           binding=ROS_SIDE + "global_planner_ros:NavfnROS"),
    Plugin(("global_planner/GlobalPlanner",), "global_planner", GlobalPlannerParams,
           GlobalPlanner, binding=ROS_SIDE + "global_planner_ros:GlobalPlannerROS"),
))

LOCAL_PLANNERS = Registry("local planner", (
    Plugin(("base_local_planner/TrajectoryPlannerROS",), "trajectory", TrajectoryPlannerParams,
           TrajectoryPlanner, read=trajectory_planner_params, aliases=TPR_ALIASES,
           extra=("point_grid",), binding=ROS_SIDE + "local_planner_ros:LocalPlannerROS",
           reconfigure=BASE_LOCAL_PLANNER),
    Plugin(("dwa_local_planner/DWAPlannerROS",), "dwa", DWAParams, DWAPlanner,
           aliases=DWA_ALIASES, binding=ROS_SIDE + "local_planner_ros:DWAPlannerROS",
           reconfigure=DWA_PLANNER),
))

# --- the planners' part of move_base's ROS API (omni_common.api), their ROS sides' names ---
GP = "{" + ",".join(p.class_name for p in GLOBAL_PLANNERS.plugins) + "}"
LP = "{" + ",".join(p.class_name for p in LOCAL_PLANNERS.plugins) + "}"
PLANNER_PARAMS = (
    ParamSet(GlobalPlannerParams, GP + "/", doc="the planner base_global_planner names; "
             "NavfnROS keeps navfn's neutral_cost 50, cost_factor 0.8, lethal_cost 253"),
    ParamSet(TrajectoryPlannerParams, "TrajectoryPlannerROS/",
             doc="base_local_planner/TrajectoryPlannerROS (BaseLocalPlanner.cfg)"),
    ParamSet(DWAParams, "DWAPlannerROS/", doc="dwa_local_planner/DWAPlannerROS (DWAPlanner.cfg)"))
PLANNER_PUBLISHES = (
    Topic(f"~{GP}/plan", "nav_msgs/Path", "the global plan (latched)",
          computed="base_global_planner"),
    Topic(f"~{GP}/potential", "sensor_msgs/PointCloud2 (NavfnROS), nav_msgs/OccupancyGrid",
          "with visualize_potential or publish_potential", computed="base_global_planner"),
    Topic(f"~{LP}/local_plan", "nav_msgs/Path", "the chosen trajectory",
          computed="base_local_planner"),
    Topic(f"~{LP}/global_plan", "nav_msgs/Path", "the global plan in the local planner's frame",
          computed="base_local_planner"),
    Topic(f"~{LP}/cost_cloud", "sensor_msgs/PointCloud2", "with publish_cost_grid_pc",
          computed="base_local_planner"),
    Topic("~DWAPlannerROS/trajectory_cloud", "sensor_msgs/PointCloud2",
          "the roll-outs, with publish_traj_pc", computed="base_local_planner"),
    Topic("~DWAPlannerROS/moving_obstacles", "visualization_msgs/MarkerArray",
          "the moving bodies the MovingObstacle critic tracks (ours), with that critic",
          computed="base_local_planner"))
PLANNER_SERVICES = (Topic(f"~{GP}/make_plan", "nav_msgs/GetPlan", "from req.start to req.goal, "
                          "with the planner's default_tolerance", computed="base_global_planner"),)
PLANNER_PLUGINS = (ROS_SIDE + "global_planner_ros", ROS_SIDE + "local_planner_ros")
