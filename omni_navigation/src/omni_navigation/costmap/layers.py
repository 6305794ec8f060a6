"""The registry of costmap layers: what each pluginlib type of a costmap's ``plugins`` loads.

- ``costmap_2d::StaticLayer``: StaticLayer, ROS side StaticLayerROS, GenericPlugin.cfg;
- ``costmap_2d::ObstacleLayer``: ObstacleLayer, ObstacleLayerROS, ObstaclePlugin.cfg;
- ``costmap_2d::VoxelLayer``: the same 2-D ObstacleLayer (warned), with its voxel parameters
  accepted and unused;
- ``costmap_2d::InflationLayer``: InflationLayer (no topics), InflationPlugin.cfg.

An entry (:class:`LayerPlugin`) adds to a plugin what the costmap does for a type of layer:
``handed_down``, the costmap-level parameters copied into each layer of the type (costmap_2d's
copyParentParameters); ``costmap_defaults``, the costmap-level parameters that are the layer's
defaults; ``namespaces``, the schemas of its sub-namespaces (an obstacle layer's sources).
``factory(params)`` builds the core layer; ``read(ns, above)`` its parameters from its
namespace and the namespaces above it (the costmap's, move_base's, ...); the ROS side
(``costmap.layer_ros.LayerROS``) subscribes what the layer reads. A new layer: its module
(class and parameters; a ``*_ros`` module if it reads topics) and one entry in ``LAYERS``.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from omni_common.params import from_mapping

from ..pluginlib import Plugin, Registry
from .inflation_layer import InflationLayer, InflationLayerParams
from .obstacle_layer import ObstacleLayer, ObstacleLayerParams, obstacle_params, source_schemas
from .reconfigure import INFLATION_LAYER, OBSTACLE_LAYER, STATIC_LAYER
from .static_layer import StaticLayer, StaticLayerParams

STATIC, OBSTACLE, VOXEL, INFLATION = ("costmap_2d::StaticLayer", "costmap_2d::ObstacleLayer",
                                      "costmap_2d::VoxelLayer", "costmap_2d::InflationLayer")
# a VoxelLayer's own parameters (VoxelPlugin.cfg, publish_voxel_map): accepted, not used here
VOXEL_ONLY = ("origin_z", "z_resolution", "z_voxels", "mark_threshold", "unknown_threshold",
              "publish_voxel_map")
ROS_SIDE = "omni_navigation.costmap."


@dataclass(frozen=True)
class LayerPlugin(Plugin):
    handed_down: tuple[str, ...] = ()
    costmap_defaults: tuple[str, ...] = ()
    namespaces: Callable[[dict], dict] | None = None

    def schema(self, ns: dict | None = None) -> dict:
        """The names the layer reads in its namespace ``ns`` (its sources' namespaces too)."""
        out = super().schema()
        if self.namespaces is not None:
            out.update(self.namespaces(ns or {}))
        return out


def _read(params_class):
    """The plain reading of a layer's parameters (validated by the layer)."""
    return lambda ns, above=(): from_mapping(params_class, ns)


def _obstacle(name: str, **kwargs) -> LayerPlugin:
    return LayerPlugin(
        (name,), "obstacle", ObstacleLayerParams, ObstacleLayer,
        read=lambda ns, above=(): obstacle_params(ns, above),
        binding=ROS_SIDE + "obstacle_layer_ros:ObstacleLayerROS", reconfigure=OBSTACLE_LAYER,
        costmap_defaults=("track_unknown_space",), namespaces=source_schemas, **kwargs)


OBSTACLE_HANDED_DOWN = ("max_obstacle_height", "raytrace_range", "obstacle_range",
                        "track_unknown_space")

LAYERS = Registry("costmap layer", (
    LayerPlugin((STATIC,), "static", StaticLayerParams, StaticLayer,
                read=_read(StaticLayerParams),
                binding=ROS_SIDE + "static_layer_ros:StaticLayerROS",
                reconfigure=STATIC_LAYER,
                handed_down=("map_topic", "unknown_cost_value", "lethal_cost_threshold",
                             "track_unknown_space")),
    _obstacle(OBSTACLE, handed_down=OBSTACLE_HANDED_DOWN),
    _obstacle(VOXEL, extra=VOXEL_ONLY, handed_down=VOXEL_ONLY,
              warning=f"{VOXEL} runs as a 2-D {OBSTACLE} (no voxel grid: "
                      f"{', '.join(VOXEL_ONLY)} are not used)"),
    LayerPlugin((INFLATION,), "inflation", InflationLayerParams, InflationLayer,
                read=_read(InflationLayerParams), reconfigure=INFLATION_LAYER,
                handed_down=("cost_scaling_factor", "inflation_radius")),
))
