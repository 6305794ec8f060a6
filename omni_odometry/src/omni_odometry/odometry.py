"""Wheel odometry of the omni base: encoders (and IMU heading) integrated exactly on SE(2).

Frames: the pose is base_footprint in the odom frame, which is where the base was at the first
joint sample (heading 0); the twist is in the body frame. No rospy.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from omni_common.se2 import compose, exp_twist, wrap_angle
from omni_kinematics.kinematics import JointMapping, OmniKinematics
from omni_odometry.encoder import EncoderOdometry
from omni_odometry.heading import HeadingFilter
from omni_odometry.params import OdometryParams


@dataclass(frozen=True)
class OdomEstimate:
    """Pose (x [m], y [m], theta [rad]) in odom, body twist (vx, vy, wz), 3x3 covariances."""

    stamp: float
    pose: np.ndarray
    twist: np.ndarray
    pose_covariance: np.ndarray
    twist_covariance: np.ndarray


def integrate(pose, displacement) -> np.ndarray:
    """Pose after a body displacement (dx, dy, dth) made with a constant twist (an arc).

    The exact SE(2) exponential of the twist (dx, dy, dth) per unit time, composed onto the pose.
    """
    dx, dy, dth = displacement
    return compose(pose, exp_twist(dx, dy, dth, 1.0))


class WheelOdometry:
    """Odometry in the ``encoders`` or ``encoders_imu`` mode of :class:`OdometryParams`."""

    def __init__(self, kinematics: OmniKinematics, mapping: JointMapping, params: OdometryParams):
        if params.mode not in ('encoders', 'encoders_imu'):
            raise ValueError(f'WheelOdometry needs mode encoders or encoders_imu, '
                             f'got {params.mode}')
        self.params = params
        self.use_imu = params.mode == 'encoders_imu'
        self.encoder = EncoderOdometry(kinematics, mapping, params.slip, params.max_joint_speed)
        self.heading = HeadingFilter(params.imu_timeout, params.gyro_variance_rate,
                                     params.encoder_yaw_variance, params.use_imu_orientation)
        self.reset()

    def reset(self) -> None:
        """Back to the origin of the odom frame, forgetting every sample."""
        self.encoder.reset()
        self.heading.reset()
        self._waiting = deque()          # joint samples (t, q, v) waiting for the gyro
        self.pose = np.zeros(3)
        self.distance = 0.0              # [m] travelled
        self.xy_variance = 0.0           # [m^2]
        self.last_stamp = None
        self.notices: list[str] = []     # what went wrong since the last take_notices()

    def take_notices(self) -> list[str]:
        """The notices (encoder faults) gathered since the last call, for the node's log."""
        out, self.notices = self.notices, []
        return out

    def add_imu(self, t: float, rate, yaw=None, yaw_variance=None) -> list[OdomEstimate]:
        """IMU sample (encoders_imu only): yaw rate [rad/s], orientation yaw [rad], [rad^2].

        Returns the estimates of joint samples that were waiting for the gyro to cover them.
        """
        if not self.use_imu:
            return []
        if yaw_variance is None or not yaw_variance > 0.0:
            yaw_variance = self.params.imu_yaw_variance
        if rate is not None:
            rate = rate + self.params.gyro_bias
        self.heading.add_imu(t, rate, yaw, yaw_variance)
        return self._release()

    def add_joints(self, t: float, q, v=None) -> list[OdomEstimate]:
        """Joint sample (stamp [s], rim positions [rad], velocities [rad/s], joint order).

        Returns the new estimates (none for the first sample or a repeated stamp). In
        encoders_imu, samples are processed in stamp order with the IMU: a joint sample newer
        than the last gyro sample waits for it, at most ``imu_timeout`` (then the encoders'
        yaw is used), so a gyro lagging behind the encoders is integrated over the right span.
        """
        if not self.use_imu:
            return self._step(t, q, v)
        self._waiting.append((t, q, v))
        return self._release()

    def _release(self) -> list[OdomEstimate]:
        out = []
        newest = self._waiting[-1][0] if self._waiting else None
        while self._waiting:
            t = self._waiting[0][0]
            last_imu = self.heading.gyro.last_stamp
            imu_alive = last_imu is not None and last_imu >= newest - self.params.imu_timeout
            if imu_alive and last_imu < t:
                break
            out += self._step(*self._waiting.popleft())
        return out

    def _step(self, t: float, q, v) -> list[OdomEstimate]:
        step = self.encoder.update(t, q, v)
        if step is None:
            if self.encoder.jump is not None:
                self.notices.append(
                    f'rim joints jumped at {self.encoder.jump:.3g} rad/s (over max_joint_speed '
                    f'{self.params.max_joint_speed:g}) at t = {t:.3f} s: step skipped, '
                    f'positions re-anchored')
            return []
        dt, (dx, dy, dth_enc) = step
        if self.use_imu:
            dth = self.heading.predict(t - dt, t, dth_enc)
        else:
            dth = dth_enc
            self.heading.add_variance(self.params.encoder_yaw_variance * abs(dth_enc))
        self.pose = integrate(self.pose, (dx, dy, dth))
        if self.use_imu:
            self.heading.correct(t)
            self.pose[2] = self.heading.theta
        step_length = float(np.hypot(dx, dy))
        self.distance += step_length
        self.xy_variance += self.params.position_variance * step_length
        wz = self.heading.yaw_rate(t, dth_enc / dt) if self.use_imu else dth_enc / dt
        self.last_stamp = t
        return [self.estimate(t, np.array([dx / dt, dy / dt, wz]))]

    def estimate(self, t: float, twist) -> OdomEstimate:
        pose_cov = np.diag([self.xy_variance, self.xy_variance, self.heading.variance])
        speed = float(np.hypot(twist[0], twist[1]))
        lin_var = (0.01 + 0.05 * speed) ** 2          # [m^2/s^2]: 1 cm/s + 5 % of the speed
        ang_var = (0.01 + 0.05 * abs(float(twist[2]))) ** 2
        return OdomEstimate(t, np.array([self.pose[0], self.pose[1], wrap_angle(self.pose[2])]),
                            np.asarray(twist, dtype=float), pose_cov,
                            np.diag([lin_var, lin_var, ang_var]))


class StampMonitor:
    """Detects time going back (simulator reset, restarted bag) in any source's stamps."""

    def __init__(self):
        self._last: dict[str, float] = {}

    def went_back(self, source: str, stamp: float) -> float | None:
        """The previous stamp of ``source`` if ``stamp`` is older than it (then all sources are
        forgotten: every stream starts afresh), else None."""
        last = self._last.get(source)
        if last is not None and stamp < last:
            self._last = {source: stamp}
            return last
        self._last[source] = stamp
        return None


class PublishThrottle:
    """Which estimates are published at most ``rate`` [Hz] of their stamps' time (0: all).

    An estimate is due when at least one period has passed since the last published one (a
    thousandth of a period of slack, so that 100 Hz samples give exactly 50 Hz at 50 Hz); time
    going back (a reset) makes the next one due."""

    def __init__(self, rate: float):
        self.period = 1.0 / rate if rate > 0.0 else 0.0
        self._last: float | None = None

    def due(self, stamp: float) -> bool:
        last = self._last
        if last is not None and last <= stamp < last + 0.999 * self.period:
            return False
        self._last = stamp
        return True
