"""move_base's whole configuration from its private namespace (a nested dict), pure Python.

``read_config`` reads move_base's own parameters, the planners its ``base_global_planner`` and
``base_local_planner`` name (from their registries, ``planners``; each from ``~<class name>/``),
and the recovery behaviours (``recovery``); ``reconfigured`` is the configuration after
dynamic_reconfigure changed move_base's parameters (a planner whose plugin changed is read
again). ``known_parameters`` is the schema of every name move_base reads, for the warning about
the others.
"""
from __future__ import annotations

import dataclasses

from omni_common.params import from_mapping, names_of

from ..costmap.config import costmap_params, layer_specs
from ..costmap.config import known_parameters as costmap_parameters
from ..costmap.footprint import circumscribed_radius
from ..costmap.obstacle_layer import SEARCHED as COSTMAP_SEARCHED
from ..dwa import DWAParams
from ..planner import GlobalPlannerParams
from .params import MoveBaseParams
from .planners import GLOBAL_PLANNERS, LOCAL_PLANNERS
from .recovery import RECOVERIES, RecoverySpec, recovery_specs

COSTMAPS = ("global_costmap", "local_costmap")


@dataclasses.dataclass(frozen=True)
class NodeConfig:
    move_base: MoveBaseParams
    local_kind: str  # "trajectory" (TrajectoryPlannerROS) or "dwa" (DWAPlannerROS)
    local: object  # TrajectoryPlannerParams or DWAParams
    planner_kind: str  # "navfn" or "global_planner"
    planner: GlobalPlannerParams
    recoveries: tuple[RecoverySpec, ...]

    @property
    def dwa(self) -> DWAParams | None:
        return self.local if self.local_kind == "dwa" else None

    @property
    def global_plugin(self):
        return GLOBAL_PLANNERS.plugin(self.move_base.base_global_planner)

    @property
    def local_plugin(self):
        return LOCAL_PLANNERS.plugin(self.move_base.base_local_planner)


def global_planner_config(mb: MoveBaseParams, private: dict, warn=None):
    """(kind, parameters) of the global planner ``mb`` names, from its namespace."""
    plugin = GLOBAL_PLANNERS.plugin(mb.base_global_planner, warn)
    return plugin.kind, plugin.read_params(dict(private.get(plugin.class_name, {})))


def local_planner_config(mb: MoveBaseParams, private: dict, warn=None):
    """(kind, parameters) of the local planner ``mb`` names, from its namespace; its
    controller_frequency defaults to move_base's."""
    plugin = LOCAL_PLANNERS.plugin(mb.base_local_planner, warn)
    values = dict(private.get(plugin.class_name, {}))
    values.setdefault("controller_frequency", mb.controller_frequency)
    return plugin.kind, plugin.read_params(values)


def recovery_config(mb: MoveBaseParams, private: dict, warn=None) -> tuple[RecoverySpec, ...]:
    footprint = costmap_params(private.get("local_costmap", {})).footprint_polygon()
    return recovery_specs(private, mb, circumscribed_radius(footprint), warn)


def read_config(private: dict, warn=None) -> NodeConfig:
    """Every parameter of the node from its private namespace (a nested dict); raises
    ValueError naming a bad parameter or an unknown plugin."""
    mb = from_mapping(MoveBaseParams, private).validate()
    local_kind, local = local_planner_config(mb, private, warn)
    planner_kind, planner = global_planner_config(mb, private, warn)
    return NodeConfig(mb, local_kind, local, planner_kind, planner,
                      recovery_config(mb, private, warn))


def reconfigured(cfg: NodeConfig, mb: MoveBaseParams, private: dict) -> NodeConfig:
    """The configuration with move_base's new parameters ``mb``: a planner whose plugin changed
    read from ``private`` (the others kept), the recoveries read again; ValueError naming a bad
    parameter."""
    old = cfg.move_base
    if mb.base_global_planner != old.base_global_planner:
        kind, planner = global_planner_config(mb, private)
        cfg = dataclasses.replace(cfg, planner_kind=kind, planner=planner)
    if mb.base_local_planner != old.base_local_planner:
        kind, local = local_planner_config(mb, private)
        cfg = dataclasses.replace(cfg, local_kind=kind, local=local)
    return dataclasses.replace(cfg, move_base=mb, recoveries=recovery_config(mb, private))


def _recovery_schemas(private: dict) -> dict:
    try:
        mb = from_mapping(MoveBaseParams, private)
        specs = recovery_config(mb, private)
    except ValueError:
        specs = ()
    return {spec.name: RECOVERIES[spec.type].schema() for spec in specs}


def _costmap_schemas(private: dict) -> dict:
    costmaps = {name: private.get(name, {}) for name in COSTMAPS}
    costmaps = {name: ns if isinstance(ns, dict) else {} for name, ns in costmaps.items()}
    schema = {}
    for name, ns in costmaps.items():  # a layer of the other costmap: a file loaded into both
        other = [s.name for n, d in costmaps.items() if n != name for s in layer_specs(d)]
        schema[name] = costmap_parameters(ns, sibling_layers=other)
    return schema


def known_parameters(private: dict) -> dict:
    """The names move_base reads in its namespace (a schema of ``unknown_parameters``): its
    own, every local and global planner's, each recovery behaviour's and the costmaps'."""
    schema = names_of(MoveBaseParams, extra=("recovery_behaviors",))
    for registry in (LOCAL_PLANNERS, GLOBAL_PLANNERS):
        schema.update({p.class_name: p.schema() for p in registry.plugins})
    schema.update(_recovery_schemas(private))
    schema.update(dict.fromkeys(COSTMAP_SEARCHED))  # the obstacle layers' sources search here
    schema.update(_costmap_schemas(private))
    return schema
