"""Plugin names as move_base and costmap_2d take them, resolved as ROS's pluginlib does.

The parameters that choose a part (``base_global_planner``, ``base_local_planner``, each entry of
``recovery_behaviors`` and of a costmap's ``plugins``) hold pluginlib lookup names. This module
maps each to the workspace's implementation (``kind``):

======================  =============================================  ===================
parameter               lookup name                                    implementation
======================  =============================================  ===================
base_global_planner     ``navfn/NavfnROS``                             ``navfn``
                        ``global_planner/GlobalPlanner``               ``global_planner``
base_local_planner      ``base_local_planner/TrajectoryPlannerROS``    ``trajectory``
                        ``dwa_local_planner/DWAPlannerROS``            ``dwa``
recovery_behaviors      ``clear_costmap_recovery/ClearCostmapRecovery`` ``clear_costmap``
                        ``rotate_recovery/RotateRecovery``             ``rotate``
costmap plugins         ``costmap_2d::StaticLayer``                    ``static``
                        ``costmap_2d::ObstacleLayer``                  ``obstacle``
                        ``costmap_2d::VoxelLayer``                     ``obstacle`` (2-D)
                        ``costmap_2d::InflationLayer``                 ``inflation``
======================  =============================================  ===================

A name without its package (``RotateRecovery``) resolves with a deprecation warning, as
move_base does for recovery behaviours; any other name is an error naming it and listing the
known ones. The class name (``NavfnROS``) is the parameter namespace of a planner under
move_base. Pure Python.
"""
from __future__ import annotations

from collections.abc import Callable

GLOBAL_PLANNER = "global planner"
LOCAL_PLANNER = "local planner"
RECOVERY = "recovery behaviour"
LAYER = "costmap layer"

PLUGINS: dict[str, dict[str, str]] = {
    GLOBAL_PLANNER: {"navfn/NavfnROS": "navfn", "global_planner/GlobalPlanner": "global_planner"},
    LOCAL_PLANNER: {"base_local_planner/TrajectoryPlannerROS": "trajectory",
                    "dwa_local_planner/DWAPlannerROS": "dwa"},
    RECOVERY: {"clear_costmap_recovery/ClearCostmapRecovery": "clear_costmap",
               "rotate_recovery/RotateRecovery": "rotate"},
    LAYER: {"costmap_2d::StaticLayer": "static", "costmap_2d::ObstacleLayer": "obstacle",
            "costmap_2d::VoxelLayer": "obstacle", "costmap_2d::InflationLayer": "inflation"},
}


def class_name(lookup_name: str) -> str:
    """``navfn/NavfnROS`` -> ``NavfnROS``; ``costmap_2d::StaticLayer`` -> ``StaticLayer``."""
    return lookup_name.replace("::", "/").rsplit("/", 1)[-1]


def resolve(category: str, name: str, warn: Callable[[str], None] | None = None) -> str:
    """The full lookup name of plugin ``name`` of ``category`` (one of the keys of PLUGINS).

    Raises ValueError naming ``name`` and the known names; calls ``warn`` with a deprecation
    message when ``name`` lacks its package.
    """
    known = PLUGINS[category]
    if name in known:
        return name
    matches = [full for full in known if class_name(full) == name]
    if len(matches) == 1:
        if warn is not None:
            warn(f"{category} plugin {name!r}: a name without its package is deprecated, "
                 f"use {matches[0]!r}")
        return matches[0]
    raise ValueError(f"unknown {category} plugin {name!r} (known: {', '.join(known)})")


def kind(category: str, name: str, warn: Callable[[str], None] | None = None) -> str:
    """The workspace's implementation of plugin ``name`` (see the table above)."""
    return PLUGINS[category][resolve(category, name, warn)]
