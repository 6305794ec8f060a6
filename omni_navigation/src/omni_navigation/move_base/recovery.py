"""move_base's recovery behaviours: clear_costmap_recovery and rotate_recovery.

A behaviour is started once and then stepped every control cycle until it says it is done;
``step`` returns (twist (vx, vy, vth), done).
"""
from __future__ import annotations

import math
from typing import Callable

from omni_common.se2 import wrap_angle

from .params import RotateRecoveryParams

ZERO = (0.0, 0.0, 0.0)


class Recovery:
    name = "recovery"

    def start(self, now: float, pose) -> None:
        """Begin at time ``now`` [s] from robot pose (x, y, yaw)."""

    def step(self, now: float, pose):
        return ZERO, True


class ClearCostmapRecovery(Recovery):
    """Forget sensor obstacles farther than reset_distance / 2 from the robot (a square)."""

    def __init__(self, name: str, reset_distance: float, clear: Callable[[float, tuple], None]):
        self.name, self.reset_distance, self.clear = name, reset_distance, clear

    def start(self, now, pose):
        self.clear(self.reset_distance, tuple(pose))

    def step(self, now, pose):
        return ZERO, True


class RotateRecovery(Recovery):
    """Turn in place through a full circle, stopping early if the turn would collide.

    ``collides(yaw)`` [rad] tells whether the footprint at the current position and that yaw
    touches an obstacle in the local costmap.
    """

    def __init__(self, name: str, params: RotateRecoveryParams,
                 collides: Callable[[float], bool]):
        self.name, self.params, self.collides = name, params.validate(), collides
        self.turned = 0.0
        self.last_yaw = 0.0
        self.deadline = 0.0

    def start(self, now, pose):
        self.turned, self.last_yaw = 0.0, float(pose[2])
        self.deadline = now + 2.0 * (2.0 * math.pi / self.params.min_rotational_vel)

    def step(self, now, pose):
        p = self.params
        self.turned += abs(wrap_angle(float(pose[2]) - self.last_yaw))
        self.last_yaw = float(pose[2])
        left = 2.0 * math.pi - self.turned
        if left < p.tolerance or now > self.deadline:
            return ZERO, True
        ahead = 0.0
        while ahead < min(left, 0.5):  # look ahead a little along the turn
            ahead += p.sim_granularity
            if self.collides(float(pose[2]) + ahead):
                return ZERO, True
        vel = min(p.max_rotational_vel, max(p.min_rotational_vel,
                                            math.sqrt(2.0 * p.acc_lim_th * left)))
        return (0.0, 0.0, vel), False
