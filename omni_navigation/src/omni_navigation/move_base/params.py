"""move_base's own parameters and its recovery behaviours': names and defaults of ROS 1, units.

``recovery.recovery_specs`` reads ``recovery_behaviors`` (a list of ``{name, type}``; ROS's
default list when absent) and each behaviour's namespace: ``~<name>/`` for clear_costmap_recovery
(reset_distance, layer_names, affected_maps, invert_area_to_clear, force_updating) and for
rotate_recovery (sim_granularity, frequency), whose speed limits rotate_recovery reads, as in
ROS, from ``~TrajectoryPlannerROS/`` (max_vel_theta, min_in_place_vel_theta, acc_lim_theta,
yaw_goal_tolerance) whichever local planner runs. With the default list, as in ROS, move_base
sets ``conservative_reset/reset_distance`` to conservative_reset_dist and
``aggressive_reset/reset_distance`` to 4 x the circumscribed radius.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from omni_common.params import Params, from_mapping, param

from .planners import GLOBAL_PLANNERS, LOCAL_PLANNERS

CLEAR = "clear_costmap_recovery/ClearCostmapRecovery"
ROTATE = "rotate_recovery/RotateRecovery"


@dataclass(frozen=True)
class MoveBaseParams(Params):
    base_global_planner: str = param("navfn/NavfnROS",
                                     doc='the global planner (pluginlib name)')
    base_local_planner: str = param("base_local_planner/TrajectoryPlannerROS",
                                    doc='the local planner (pluginlib name)')
    controller_frequency: float = param(20.0, gt=0.0, unit="Hz",
                                        doc='rate of the control loop and of cmd_vel')
    planner_frequency: float = param(0.0, ge=0.0, unit="Hz",
                                     doc='replanning while controlling (0: only on demand)')
    planner_patience: float = param(5.0, ge=0.0, unit="s",
                                    doc='time without a plan before the recoveries')
    controller_patience: float = param(15.0, ge=0.0, unit="s",
                                       doc='time without a command before the recoveries')
    max_planning_retries: int = param(-1, ge=-1,
            doc='planning attempts before the recoveries (-1: only planner_patience limits)')
    conservative_reset_dist: float = param(3.0, ge=0.0, unit="m",
            doc="the default list's conservative_reset keeps this square around the robot")
    recovery_behavior_enabled: bool = param(True, doc='run the recovery behaviours')
    clearing_rotation_allowed: bool = param(True,
            doc='the default recovery list includes the rotations')
    shutdown_costmaps: bool = param(False, doc='costmaps stopped while there is no goal')
    oscillation_timeout: float = param(0.0, ge=0.0, unit="s",
            doc='time without moving oscillation_distance before the recoveries (0: no check)')
    oscillation_distance: float = param(0.5, ge=0.0, unit="m",
                                        doc='moving this far resets the oscillation timer')
    make_plan_clear_costmap: bool = param(True, doc="make_plan frees the robot's square first")
    make_plan_add_unreachable_goal: bool = param(True,
            doc='a make_plan plan to the cell nearest the goal ends at the goal itself')
    restore_defaults: bool = param(False, doc='dynamic_reconfigure: back to the start-up values')

    def rules(self):
        for name, registry in (("base_global_planner", GLOBAL_PLANNERS),
                               ("base_local_planner", LOCAL_PLANNERS)):
            yield (registry.accepts(getattr(self, name)), name,
                   f"a {registry.category} plugin: {', '.join(registry)}")

    @property
    def planner_name(self) -> str:
        """The global planner's namespace under move_base (NavfnROS or GlobalPlanner)."""
        return GLOBAL_PLANNERS.plugin(self.base_global_planner).class_name

    @property
    def local_planner_name(self) -> str:
        """The local planner's namespace (TrajectoryPlannerROS or DWAPlannerROS)."""
        return LOCAL_PLANNERS.plugin(self.base_local_planner).class_name


@dataclass(frozen=True)
class ClearCostmapRecoveryParams(Params):
    """clear_costmap_recovery's parameters (``~<name>/``)."""

    reset_distance: float = param(3.0, ge=0.0, unit="m",
                                  doc='side of the square kept around the robot')
    layer_names: tuple = param(("obstacles",),
                               doc="layers cleared (matched to the layers' names)")
    affected_maps: str = param("both", choices=("local", "global", "both"),
                               doc='the costmaps cleared')
    invert_area_to_clear: bool = param(False, doc='clear inside the square instead of outside')
    force_updating: bool = param(False, doc='update the costmaps at once after clearing')


