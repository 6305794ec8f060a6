"""The navigation nodes' dynamic_reconfigure definitions (ROS's .cfg files), for the generator.

Each spec lists the parameters of one of ROS's ``.cfg`` files in its order, with the bounds that
file gives (where the node's own declared range is narrower, that one holds: see
``omni_common.reconfigure``), served where ROS serves it:
- ``AMCL``: amcl/cfg/AMCL.cfg at ``/amcl``;
- ``MOVE_BASE``: move_base/cfg/MoveBase.cfg at ``/move_base``;
- ``DWA_PLANNER``: dwa_local_planner/cfg/DWAPlanner.cfg (with base_local_planner's limits) at
  ``/move_base/DWAPlannerROS``;
- ``COSTMAP``: costmap_2d/cfg/Costmap2D.cfg at ``/move_base/{global,local}_costmap``;
- ``BASE_LOCAL_PLANNER``: base_local_planner/cfg/BaseLocalPlanner.cfg (TrajectoryPlannerROS) at
  ``/move_base/TrajectoryPlannerROS``;
- ``STATIC_LAYER``, ``OBSTACLE_LAYER``, ``INFLATION_LAYER``: costmap_2d's GenericPlugin.cfg,
  ObstaclePlugin.cfg (obstacle and voxel layers), InflationPlugin.cfg at
  ``/move_base/<costmap>/<layer name>``.
"""
from __future__ import annotations

from .amcl.reconfigure import AMCL
from .costmap.reconfigure import COSTMAP, INFLATION_LAYER, OBSTACLE_LAYER, STATIC_LAYER
from .dwa.reconfigure import DWA_PLANNER
from .move_base.reconfigure import MOVE_BASE
from .trajectory_planner.reconfigure import BASE_LOCAL_PLANNER

SPECS = (AMCL, MOVE_BASE, DWA_PLANNER, BASE_LOCAL_PLANNER, COSTMAP, STATIC_LAYER, OBSTACLE_LAYER,
         INFLATION_LAYER)
