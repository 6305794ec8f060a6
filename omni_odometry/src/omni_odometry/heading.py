"""Heading fusion of encoders, gyro and IMU orientation: a linear Kalman filter on the yaw.

Which and why: a Kalman filter whose state is the heading theta in the odom frame and the
constant yaw b of the odom frame in the IMU's own reference (the IMU measures theta + b). The
model is linear in these angles (with innovations wrapped), so a plain Kalman filter is exact,
needs no linearisation as an EKF would, and gives the heading variance for /odom's covariance.
A complementary filter would need a hand-tuned crossover and no variance. Prediction integrates
the gyro's yaw rate over each encoder interval (the gyro does not slip); when no IMU sample is
newer than ``imu_timeout`` (before the first message, or when the IMU stops), the encoders' yaw
change is used instead, with a larger variance growth. The correction uses the IMU's orientation
yaw when the IMU gives one; b is learnt from all of them while theta is still well known, so the
odom frame keeps heading 0 at start without trusting one noisy first sample. Every angle
difference goes through ``wrap_angle``, so nothing breaks across +-pi (the original's low-pass
on raw yaw did).
"""
from __future__ import annotations

from collections import deque

import numpy as np

from omni_common.se2 import wrap_angle


class GyroBuffer:
    """Recent gyro yaw-rate samples (stamp [s], rate [rad/s]) and their integral over intervals."""

    def __init__(self, horizon: float = 2.0):
        self.horizon = horizon
        self._t: deque[float] = deque()
        self._w: deque[float] = deque()

    def clear(self) -> None:
        self._t.clear()
        self._w.clear()

    @property
    def last_stamp(self):
        return self._t[-1] if self._t else None

    def add(self, t: float, rate: float) -> bool:
        """Append a sample; False (ignored) when not newer than the last one."""
        if self._t and t <= self._t[-1]:
            return False
        self._t.append(t)
        self._w.append(rate)
        while self._t and self._t[0] < t - self.horizon:
            self._t.popleft()
            self._w.popleft()
        return True

    def latest_rate(self):
        return self._w[-1] if self._w else None

    def integrate(self, a: float, b: float) -> float:
        """Integral of the rate over [a, b] [rad]: linear between samples, held outside them."""
        ts = np.fromiter(self._t, float)
        ws = np.fromiter(self._w, float)
        inside = (ts > a) & (ts < b)
        knots = np.concatenate(([a], ts[inside], [b]))
        return float(np.trapz(np.interp(knots, ts, ws), knots))


class HeadingFilter:
    """Kalman filter on the heading theta [rad] in the odom frame (see module docstring).

    The state is (theta, b): b is the unknown, constant yaw of the odom frame in the IMU's own
    reference (the IMU measures theta + b). b is learnt from every orientation while theta is
    still well known, so one noisy first sample does not bias the heading for good.
    """

    def __init__(self, imu_timeout: float, gyro_variance_rate: float,
                 encoder_yaw_variance: float, use_orientation: bool = True):
        self.imu_timeout = imu_timeout
        self.gyro_variance_rate = gyro_variance_rate
        self.encoder_yaw_variance = encoder_yaw_variance
        self.use_orientation = use_orientation
        self.gyro = GyroBuffer()
        self.reset()

    def reset(self, theta: float = 0.0) -> None:
        self.state = np.array([float(wrap_angle(theta)), 0.0])    # (theta, b) [rad]
        self.cov = np.zeros((2, 2))                               # [rad^2]
        self.offset_known = False
        self.gyro.clear()
        self._pending = None           # (stamp, yaw, variance) of the newest orientation

    @property
    def theta(self) -> float:
        return float(self.state[0])

    @property
    def variance(self) -> float:
        return float(self.cov[0, 0])

    def add_variance(self, amount: float) -> None:
        self.cov[0, 0] += amount

    def gyro_fresh(self, t: float) -> bool:
        last = self.gyro.last_stamp
        return last is not None and t - last <= self.imu_timeout

    def add_imu(self, t: float, rate, yaw=None, yaw_variance: float = 0.0) -> None:
        """An IMU sample: yaw rate [rad/s] (or None) and orientation yaw [rad] (or None)."""
        if rate is not None and np.isfinite(rate):
            self.gyro.add(t, float(rate))
        if self.use_orientation and yaw is not None and np.isfinite(yaw):
            self._pending = (t, float(yaw), float(yaw_variance))

    def predict(self, t0: float, t1: float, encoder_dtheta: float) -> float:
        """Advance the heading over [t0, t1]; returns the heading change used [rad]."""
        if self.gyro_fresh(t1):
            dtheta = self.gyro.integrate(t0, t1)
            self.add_variance(self.gyro_variance_rate * (t1 - t0))
        else:
            dtheta = encoder_dtheta
            self.add_variance(self.encoder_yaw_variance * abs(encoder_dtheta))
        self.state[0] = wrap_angle(self.state[0] + dtheta)
        return dtheta

    def correct(self, t: float) -> None:
        """Apply the newest IMU orientation (brought forward to ``t`` by the gyro), if any."""
        if self._pending is None:
            return
        t_m, yaw, var = self._pending
        self._pending = None
        if abs(t - t_m) > self.imu_timeout:
            return                     # stale (IMU stopped) or from the future
        if self.gyro_fresh(t):
            yaw += self.gyro.integrate(t_m, t) if t_m < t else -self.gyro.integrate(t, t_m)
        if not self.offset_known:      # b = yaw - theta, uncertain by var + var(theta)
            self.offset_known = True
            self.state[1] = wrap_angle(yaw - self.state[0])
            p = self.cov[0, 0]
            self.cov = np.array([[p, -p], [-p, p + var]])
            return
        h = np.ones(2)
        innovation = float(wrap_angle(yaw - self.state[0] - self.state[1]))
        s = float(h @ self.cov @ h) + var
        if s <= 0.0:
            return
        gain = self.cov @ h / s
        self.state = wrap_angle(self.state + gain * innovation)
        self.cov = self.cov - np.outer(gain, h @ self.cov)
        self.cov = 0.5 * (self.cov + self.cov.T)

    def yaw_rate(self, t: float, encoder_rate: float) -> float:
        """Yaw rate [rad/s] for the published twist: the gyro's when fresh, else the encoders'."""
        return float(self.gyro.latest_rate()) if self.gyro_fresh(t) else float(encoder_rate)
