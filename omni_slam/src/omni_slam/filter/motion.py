"""GMapping's odometry motion model (srr, srt, str, stt), vectorised over particles.

The odometry increment between two readings is taken in the frame of the older odometry pose;
each particle moves by that increment plus zero-mean Gaussian noise whose standard deviations grow
with the translation and rotation of the increment (the model of GMapping's ``MotionModel``,
extended to the lateral component of an omni drive through ``sxy = 0.3 srr``, as GMapping does).
When the odometry comes with its own covariance (the scan-matched front end's,
:mod:`omni_slam.frontend.scan_odometry`), :meth:`MotionModel.sample` draws the noise from that
instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import compose, relative, wrap_angle


@dataclass(frozen=True)
class MotionModel:
    srr: float = 0.1   # [m/m] translation noise per metre translated
    srt: float = 0.2   # [rad/m] rotation noise per metre translated
    str: float = 0.1   # [m/rad] translation noise per radian rotated
    stt: float = 0.2   # [rad/rad] rotation noise per radian rotated

    def noise_std(self, delta: np.ndarray) -> np.ndarray:
        """Std devs (sx [m], sy [m], stheta [rad]) of the noise on the increment ``delta``."""
        dx, dy, dth = np.abs(delta[0]), np.abs(delta[1]), np.abs(delta[2])
        sxy = 0.3 * self.srr
        return np.array([self.srr * dx + self.str * dth + sxy * dy,
                         self.srr * dy + self.str * dth + sxy * dx,
                         self.stt * dth + self.srt * np.hypot(dx, dy)])

    def sample(self, poses: np.ndarray, odom_old, odom_new, rng: np.random.Generator,
               cov: np.ndarray | None = None) -> np.ndarray:
        """Move particle ``poses`` (N, 3) by the odometry increment old -> new, with noise.

        The noise is zero-mean Gaussian in the frame of the old pose, of standard deviations
        :meth:`noise_std` or, if given, of covariance ``cov`` (3, 3).
        """
        delta = relative(np.asarray(odom_old, float), np.asarray(odom_new, float))
        poses = np.asarray(poses, float)
        if cov is None:
            noise = rng.standard_normal(poses.shape) * self.noise_std(delta)
        else:
            chol = np.linalg.cholesky(0.5 * (cov + cov.T) + np.eye(3) * 1e-15)
            noise = rng.standard_normal(poses.shape) @ chol.T
        noisy = delta + noise
        noisy[..., 2] = wrap_angle(noisy[..., 2])
        return compose(poses, noisy)

    def predict(self, poses: np.ndarray, odom_old, odom_new) -> np.ndarray:
        """Move ``poses`` by the odometry increment old -> new without noise."""
        delta = relative(np.asarray(odom_old, float), np.asarray(odom_new, float))
        return compose(np.asarray(poses, float), np.broadcast_to(delta, np.shape(poses)))
