"""Messages <-> AMCL core types. Imports message classes only (no rospy node calls)."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Pose, PoseArray, PoseWithCovarianceStamped

from omni_common.conversions import grid_from_msg, pose2d_from_pose, pose_msg, scan_problem

from .map_model import OccupancyMap
from .sensor_models import Scan


def occupancy_map_from_msg(msg) -> OccupancyMap:
    """nav_msgs/OccupancyGrid -> OccupancyMap (the origin's rotation is ignored, as ROS amcl)."""
    data, resolution, origin = grid_from_msg(msg)
    if data.size == 0:
        raise ValueError(f"map of {msg.info.width} x {msg.info.height} cells is empty")
    return OccupancyMap(data, resolution, origin[0], origin[1])


def scan_from_msg(msg, laser_pose) -> Scan:
    """sensor_msgs/LaserScan -> Scan; ``laser_pose`` = laser in the base frame (x, y, theta).

    Raises ValueError on a scan that cannot be used (no beams, bad limits, bad angles).
    """
    problem = scan_problem(msg)
    if problem:
        raise ValueError(problem)
    n = len(msg.ranges)
    angles = msg.angle_min + msg.angle_increment * np.arange(n)
    return Scan(np.asarray(msg.ranges, dtype=float), angles, float(msg.range_min),
                float(msg.range_max), tuple(float(v) for v in laser_pose))


def initial_pose_from_msg(msg: PoseWithCovarianceStamped) -> tuple[np.ndarray, np.ndarray]:
    """(mean (3,), cov (3, 3)) from /initialpose (x, y, yaw entries of the 6x6 covariance)."""
    mean = pose2d_from_pose(msg.pose.pose)
    c = np.asarray(msg.pose.covariance, dtype=float).reshape(6, 6)
    cov = np.array([[c[0, 0], c[0, 1], 0.0], [c[1, 0], c[1, 1], 0.0], [0.0, 0.0, c[5, 5]]])
    o = msg.pose.pose.orientation
    if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(cov))
            and np.all(np.isfinite([o.x, o.y, o.z, o.w]))):
        raise ValueError("initial pose or covariance is not finite")
    if o.x == o.y == o.z == o.w == 0.0:
        raise ValueError("initial pose has a zero quaternion")
    if np.any(np.linalg.eigvalsh(cov) < 0.0):
        raise ValueError(f"initial covariance is not positive semi-definite (x {cov[0, 0]:g}, "
                         f"y {cov[1, 1]:g}, yaw {cov[2, 2]:g})")
    return mean, cov


def pose_with_cov_msg(pose, cov, frame_id: str, stamp) -> PoseWithCovarianceStamped:
    msg = PoseWithCovarianceStamped()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    msg.pose.pose = pose_msg(pose)
    c = np.zeros((6, 6))
    c[:2, :2] = cov[:2, :2]
    c[5, 5] = cov[2, 2]
    msg.pose.covariance = c.ravel().tolist()
    return msg


def particle_cloud_msg(poses: np.ndarray, frame_id: str, stamp) -> PoseArray:
    msg = PoseArray()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    half = 0.5 * poses[:, 2]
    sz, cw = np.sin(half), np.cos(half)
    out = []
    for (x, y), z, w in zip(poses[:, :2].tolist(), sz.tolist(), cw.tolist(), strict=True):
        p = Pose()
        p.position.x, p.position.y = x, y
        p.orientation.z, p.orientation.w = z, w
        out.append(p)
    msg.poses = out
    return msg
