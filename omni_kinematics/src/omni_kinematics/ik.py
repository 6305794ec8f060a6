"""cmd_vel -> rim joint velocity commands, without ROS: saturation and the command timeout."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from omni_kinematics.kinematics import JointMapping, OmniKinematics


@dataclass(frozen=True)
class IkParams:
    """Parameters of the omni_ik node (``~name``)."""

    max_wheel_speed: float = 20.0   # [rad/s] per rim joint (20 rad/s * 0.0375 m = 0.75 m/s rim)
    cmd_timeout: float = 0.5        # [s] of (sim) time without /cmd_vel after which wheels stop
    rate: float = 50.0              # [Hz] publish rate of the four wheel commands

    def validate(self) -> None:
        if not (math.isfinite(self.max_wheel_speed) and 0.0 < self.max_wheel_speed <= 1000.0):
            raise ValueError(f'max_wheel_speed must be in (0, 1000] rad/s, '
                             f'got {self.max_wheel_speed}')
        if not (math.isfinite(self.cmd_timeout) and 0.0 < self.cmd_timeout <= 60.0):
            raise ValueError(f'cmd_timeout must be in (0, 60] s, got {self.cmd_timeout}')
        if not (math.isfinite(self.rate) and 1.0 <= self.rate <= 1000.0):
            raise ValueError(f'rate must be in [1, 1000] Hz, got {self.rate}')


class WheelCommander:
    """Holds the last body-twist command and turns it into joint velocities [rad/s].

    Times are seconds on the node's clock (sim time). The command expires ``cmd_timeout`` after
    it arrived, and also when the clock jumps back before it (simulator reset).
    """

    def __init__(self, kinematics: OmniKinematics, mapping: JointMapping, params: IkParams):
        self.kinematics = kinematics
        self.mapping = mapping
        self.params = params
        self._twist = np.zeros(3)
        self._stamp: float | None = None

    def set_command(self, now: float, twist) -> bool:
        """Store a (vx, vy, wz) command received at ``now``; False (ignored) if not finite."""
        twist = np.asarray(twist, dtype=float)
        if twist.shape != (3,) or not np.all(np.isfinite(twist)):
            return False
        self._twist = twist
        self._stamp = now
        return True

    def is_active(self, now: float) -> bool:
        return self._stamp is not None and 0.0 <= now - self._stamp <= self.params.cmd_timeout

    def joint_velocities(self, now: float) -> np.ndarray:
        """Rim joint velocities [rad/s] in ``mapping.joint_names`` order; zeros when expired."""
        if not self.is_active(now):
            return np.zeros(len(self.mapping.joint_names))
        w = self.kinematics.inverse_twist(self._twist)
        w = self.kinematics.saturate(w, self.params.max_wheel_speed)
        return self.mapping.to_joints(w)
