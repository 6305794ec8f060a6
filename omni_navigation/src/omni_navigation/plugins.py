"""Every extension point's registry, by the parameter that names its plugins (pure Python).

The parameters that choose a part (``base_global_planner``, ``base_local_planner``, each entry of
``recovery_behaviors`` and of a costmap's ``plugins``, DWAPlannerROS's ``critics``) hold lookup
names; each extension point's registry (``pluginlib.Registry``) lives beside what loads it:

- ``base_global_planner``: ``move_base.planners.GLOBAL_PLANNERS``: ``navfn/NavfnROS`` (kind
  navfn), ``global_planner/GlobalPlanner`` (global_planner);
- ``base_local_planner``: ``move_base.planners.LOCAL_PLANNERS``:
  ``base_local_planner/TrajectoryPlannerROS`` (trajectory), ``dwa_local_planner/DWAPlannerROS``
  (dwa);
- ``recovery_behaviors``: ``move_base.recovery.RECOVERIES``:
  ``clear_costmap_recovery/ClearCostmapRecovery`` (clear_costmap),
  ``rotate_recovery/RotateRecovery`` (rotate);
- a costmap's ``plugins``: ``costmap.layers.LAYERS``: ``costmap_2d::StaticLayer`` (static),
  ``costmap_2d::ObstacleLayer`` and ``costmap_2d::VoxelLayer`` (obstacle),
  ``costmap_2d::InflationLayer`` (inflation);
- DWAPlannerROS's ``critics``: ``local_planner.critics.CRITICS``: ``Oscillation``,
  ``ObstacleFootprint``, ``PathDist``, ``GoalDist``, ``PathAlign``, ``GoalAlign``, ``Twirling``,
  ``UnknownSpeed``.

The kind is the workspace's implementation (two names may share one). A name without its
package (``RotateRecovery``) resolves with a deprecation warning, as move_base does for recovery
behaviours; any other name is an error naming it and listing the known ones. The class name
(``NavfnROS``) is the parameter namespace of a planner under
move_base. Adding a plugin: see ``pluginlib``.
"""
from __future__ import annotations

from collections.abc import Callable

from .costmap.layers import LAYERS
from .local_planner.critics import CRITICS
from .move_base.planners import GLOBAL_PLANNERS, LOCAL_PLANNERS
from .move_base.recovery import RECOVERIES
from .pluginlib import Plugin, Registry, class_name

GLOBAL_PLANNER = GLOBAL_PLANNERS.category
LOCAL_PLANNER = LOCAL_PLANNERS.category
RECOVERY = RECOVERIES.category
LAYER = LAYERS.category
CRITIC = CRITICS.category

REGISTRIES: dict[str, Registry] = {r.category: r for r in (
    GLOBAL_PLANNERS, LOCAL_PLANNERS, RECOVERIES, LAYERS, CRITICS)}
# lookup name -> kind (the workspace's implementation), per category
PLUGINS: dict[str, dict[str, str]] = {
    category: {name: plugin.kind for name, plugin in registry.items()}
    for category, registry in REGISTRIES.items()}

__all__ = ["CRITIC", "GLOBAL_PLANNER", "LAYER", "LOCAL_PLANNER", "PLUGINS", "RECOVERY",
           "REGISTRIES", "Plugin", "Registry", "class_name", "kind", "plugin", "resolve"]


def resolve(category: str, name: str, warn: Callable[[str], None] | None = None) -> str:
    """The full lookup name of plugin ``name`` of ``category`` (``Registry.resolve``)."""
    return REGISTRIES[category].resolve(name, warn)


def plugin(category: str, name: str, warn: Callable[[str], None] | None = None) -> Plugin:
    """The registry entry of plugin ``name`` of ``category``."""
    return REGISTRIES[category].plugin(name, warn)


def kind(category: str, name: str, warn: Callable[[str], None] | None = None) -> str:
    """The workspace's implementation of plugin ``name`` (see the table above)."""
    return plugin(category, name, warn).kind
