"""move_base's own parameters and its recovery behaviours': names and defaults of ROS 1, units.

``recovery_specs`` reads ``recovery_behaviors`` (a list of ``{name, type}``; ROS's default list
when absent) and each behaviour's namespace: ``~<name>/`` for clear_costmap_recovery
(reset_distance, layer_names, affected_maps, invert_area_to_clear, force_updating) and for
rotate_recovery (sim_granularity, frequency), whose speed limits rotate_recovery reads, as in
ROS, from ``~TrajectoryPlannerROS/`` (max_vel_theta, min_in_place_vel_theta, acc_lim_theta,
yaw_goal_tolerance) whichever local planner runs. With the default list, as in ROS, move_base
sets ``conservative_reset/reset_distance`` to conservative_reset_dist and
``aggressive_reset/reset_distance`` to 4 x the circumscribed radius.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from omni_common.params import Params, from_mapping, param

from .. import plugins

CLEAR = "clear_costmap_recovery/ClearCostmapRecovery"
ROTATE = "rotate_recovery/RotateRecovery"


def _plugin_rule(value: str, category: str):
    try:
        plugins.resolve(category, value)
        return True
    except ValueError:
        return False


@dataclass(frozen=True)
class MoveBaseParams(Params):
    base_global_planner: str = "navfn/NavfnROS"
    base_local_planner: str = "base_local_planner/TrajectoryPlannerROS"
    # control loop and cmd_vel rate
    controller_frequency: float = param(20.0, gt=0.0, unit="Hz")
    # replanning while controlling; 0 = only on demand
    planner_frequency: float = param(0.0, ge=0.0, unit="Hz")
    planner_patience: float = param(5.0, ge=0.0, unit="s")  # without a plan before recovery
    controller_patience: float = param(15.0, ge=0.0, unit="s")  # without a command before it
    max_planning_retries: int = param(-1, ge=-1)  # -1 = only planner_patience limits retries
    conservative_reset_dist: float = param(3.0, ge=0.0, unit="m")  # clearing keeps this square
    recovery_behavior_enabled: bool = True
    clearing_rotation_allowed: bool = True  # (the default recovery list only)
    shutdown_costmaps: bool = False  # costmaps stopped while there is no goal
    oscillation_timeout: float = param(0.0, ge=0.0, unit="s")  # 0 = no oscillation check
    # moving this far resets the oscillation timer
    oscillation_distance: float = param(0.5, ge=0.0, unit="m")
    make_plan_clear_costmap: bool = True  # make_plan frees the robot's square first
    make_plan_add_unreachable_goal: bool = True  # a plan to a nearby cell ends at the goal
    restore_defaults: bool = False

    def rules(self):
        for name, category in (("base_global_planner", plugins.GLOBAL_PLANNER),
                               ("base_local_planner", plugins.LOCAL_PLANNER)):
            yield (_plugin_rule(getattr(self, name), category), name,
                   f"a {category} plugin: {', '.join(plugins.PLUGINS[category])}")

    @property
    def planner_name(self) -> str:
        """The global planner's namespace under move_base (NavfnROS or GlobalPlanner)."""
        return plugins.class_name(plugins.resolve(plugins.GLOBAL_PLANNER,
                                                  self.base_global_planner))

    @property
    def local_planner_name(self) -> str:
        """The local planner's namespace (TrajectoryPlannerROS or DWAPlannerROS)."""
        return plugins.class_name(plugins.resolve(plugins.LOCAL_PLANNER,
                                                  self.base_local_planner))


@dataclass(frozen=True)
class ClearCostmapRecoveryParams(Params):
    """clear_costmap_recovery's parameters (``~<name>/``)."""

    reset_distance: float = param(3.0, ge=0.0, unit="m")  # the square kept around the robot
    layer_names: tuple = ("obstacles",)  # layers cleared (matched to the layers' names)
    affected_maps: str = param("both", choices=("local", "global", "both"))
    invert_area_to_clear: bool = False  # clear inside the square instead of outside
    force_updating: bool = False  # update the costmaps at once after clearing


@dataclass(frozen=True)
class RotateRecoveryParams(Params):
    """rotate_recovery's parameters (``~<name>/`` and ``~TrajectoryPlannerROS/`` in ROS)."""

    max_rotational_vel: float = param(1.0, gt=0.0, unit="rad/s")
    min_rotational_vel: float = param(0.4, gt=0.0, unit="rad/s")
    acc_lim_th: float = param(3.2, gt=0.0, unit="rad/s^2")
    # the turn is complete this close to a full circle
    tolerance: float = param(0.10, ge=0.0, unit="rad")
    sim_granularity: float = param(0.017, gt=0.0, unit="rad")  # between collision checks ahead
    frequency: float = param(20.0, gt=0.0, unit="Hz")  # commands while turning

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


def rotate_recovery_params(own: dict, planner: dict) -> RotateRecoveryParams:
    """rotate_recovery's parameters from its namespace and ``~TrajectoryPlannerROS/``."""
    values = {}
    for key, field in ROTATE_FROM_PLANNER.items():  # the new name wins over the legacy one
        if key in planner and field not in values:
            values[field] = planner[key]
    values.update({k: own[k] for k in ("sim_granularity", "frequency") if k in own})
    return from_mapping(RotateRecoveryParams, values).validate()


def clear_costmap_params(own: dict, **overrides) -> ClearCostmapRecoveryParams:
    values = dict(own)
    if "layer_names" in values:
        names = values["layer_names"]
        if isinstance(names, str) or not all(isinstance(n, str) for n in names):
            raise ValueError(f"layer_names must be a list of layer names, got {names!r}")
        values["layer_names"] = tuple(names)
    return from_mapping(ClearCostmapRecoveryParams, values, **overrides).validate()


@dataclass(frozen=True)
class RecoverySpec:
    """One entry of the recovery list: its name, lookup name and parameters."""

    name: str
    type: str
    params: ClearCostmapRecoveryParams | RotateRecoveryParams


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


def recovery_specs(private: dict, mb: MoveBaseParams, circumscribed_radius: float,
                   warn: Callable[[str], None] | None = None) -> tuple[RecoverySpec, ...]:
    """The recovery behaviours of a move_base namespace ``private`` (a nested dict), in order."""
    custom = "recovery_behaviors" in private
    entries = recovery_list(private["recovery_behaviors"]) if custom else \
        default_recovery_list(mb)
    planner_ns = private.get("TrajectoryPlannerROS", {})
    defaults = {"conservative_reset": mb.conservative_reset_dist,
                "aggressive_reset": 4.0 * circumscribed_radius}
    out = []
    for entry in entries:
        name, lookup = entry["name"], plugins.resolve(plugins.RECOVERY, entry["type"], warn)
        own = private.get(name, {})
        try:
            if lookup == CLEAR:
                forced = {} if custom else {"reset_distance": defaults.get(name, 3.0)}
                params = clear_costmap_params(own, **forced)
            else:
                params = rotate_recovery_params(own, planner_ns)
        except ValueError as err:
            raise ValueError(f"recovery behaviour {name}: {err}") from None
        out.append(RecoverySpec(name, lookup, params))
    return tuple(out)
