"""move_base's recovery behaviours, their registry and the list move_base runs.

A behaviour is started once and then stepped every control cycle until it says it is done;
``step`` returns (twist (vx, vy, vth), done). ``RECOVERIES`` holds the plugins
``recovery_behaviors`` names (clear_costmap_recovery, rotate_recovery): each entry's
``read(own namespace, move_base's namespace, **overrides)`` gives its parameters and
``factory(name, params, services)`` the behaviour, acting through the :class:`RecoveryServices`
move_base lends every behaviour (as nav_core's RecoveryBehavior::initialize hands them the
costmaps; their ROS side is ``recovery_ros``). ``recovery_specs`` reads the list,
``make_recoveries`` builds it. A new behaviour: its module and one entry.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from omni_common.se2 import wrap_angle

from ..pluginlib import Plugin, Registry
from .params import (
    CLEAR,
    ROTATE,
    ROTATE_OWN,
    ClearCostmapRecoveryParams,
    MoveBaseParams,
    RotateRecoveryParams,
    clear_costmap_params,
    default_recovery_list,
    recovery_list,
    rotate_recovery_params,
)

ZERO = (0.0, 0.0, 0.0)


class Recovery:
    name = "recovery"
    rate = None  # [Hz] command rate while running (None: move_base's controller_frequency)

    def start(self, now: float, pose) -> None:
        """Begin at time ``now`` [s] from robot pose (x, y, yaw)."""

    def step(self, now: float, pose):
        return ZERO, True


class ClearCostmapRecovery(Recovery):
    """Forget the obstacles of the named layers outside (or, inverted, inside) the square of
    side reset_distance around the robot; ``clear(name, params)`` does it on the costmaps."""

    def __init__(self, name: str, params: ClearCostmapRecoveryParams,
                 clear: Callable[[str, ClearCostmapRecoveryParams], None]):
        self.name, self.params, self.clear = name, params.validate(), clear

    def start(self, now, pose):
        self.clear(self.name, self.params)


class RotateRecovery(Recovery):
    """Turn in place through a full circle; give up (done) when the rest of the turn would
    collide, as rotate_recovery does.

    ``collides(yaws)`` [rad] tells whether the footprint at the current position and any of
    those yaws touches an obstacle in the local costmap.
    """

    def __init__(self, name: str, params: RotateRecoveryParams,
                 collides: Callable[[np.ndarray], bool]):
        self.name, self.params, self.collides = name, params.validate(), collides
        self.rate = self.params.frequency
        self.turned = 0.0
        self.last_yaw = 0.0
        self.deadline = 0.0
        self.blocked = False

    def start(self, now, pose):
        self.turned, self.last_yaw, self.blocked = 0.0, float(pose[2]), False
        self.deadline = now + 2.0 * (2.0 * math.pi / self.params.min_rotational_vel)

    def step(self, now, pose):
        p = self.params
        self.turned += abs(wrap_angle(float(pose[2]) - self.last_yaw))
        self.last_yaw = float(pose[2])
        left = 2.0 * math.pi - self.turned
        if left < p.tolerance or now > self.deadline:
            return ZERO, True
        if self.collides(float(pose[2]) + np.arange(0.0, left, p.sim_granularity)):
            self.blocked = True
            return ZERO, True
        vel = min(p.max_rotational_vel, max(p.min_rotational_vel,
                                            math.sqrt(2.0 * p.acc_lim_th * left)))
        return (0.0, 0.0, vel), False


@dataclass(frozen=True)
class RecoveryServices:
    """What move_base lends its recovery behaviours: ``clear(name, params)`` clears the
    costmaps as clear_costmap_recovery ``name`` says; ``collides(yaws)`` [rad] tells whether
    the footprint at the robot's position and any of those yaws touches an obstacle."""

    clear: Callable[[str, ClearCostmapRecoveryParams], None]
    collides: Callable[[np.ndarray], bool]


def _read_clear(own: dict, private: dict, **overrides) -> ClearCostmapRecoveryParams:
    return clear_costmap_params(own, **overrides)


def _read_rotate(own: dict, private: dict, **overrides) -> RotateRecoveryParams:
    return rotate_recovery_params(own, private.get("TrajectoryPlannerROS", {}))


RECOVERIES = Registry("recovery behaviour", (
    Plugin((CLEAR,), "clear_costmap", ClearCostmapRecoveryParams,
           lambda name, params, services: ClearCostmapRecovery(name, params, services.clear),
           read=_read_clear),
    Plugin((ROTATE,), "rotate", RotateRecoveryParams,
           lambda name, params, services: RotateRecovery(name, params, services.collides),
           read=_read_rotate, fields=ROTATE_OWN),
))


@dataclass(frozen=True)
class RecoverySpec:
    """One entry of the recovery list: its name, lookup name and parameters."""

    name: str
    type: str
    params: ClearCostmapRecoveryParams | RotateRecoveryParams


def default_overrides(mb: MoveBaseParams, circumscribed_radius: float) -> dict:
    """What move_base sets in the namespaces of its default list (loadDefaultRecoveryBehaviors)."""
    return {"conservative_reset": {"reset_distance": mb.conservative_reset_dist},
            "aggressive_reset": {"reset_distance": 4.0 * circumscribed_radius}}


def recovery_specs(private: dict, mb: MoveBaseParams, circumscribed_radius: float,
                   warn: Callable[[str], None] | None = None) -> tuple[RecoverySpec, ...]:
    """The recovery behaviours of a move_base namespace ``private`` (a nested dict), in order."""
    custom = "recovery_behaviors" in private
    entries = recovery_list(private["recovery_behaviors"]) if custom else \
        default_recovery_list(mb)
    overrides = {} if custom else default_overrides(mb, circumscribed_radius)
    out = []
    for entry in entries:
        name, plugin = entry["name"], RECOVERIES.plugin(entry["type"], warn)
        try:
            params = plugin.read_params(private.get(name, {}), private,
                                        **overrides.get(name, {}))
        except ValueError as err:
            raise ValueError(f"recovery behaviour {name}: {err}") from None
        out.append(RecoverySpec(name, plugin.name, params))
    return tuple(out)


def make_recoveries(specs: tuple[RecoverySpec, ...], clear, collides) -> list[Recovery]:
    """The behaviours of ``specs`` (``clear``, ``collides``: see RecoveryServices); a name
    listed twice (ROS's default list rotates twice) is the same object, as in move_base."""
    services = RecoveryServices(clear, collides)
    made: dict[str, Recovery] = {}
    out = []
    for spec in specs:
        if spec.name not in made:
            made[spec.name] = RECOVERIES[spec.type].factory(spec.name, spec.params, services)
        out.append(made[spec.name])
    return out
