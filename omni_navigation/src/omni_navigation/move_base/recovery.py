"""move_base's recovery behaviours: clear_costmap_recovery and rotate_recovery.

A behaviour is started once and then stepped every control cycle until it says it is done;
``step`` returns (twist (vx, vy, vth), done). ``make_recoveries`` builds the list that
``params.recovery_specs`` describes.
"""
from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from omni_common.se2 import wrap_angle

from .params import CLEAR, ClearCostmapRecoveryParams, RecoverySpec, RotateRecoveryParams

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


def make_recoveries(specs: tuple[RecoverySpec, ...], clear, collides) -> list[Recovery]:
    """The behaviours of ``specs``; a name listed twice (ROS's default list rotates twice)
    is the same object, as in move_base."""
    made: dict[str, Recovery] = {}
    out = []
    for spec in specs:
        if spec.name not in made:
            made[spec.name] = (ClearCostmapRecovery(spec.name, spec.params, clear)
                               if spec.type == CLEAR else
                               RotateRecovery(spec.name, spec.params, collides))
        out.append(made[spec.name])
    return out
