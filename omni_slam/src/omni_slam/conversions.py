"""ROS messages <-> the core's arrays: laser scans with slam_gmapping's range semantics, and the
poses of a rosbag (the only module of omni_slam that knows message types besides the node
modules; poses, transforms and occupancy grids are :mod:`omni_common.conversions`').

Laser ranges are converted as the slam_gmapping node treats them: NaN and readings below
``range_min`` are dropped (NaN), +inf and readings above ``range_max`` are "no return" (+inf,
which the core drops as GMapping drops readings beyond maxRange, or with ``clear_no_return``
maps as free space up to maxUrange with no endpoint).
"""
from __future__ import annotations

import numpy as np

from omni_common.conversions import pose2d_from_pose, pose2d_from_transform
from omni_common.se2 import compose, wrap_angle


def scan_to_arrays(scan) -> tuple[np.ndarray, np.ndarray]:
    """sensor_msgs/LaserScan -> beam angles [rad] (n,), ranges [m] (n,) with NaN / inf marks."""
    r = np.asarray(scan.ranges, dtype=np.float64)
    angles = scan.angle_min + scan.angle_increment * np.arange(len(r))
    out = r.copy()
    with np.errstate(invalid="ignore"):
        out[np.isnan(r) | (r < scan.range_min)] = np.nan
        out[(r > scan.range_max) | np.isposinf(r)] = np.inf
    return angles, out


def bag_tf_buffer(bag):
    """A tf2 buffer holding every /tf and /tf_static transform of a bag (no master needed).

    The messages are deserialised as tf2_msgs/TFMessage (tf2 warns about the bag's own
    generated classes); old tf/tfMessage recordings have the same layout and checksum.
    """
    from tf2_msgs.msg import TFMessage

    from omni_common.tf_ros import tf_buffer
    buf = tf_buffer(cache_time=1e6, debug=False)
    for topic, raw, _ in bag.read_messages(topics=["/tf", "/tf_static"], raw=True):
        if raw[2] != TFMessage._md5sum:
            continue
        for t in TFMessage().deserialize(raw[1]).transforms:
            if topic == "/tf_static":
                buf.set_transform_static(t, "bag")
            else:
                buf.set_transform(t, "bag")
    return buf


def odom_times(odoms: list) -> np.ndarray:
    """Stamps [s] of nav_msgs/Odometry messages."""
    return np.array([o.header.stamp.to_sec() for o in odoms])


def odom_pose_at(scan, odoms: list, tf_buffer, odom_frame: str, times=None):
    """Laser pose (x, y, yaw) in the odom frame at the scan's stamp, or None if unknown.

    From nav_msgs/Odometry messages (linear interpolation, plus base -> laser from tf_static when
    the bag has it), else from the bag's tf (odom_frame -> scan frame). ``times``: the messages'
    stamps [s] (:func:`odom_times`), to be computed once for all the scans of a bag.
    """
    import rospy
    stamp = scan.header.stamp
    laser_frame = scan.header.frame_id.lstrip("/")  # tf2 rejects tf1's "/frame" names
    if not odoms:
        try:
            t = tf_buffer.lookup_transform(odom_frame.lstrip("/"), laser_frame, stamp)
        except Exception:  # noqa: BLE001 - tf2's lookup errors have no common base in rospy
            return None
        return pose2d_from_transform(t)
    times = odom_times(odoms) if times is None else times
    ts = stamp.to_sec()
    if ts < times[0] or ts > times[-1]:
        return None
    j = int(np.clip(np.searchsorted(times, ts), 1, len(times) - 1))
    a, b = pose2d_from_pose(odoms[j - 1].pose.pose), pose2d_from_pose(odoms[j].pose.pose)
    f = 0.0 if times[j] == times[j - 1] else (ts - times[j - 1]) / (times[j] - times[j - 1])
    dth = wrap_angle(b[2] - a[2])
    base = np.array([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * dth])
    try:
        t = tf_buffer.lookup_transform(odoms[0].child_frame_id.lstrip("/"), laser_frame,
                                       rospy.Time(0))
        offset = pose2d_from_transform(t)
    except Exception:  # noqa: BLE001
        offset = np.zeros(3)
    return compose(base, offset)
