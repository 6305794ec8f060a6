"""cmd_vel -> rim joint velocity commands, without ROS: saturation, command timeout, ramp."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.params import Params, param
from omni_kinematics.kinematics import JointMapping, OmniKinematics


@dataclass(frozen=True)
class IkParams(Params):
    """Parameters of the omni_ik node (``~name``)."""

    # per rim joint (20 rad/s * 0.0375 m = 0.75 m/s rim)
    max_wheel_speed: float = param(20.0, gt=0.0, le=1000.0, unit='rad/s',
                                   doc='all wheels scaled by one factor so none exceeds it')
    # of (sim) time without /cmd_vel after which wheels stop
    cmd_timeout: float = param(0.5, gt=0.0, le=60.0, unit='s',
                                doc='wheels commanded zero after this long without /cmd_vel')
    rate: float = param(50.0, ge=1.0, le=1000.0, unit='Hz',
                       doc='rate at which the wheel commands are computed (ramp, timeout); a '
                           'change is sent at once')
    # the simulator and ros_control's velocity controllers hold a command until the next one,
    # so an unchanged one need not travel at ~rate (docs/kinematics.md)
    keepalive_rate: float = param(5.0, ge=0.0, le=1000.0, unit='Hz',
                                  doc='unchanged wheel commands are sent again at this rate '
                                      '(0: only changes; ~rate or more: every tick)')
    # the wheel commands change by at most this (0: at once), all wheels by one factor so the
    # body keeps the direction of the change, as a motor driver's ramp
    max_wheel_acceleration: float = param(0.0, ge=0.0, le=1e5, unit='rad/s^2',
                                          doc='ramp of the wheel commands (0: at once)')


# A command needing wheels faster than this many times ~max_wheel_speed is not a command but a
# fault (a unit slip of 1000: mm/s sent as m/s, an uninitialised value): it is dropped.
HUGE_FACTOR = 1000.0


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
        self._out = np.zeros(len(mapping.joint_names))  # the last wheel commands given
        self._out_time: float | None = None

    def set_command(self, now: float, twist) -> str | None:
        """Store a (vx, vy, wz) command received at ``now``; None when accepted, else the reason
        it was dropped (NaN or inf, or so large that the wheels would turn HUGE_FACTOR times
        faster than ``max_wheel_speed``); the previous command then stays until it expires."""
        twist = np.asarray(twist, dtype=float)
        if twist.shape != (3,) or not np.all(np.isfinite(twist)):
            return f'NaN or inf in (vx, vy, wz) = {_triple(twist)}'
        with np.errstate(over='ignore', invalid='ignore'):
            peak = float(np.max(np.abs(self.kinematics.inverse_twist(twist))))
        limit = HUGE_FACTOR * self.params.max_wheel_speed
        if not peak <= limit:
            return (f'(vx, vy, wz) = {_triple(twist)} needs wheels at {peak:.3g} rad/s, more '
                    f'than {HUGE_FACTOR:g} x max_wheel_speed')
        self._twist = twist
        self._stamp = now
        return None

    def saturation(self) -> float:
        """The factor (<= 1) by which the current command is scaled down to max_wheel_speed."""
        peak = float(np.max(np.abs(self.kinematics.inverse_twist(self._twist))))
        return min(1.0, self.params.max_wheel_speed / peak) if peak > 0.0 else 1.0

    def is_active(self, now: float) -> bool:
        return self._stamp is not None and 0.0 <= now - self._stamp <= self.params.cmd_timeout

    def joint_velocities(self, now: float) -> np.ndarray:
        """Rim joint velocities [rad/s] in ``mapping.joint_names`` order: the command's, or
        zeros when expired, reached at ``max_wheel_acceleration`` at most from the last ones
        given (at once when it is 0, and after the clock went back)."""
        target = np.zeros(len(self.mapping.joint_names))
        if self.is_active(now):
            w = self.kinematics.inverse_twist(self._twist)
            target = self.mapping.to_joints(self.kinematics.saturate(w,
                                                                     self.params.max_wheel_speed))
        a = self.params.max_wheel_acceleration
        if a > 0.0 and self._out_time is not None and now >= self._out_time:
            change = target - self._out
            peak = float(np.max(np.abs(change)))
            room = a * (now - self._out_time)
            if peak > room:
                target = self._out + change * (room / peak)
        self._out, self._out_time = target, now
        return target.copy()


def _triple(v) -> str:
    return '(' + ', '.join(f'{x:.3g}' for x in np.ravel(v)) + ')'


class ChangeSender:
    """Whether wheel commands are to be sent: when they differ from the last ones sent, or when
    those are older than 1 / ``keepalive_rate`` [s] (0: never again), or after the clock went
    back (a simulator reset)."""

    def __init__(self, keepalive_rate: float):
        self.period = 1.0 / keepalive_rate if keepalive_rate > 0.0 else np.inf
        self._last: np.ndarray | None = None
        self._time = -np.inf

    def due(self, now: float, wheels) -> bool:
        wheels = np.asarray(wheels, dtype=float)
        if (self._last is not None and np.array_equal(wheels, self._last)
                and 0.0 <= now - self._time < self.period - 1e-9):
            return False
        self._last, self._time = wheels.copy(), now
        return True
