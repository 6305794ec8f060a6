"""The ``ground_truth`` mode: /odom from the simulator's /ground_truth/odom.

Like the report's "odometry automatic" (which published Gazebo's model state as /odom), the pose
keeps the world coordinates: odom == world, so on the maze spawn (0, 0, 0) /odom starts at zero,
and elsewhere it starts at the spawn pose. Covariances are small constants (the data is exact).
"""
from __future__ import annotations

import numpy as np

from omni_odometry.odometry import OdomEstimate

POSE_VARIANCE = 1e-6      # [m^2] and [rad^2]
TWIST_VARIANCE = 1e-6     # [m^2/s^2] and [rad^2/s^2]


def ground_truth_estimate(stamp: float, pose, twist) -> OdomEstimate:
    """OdomEstimate from a world-frame pose (x, y, theta) and body twist (vx, vy, wz)."""
    return OdomEstimate(stamp, np.asarray(pose, dtype=float), np.asarray(twist, dtype=float),
                        np.eye(3) * POSE_VARIANCE, np.eye(3) * TWIST_VARIANCE)
