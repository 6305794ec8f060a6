"""Core values of the simulator to ROS messages (and command messages to numbers)."""
from __future__ import annotations

import math

import numpy as np
import rospy
from geometry_msgs.msg import Pose, PoseArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, Imu, JointState, LaserScan

from omni_sim.params import SimParams
from omni_sim.sensors import ImuSample
from omni_sim.sim_core import GroundTruth


def stamp(t: float) -> rospy.Time:
    return rospy.Time.from_sec(t)


def clock_msg(t: float) -> Clock:
    return Clock(clock=stamp(t))


def command_value(msg) -> float | None:
    """The Float64 command, or None when it is not finite (the caller warns and drops it)."""
    v = float(msg.data)
    return v if math.isfinite(v) else None


def joint_state_msg(t: float, names, positions, velocities) -> JointState:
    m = JointState()
    m.header.stamp = stamp(t)
    m.name = list(names)
    m.position = positions.tolist()
    m.velocity = velocities.tolist()
    return m


def imu_msg(t: float, s: ImuSample, frame: str, prm: SimParams) -> Imu:
    m = Imu()
    m.header.stamp = stamp(t)
    m.header.frame_id = frame
    (m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w) = s.quaternion.tolist()
    (m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z) = \
        s.angular_velocity.tolist()
    (m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z) = \
        s.linear_acceleration.tolist()
    m.orientation_covariance = _diag3(prm.imu_orientation_noise ** 2)
    m.angular_velocity_covariance = _diag3(prm.imu_gyro_noise ** 2)
    m.linear_acceleration_covariance = _diag3(prm.imu_accel_noise ** 2)
    return m


def _diag3(v: float) -> list[float]:
    return [v, 0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, v]


def scan_template(frame: str, prm: SimParams) -> LaserScan:
    """A LaserScan with the constant fields of the simulated lidar filled in."""
    m = LaserScan()
    m.header.frame_id = frame
    m.angle_increment = 2.0 * math.pi / prm.scan_beams
    m.angle_min = -math.pi
    m.angle_max = -math.pi + (prm.scan_beams - 1) * m.angle_increment
    m.time_increment = 0.0
    m.scan_time = prm.steps_per(prm.scan_rate) * prm.time_step   # the actual period [s]
    m.range_min = prm.range_min
    m.range_max = prm.range_max
    return m


def scan_msg(template: LaserScan, t: float, ranges: np.ndarray) -> LaserScan:
    template.header.stamp = stamp(t)
    template.ranges = ranges.tolist()
    return template


def odometry_msg(t: float, gt: GroundTruth, frame: str, child: str) -> Odometry:
    m = Odometry()
    m.header.stamp = stamp(t)
    m.header.frame_id = frame
    m.child_frame_id = child
    pose = m.pose.pose
    (pose.position.x, pose.position.y, pose.position.z) = gt.position.tolist()
    (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w) = \
        gt.quaternion.tolist()
    tw = m.twist.twist
    (tw.linear.x, tw.linear.y, tw.linear.z) = gt.linear_body.tolist()
    (tw.angular.x, tw.angular.y, tw.angular.z) = gt.angular_body.tolist()
    return m


def image_msg(t: float, rgb: np.ndarray, frame: str) -> Image:
    m = Image()
    m.header.stamp = stamp(t)
    m.header.frame_id = frame
    m.height, m.width = rgb.shape[:2]
    m.encoding = 'rgb8'
    m.is_bigendian = 0
    m.step = 3 * m.width
    m.data = np.ascontiguousarray(rgb, dtype=np.uint8).tobytes()
    return m


def camera_info_msg(t: float, k: np.ndarray, width: int, height: int, frame: str) -> CameraInfo:
    m = CameraInfo()
    m.header.stamp = stamp(t)
    m.header.frame_id = frame
    m.width, m.height = width, height
    m.distortion_model = 'plumb_bob'
    m.D = [0.0] * 5
    m.K = k.reshape(-1).tolist()
    m.R = np.eye(3).reshape(-1).tolist()
    m.P = np.hstack([k, np.zeros((3, 1))]).reshape(-1).tolist()
    return m


def pose_array_msg(t: float, frame: str, positions: np.ndarray, quaternions: np.ndarray
                   ) -> PoseArray:
    """Poses (n, 3) [m] and quaternions (n, 4) (x, y, z, w) in ``frame`` at sim time ``t``."""
    msg = PoseArray()
    msg.header.stamp = stamp(t)
    msg.header.frame_id = frame
    for (x, y, z), (qx, qy, qz, qw) in zip(positions, quaternions, strict=True):
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = float(x), float(y), float(z)
        (pose.orientation.x, pose.orientation.y, pose.orientation.z,
         pose.orientation.w) = float(qx), float(qy), float(qz), float(qw)
        msg.poses.append(pose)
    return msg
