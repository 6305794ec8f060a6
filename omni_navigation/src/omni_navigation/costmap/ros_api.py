"""A costmap's part of its node's ROS API (``omni_common.api``): parameters, topics and tf of a
``Costmap2DROS`` and of the layers it loads by name, for the node's ``API`` to include.

``costmap_api(ns)`` gives them for the costmap namespace ``ns`` under the node's ``~`` (e.g.
``{global,local}_costmap`` for move_base's two); ``PLUGINS`` are the layers' ROS sides, which
the costmap loads by name from ``layers.LAYERS`` (their ROS calls are checked with the node's).
Pure Python.
"""
from __future__ import annotations

from typing import NamedTuple

from omni_common.api import ParamSet, Tf, Topic

from .inflation_layer import InflationLayerParams
from .obstacle_layer import ObservationSource, ObstacleLayerParams
from .params import CostmapParams
from .static_layer import StaticLayerParams

PLUGINS = ('omni_navigation.costmap.static_layer_ros',
           'omni_navigation.costmap.obstacle_layer_ros')


class CostmapApi(NamedTuple):
    params: tuple
    subscribes: tuple
    publishes: tuple
    tf_needs: tuple


def costmap_api(ns: str) -> CostmapApi:
    """The parameters, topics and tf of the costmap(s) at ``~<ns>/``."""
    params = (
        ParamSet(CostmapParams, f'{ns}/', doc="the costmap's own (Costmap2DROS; Costmap2D.cfg "
                 'at ~<costmap>); the plugin style, or the pre-Hydro one'),
        ParamSet(StaticLayerParams, f'{ns}/<static layer>/',
                 doc='a costmap_2d::StaticLayer of the plugins (GenericPlugin.cfg)'),
        ParamSet(ObstacleLayerParams, f'{ns}/<obstacle layer>/',
                 doc='a costmap_2d::ObstacleLayer or VoxelLayer (2-D here; ObstaclePlugin.cfg)'),
        ParamSet(ObservationSource, f'{ns}/<obstacle layer>/<source>/',
                 doc='each of observation_sources; obstacle_range and raytrace_range searched '
                     'upwards to the root, as searchParam'),
        ParamSet(InflationLayerParams, f'{ns}/<inflation layer>/',
                 doc='a costmap_2d::InflationLayer (InflationPlugin.cfg)'))
    subscribes = (
        Topic('<map_topic>', 'nav_msgs/OccupancyGrid', 'the map of a static layer',
              computed="the layer's map_topic"),
        Topic('<map_topic>_updates', 'map_msgs/OccupancyGridUpdate', 'with subscribe_to_updates',
              computed="the layer's map_topic"),
        Topic('<source topic>', 'sensor_msgs/LaserScan, PointCloud or PointCloud2',
              "an obstacle layer's observation source", computed="the source's topic"))
    publishes = (
        Topic(f'~{ns}/costmap', 'nav_msgs/OccupancyGrid', 'the whole grid: at publish_frequency '
              'when its size or origin changed, with always_send_full_costmap, to a new '
              'subscriber', computed='the costmap'),
        Topic(f'~{ns}/costmap_updates', 'map_msgs/OccupancyGridUpdate',
              'otherwise the cells changed since the last publication', computed='the costmap'),
        Topic(f'~{ns}/footprint', 'geometry_msgs/PolygonStamped', "the robot's footprint",
              computed='the costmap'))
    tf_needs = (Tf('<costmap>/global_frame', '<costmap>/robot_base_frame', 'the robot pose'),
                Tf('<costmap>/global_frame', 'the sensor frames', 'the observations'))
    return CostmapApi(params, subscribes, publishes, tf_needs)
