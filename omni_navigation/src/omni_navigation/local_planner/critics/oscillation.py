"""base_local_planner's OscillationCostFunction as a critic."""
from __future__ import annotations

import numpy as np

from omni_common.se2 import wrap_angle

from .base import TrajectoryCritic

REJECT = -5.0


class OscillationCritic(TrajectoryCritic):
    """No direction reversals until the robot has moved oscillation_reset_dist [m] or turned
    oscillation_reset_angle [rad] since the reversal (rejects with -5, as ROS)."""

    name = "Oscillation"

    def __init__(self, reset_dist: float, reset_angle: float, min_vel_trans: float):
        super().__init__(1.0)
        self.reset_dist, self.reset_angle = reset_dist, reset_angle
        self.min_vel_trans = min_vel_trans
        self.reset()

    def reset(self) -> None:
        self.only = np.zeros((3, 2), dtype=bool)  # axis (x, y, th) x (pos only, neg only)
        self.moving = np.zeros((3, 2), dtype=bool)  # last sign seen per axis
        self.stationary_pose = None

    def score(self, trajs, alive):
        v = trajs.twists
        bad = np.zeros(len(v), dtype=bool)
        for axis in range(3):
            bad |= (self.only[axis, 0] & (v[:, axis] < 0.0)) | (self.only[axis, 1] &
                                                                 (v[:, axis] > 0.0))
        return np.where(bad, REJECT, 0.0)

    def debrief(self, pose, twist) -> None:
        """After a command: set flags on reversals, reset them once the robot moved away."""
        axes = [0] if abs(twist[0]) > self.min_vel_trans else [0, 1, 2]
        flag_set = False
        for axis in axes:
            for sign, col in ((1.0, 0), (-1.0, 1)):
                if sign * twist[axis] > 0.0:
                    if self.moving[axis, 1 - col]:
                        self.only[axis, col] = True
                        flag_set = True
                    self.moving[axis, 1 - col] = False
                    self.moving[axis, col] = True
        if flag_set or self.stationary_pose is None:
            self.stationary_pose = np.array(pose, dtype=float)
        if self.only.any():
            d = np.hypot(pose[0] - self.stationary_pose[0], pose[1] - self.stationary_pose[1])
            dth = abs(wrap_angle(pose[2] - self.stationary_pose[2]))
            if d > self.reset_dist or dth > self.reset_angle:
                self.only[:] = False
                self.moving[:] = False
