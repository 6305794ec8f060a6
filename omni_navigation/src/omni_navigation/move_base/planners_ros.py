"""move_base's planners built from their registry entries: one function at start-up and on
reconfigure (``load_planners``).

Each planner is its entry's core (``factory(params)``) inside its entry's ROS side
(``binding``): ``global_planner_ros`` (NavfnROS, GlobalPlannerROS) and ``local_planner_ros``
(LocalPlannerROS for TrajectoryPlannerROS, DWAPlannerROS).
"""
from __future__ import annotations

from typing import NamedTuple

from .config import NodeConfig


class Planners(NamedTuple):
    global_planner: object  # a global_planner_ros binding
    local_planner: object  # a local_planner_ros binding


def _global_planner(cfg: NodeConfig, costmap, goal_pose):
    plugin = cfg.global_plugin
    return plugin.binding_class()(plugin.class_name, plugin.factory(cfg.planner), costmap,
                                  goal_pose)


def _local_planner(cfg: NodeConfig, costmap, global_costmap):
    plugin = cfg.local_plugin
    return plugin.binding_class()(plugin, plugin.factory(cfg.local), costmap,
                                  global_costmap.params.global_frame, global_costmap)


def load_planners(cfg: NodeConfig, global_costmap, local_costmap, goal_pose,
                  running: tuple[NodeConfig, Planners] | None = None) -> Planners:
    """The planners ``cfg`` names, on the costmaps; ``goal_pose``: the global planner's
    PoseStamped -> ((x, y, yaw), error). With ``running`` (the configuration and planners in
    use), a planner whose plugin is unchanged is kept and a replaced one shut down."""
    old_cfg, old = running if running is not None else (None, None)
    mb, old_mb = cfg.move_base, old_cfg.move_base if old_cfg is not None else None
    if old is not None and mb.base_global_planner == old_mb.base_global_planner:
        planner = old.global_planner
    else:
        if old is not None:
            old.global_planner.shutdown()
        planner = _global_planner(cfg, global_costmap, goal_pose)
    if old is not None and mb.base_local_planner == old_mb.base_local_planner:
        local = old.local_planner
    else:
        if old is not None:
            old.local_planner.close()
        local = _local_planner(cfg, local_costmap, global_costmap)
    return Planners(planner, local)
