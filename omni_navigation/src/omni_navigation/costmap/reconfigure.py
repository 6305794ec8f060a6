"""costmap_2d's dynamic_reconfigure definitions: ROS's costmap_2d/cfg/Costmap2D.cfg (the costmap, at
``/move_base/<costmap>``) and the layers' GenericPlugin.cfg (static layer), ObstaclePlugin.cfg
(obstacle and voxel layers) and InflationPlugin.cfg, at ``/move_base/<costmap>/<layer name>``."""
from __future__ import annotations

from omni_common.reconfigure import ReconfigureSpec, entries

from .inflation_layer import InflationLayerParams
from .obstacle_layer import ObstacleLayerParams
from .params import CostmapParams
from .static_layer import StaticLayerParams

COSTMAP = ReconfigureSpec("costmap_2d", "Costmap2D", CostmapParams, entries(
    ("transform_tolerance", 0, 10), ("update_frequency", 0, 100), ("publish_frequency", 0, 100),
    ("width", 0, None), ("height", 0, None), ("resolution", 0, 50), "origin_x", "origin_y",
    "footprint", ("robot_radius", 0, 10), "footprint_padding"), node="costmap_2d")

STATIC_LAYER = ReconfigureSpec("costmap_2d", "GenericPlugin", StaticLayerParams,
                               entries("enabled"), node="costmap_2d")

OBSTACLE_LAYER = ReconfigureSpec("costmap_2d", "ObstaclePlugin", ObstacleLayerParams, entries(
    "enabled", "footprint_clearing_enabled", ("max_obstacle_height", 0, 50),
    "combination_method"), node="costmap_2d")

INFLATION_LAYER = ReconfigureSpec("costmap_2d", "InflationPlugin", InflationLayerParams, entries(
    "enabled", ("cost_scaling_factor", 0, 100), ("inflation_radius", 0, 50), "inflate_unknown"),
    node="costmap_2d")
