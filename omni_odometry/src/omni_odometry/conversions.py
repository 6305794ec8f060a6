"""Messages <-> the plain values of omni_odometry's core.

Each ``*_from_msg`` returns a :class:`Rejected` for a message that must be dropped (missing
joints, NaN, a zero stamp, wrong frame), with the reason in ``.reason``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import quaternion_from_yaw, yaw_from_quaternion


@dataclass(frozen=True)
class Rejected:
    reason: str


@dataclass(frozen=True)
class JointSample:
    stamp: float                   # [s]
    positions: np.ndarray          # [rad], in the order of the requested joint names
    velocities: np.ndarray | None  # [rad/s] or None when the message has none


@dataclass(frozen=True)
class ImuSample:
    stamp: float
    yaw_rate: float | None         # [rad/s], angular_velocity.z
    yaw: float | None              # [rad] of the orientation, None when not provided
    yaw_variance: float | None     # [rad^2] from orientation_covariance[8], None when unknown
    note: str = ''                 # why a given orientation was not used ('' when it was)


def joints_from_msg(msg, joint_names) -> JointSample | Rejected | None:
    """sensor_msgs/JointState -> the positions (and velocities) of ``joint_names``, by name.

    None for a message that holds none of ``joint_names``: another publisher's joints on the
    same topic (the simulator's rollers, a gripper's), not a fault."""
    index = {name: i for i, name in enumerate(msg.name)}
    if not any(n in index for n in joint_names):
        return None
    if msg.header.stamp.is_zero():
        return Rejected('joint_states with a zero stamp')
    missing = [n for n in joint_names if n not in index]
    if missing:
        return Rejected(f'joint_states lacks {", ".join(missing)}')
    idx = [index[n] for n in joint_names]
    if len(msg.position) < len(msg.name):
        return Rejected('joint_states has fewer positions than names')
    q = np.array([msg.position[i] for i in idx], dtype=float)
    if not np.all(np.isfinite(q)):
        return Rejected('joint_states has a NaN/inf rim position')
    v = None
    if len(msg.velocity) == len(msg.name):
        v = np.array([msg.velocity[i] for i in idx], dtype=float)
        if not np.all(np.isfinite(v)):
            v = None
    return JointSample(msg.header.stamp.to_sec(), q, v)


MAX_YAW_RATE = 100.0   # [rad/s] beyond what any gyro measures (MEMS parts top out near 35)


def imu_from_msg(msg) -> ImuSample | Rejected:
    """sensor_msgs/Imu -> yaw rate and (when given, covariance[0] != -1) orientation yaw.

    An orientation that is given but unusable (a zero, NaN or inf quaternion) is left out and
    said in ``note``; the yaw rate is still used. So is a yaw rate beyond :data:`MAX_YAW_RATE`
    (the odometry's twist and covariance would overflow on it).
    """
    if msg.header.stamp.is_zero():
        return Rejected('IMU message with a zero stamp')
    rate = float(msg.angular_velocity.z)
    yaw = yaw_var = None
    note = ''
    if msg.angular_velocity_covariance[0] == -1.0 or not np.isfinite(rate):
        rate = None
    elif abs(rate) > MAX_YAW_RATE:
        note = f'yaw rate {rate:.3g} rad/s beyond any gyro (|rate| > {MAX_YAW_RATE:g})'
        rate = None
    o = msg.orientation
    quat = np.array([o.x, o.y, o.z, o.w], dtype=float)
    norm = float(np.linalg.norm(quat)) if np.all(np.isfinite(quat)) else 0.0
    if msg.orientation_covariance[0] != -1.0:
        if norm > 0.5:
            yaw = yaw_from_quaternion(*(quat / norm))
            cov = float(msg.orientation_covariance[8])
            yaw_var = cov if np.isfinite(cov) and cov > 0.0 else None
        else:
            note = '; '.join(filter(None, [note, f'orientation quaternion {_quat_text(quat)} '
                                                  f'is not a rotation (norm {norm:.3g})']))
    if rate is None and yaw is None:
        return Rejected('IMU message without a finite yaw rate or orientation'
                        + (f' ({note})' if note else ''))
    return ImuSample(msg.header.stamp.to_sec(), rate, yaw, yaw_var, note)


def _quat_text(q) -> str:
    return '(' + ', '.join(f'{v:.3g}' for v in q) + ')'


def ground_truth_from_msg(msg, frame: str):
    """nav_msgs/Odometry (in ``frame``, twist in the body frame) -> (stamp, pose, twist)."""
    if msg.header.frame_id.lstrip('/') != frame:
        return Rejected(f'ground truth in frame {msg.header.frame_id!r}, expected {frame!r}')
    p, o, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    values = np.array([p.x, p.y, o.x, o.y, o.z, o.w, tw.linear.x, tw.linear.y, tw.angular.z])
    if not np.all(np.isfinite(values)) or np.linalg.norm(values[2:6]) < 0.5:
        return Rejected('ground truth odometry with NaN/inf or a zero quaternion')
    yaw = yaw_from_quaternion(*values[2:6])
    return (msg.header.stamp.to_sec(), np.array([p.x, p.y, yaw]),
            np.array([tw.linear.x, tw.linear.y, tw.angular.z]))


def stamp_parts(t: float) -> tuple[int, int]:
    """(secs, nsecs) of a stamp in seconds, rounded to the nearest nanosecond.

    rospy.Time.from_sec truncates, which can give 1 ns before the source stamp. Exact for sim
    time stamps (a float holds them to better than 1 ns up to about 10^6 s).
    """
    secs = int(np.floor(t))
    nsecs = int(round((t - secs) * 1e9))
    if nsecs >= 1_000_000_000:
        secs, nsecs = secs + 1, nsecs - 1_000_000_000
    return secs, nsecs


def _cov6(cov3: np.ndarray, big: float = 1e6) -> list[float]:
    """3x3 covariance of (x, y, yaw) into ROS's 6x6 row-major (x y z roll pitch yaw)."""
    full = np.diag([0.0, 0.0, big, big, big, 0.0])
    axes = [0, 1, 5]
    full[np.ix_(axes, axes)] = cov3
    return full.ravel().tolist()


def fill_odometry(msg, estimate, odom_frame: str, base_frame: str, stamp) -> None:
    """nav_msgs/Odometry ``msg`` from an OdomEstimate (``stamp``: the rospy.Time to use)."""
    msg.header.stamp = stamp
    msg.header.frame_id = odom_frame
    msg.child_frame_id = base_frame
    x, y, th = (float(v) for v in estimate.pose)
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = x, y, 0.0
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(th)
    msg.pose.covariance = _cov6(estimate.pose_covariance)
    vx, vy, wz = (float(v) for v in estimate.twist)
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.angular.z = vx, vy, wz
    msg.twist.covariance = _cov6(estimate.twist_covariance)


def fill_transform(tf_msg, estimate, odom_frame: str, base_frame: str, stamp) -> None:
    """geometry_msgs/TransformStamped odom -> base from an OdomEstimate."""
    tf_msg.header.stamp = stamp
    tf_msg.header.frame_id = odom_frame
    tf_msg.child_frame_id = base_frame
    x, y, th = (float(v) for v in estimate.pose)
    tf_msg.transform.translation.x, tf_msg.transform.translation.y = x, y
    tf_msg.transform.translation.z = 0.0
    r = tf_msg.transform.rotation
    r.x, r.y, r.z, r.w = quaternion_from_yaw(th)