@dataclass(frozen=True)
class RotateRecoveryParams(Params):
    """rotate_recovery's parameters (``~<name>/`` and ``~TrajectoryPlannerROS/`` in ROS)."""

    max_rotational_vel: float = param(1.0, gt=0.0, unit="rad/s",
                                      doc='fastest turn (TrajectoryPlannerROS/max_vel_theta)')
    min_rotational_vel: float = param(0.4, gt=0.0, unit="rad/s",
            doc='slowest turn (TrajectoryPlannerROS/min_in_place_vel_theta)')
    acc_lim_th: float = param(3.2, gt=0.0, unit="rad/s^2",
                              doc='angular acceleration (TrajectoryPlannerROS/acc_lim_theta)')
    tolerance: float = param(0.10, ge=0.0, unit="rad",
            doc='the turn is complete this close to a full circle (yaw_goal_tolerance)')
    sim_granularity: float = param(0.017, gt=0.0, unit="rad",
                                   doc='between collision checks ahead')
    frequency: float = param(20.0, gt=0.0, unit="Hz", doc='rate of commands while turning')

    def rules(self):
        yield (self.min_rotational_vel <= self.max_rotational_vel, "min_rotational_vel",
               f"<= max_rotational_vel ({self.max_rotational_vel}) [rad/s]")


# rotate_recovery's names in ~TrajectoryPlannerROS/, new (legacy) -> its field
ROTATE_FROM_PLANNER = {"max_vel_theta": "max_rotational_vel",
                       "max_rotational_vel": "max_rotational_vel",
                       "min_in_place_vel_theta": "min_rotational_vel",
                       "min_in_place_rotational_vel": "min_rotational_vel",
                       "acc_lim_theta": "acc_lim_th", "acc_lim_th": "acc_lim_th",
                       "yaw_goal_tolerance": "tolerance"}


# rotate_recovery's names in its own namespace: the fields not read from the planner's
ROTATE_OWN = tuple(f.name for f in dataclasses.fields(RotateRecoveryParams)
                   if f.name not in ROTATE_FROM_PLANNER.values())


def rotate_recovery_params(own: dict, planner: dict) -> RotateRecoveryParams:
    """rotate_recovery's parameters from its namespace and ``~TrajectoryPlannerROS/``."""
    values = {}
    for key, field in ROTATE_FROM_PLANNER.items():  # the new name wins over the legacy one
        if key in planner and field not in values:
            values[field] = planner[key]
    values.update({k: own[k] for k in ROTATE_OWN if k in own})
    return from_mapping(RotateRecoveryParams, values).validate()


def clear_costmap_params(own: dict, **overrides) -> ClearCostmapRecoveryParams:
    values = dict(own)
    if "layer_names" in values:
        names = values["layer_names"]
        if isinstance(names, str) or not all(isinstance(n, str) for n in names):
            raise ValueError(f"layer_names must be a list of layer names, got {names!r}")
        values["layer_names"] = tuple(names)
    return from_mapping(ClearCostmapRecoveryParams, values, **overrides).validate()


def default_recovery_list(mb: MoveBaseParams) -> list[dict]:
    """move_base's list when ``recovery_behaviors`` is absent (the rotations only with
    clearing_rotation_allowed)."""
    out = [{"name": "conservative_reset", "type": CLEAR}]
    if mb.clearing_rotation_allowed:
        out.append({"name": "rotate_recovery", "type": ROTATE})
    out.append({"name": "aggressive_reset", "type": CLEAR})
    if mb.clearing_rotation_allowed:
        out.append({"name": "rotate_recovery", "type": ROTATE})
    return out


def recovery_list(value) -> list[dict]:
    """Check a ``recovery_behaviors`` value: a list of maps with a name and a type, the names
    unique. Raises ValueError saying what is wrong."""
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"recovery_behaviors must be a list of {{name, type}}, got {value!r}")
    names = set()
    for entry in value:
        if not isinstance(entry, dict) or not isinstance(entry.get("name"), str) or \
                not isinstance(entry.get("type"), str):
            raise ValueError(f"recovery_behaviors: each entry needs a name and a type "
                             f"(strings), got {entry!r}")
        if entry["name"] in names:
            raise ValueError(f"recovery_behaviors: the name {entry['name']!r} is used twice")
        names.add(entry["name"])
    return list(value)
