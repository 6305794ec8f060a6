"""cmd_vel -> rim joint velocity commands, without ROS: saturation and the command timeout."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.params import Params, param
from omni_kinematics.kinematics import JointMapping, OmniKinematics


@dataclass(frozen=True)
class IkParams(Params):
    """Parameters of the omni_ik node (``~name``)."""

    # per rim joint (20 rad/s * 0.0375 m = 0.75 m/s rim)
    max_wheel_speed: float = param(20.0, gt=0.0, le=1000.0, unit='rad/s')
    # of (sim) time without /cmd_vel after which wheels stop
    cmd_timeout: float = param(0.5, gt=0.0, le=60.0, unit='s')
    rate: float = param(50.0, ge=1.0, le=1000.0, unit='Hz')  # publish rate of the wheel commands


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
