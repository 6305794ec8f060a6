"""ROS messages <-> the core's arrays and dataclasses (the only module of omni_slam that knows
message types besides the node modules).

Laser ranges are converted as the slam_gmapping node treats them: NaN and readings below
``range_min`` are dropped (NaN), +inf and readings above ``range_max`` are "no return" (+inf, which
the core maps as free space up to maxUrange with no endpoint).
"""
from __future__ import annotations

import numpy as np

from omni_common.se2 import compose, quaternion_from_yaw, yaw_from_quaternion


def scan_to_arrays(scan) -> tuple[np.ndarray, np.ndarray]:
    """sensor_msgs/LaserScan -> beam angles [rad] (n,), ranges [m] (n,) with NaN / inf marks."""
    r = np.asarray(scan.ranges, dtype=np.float64)
    angles = scan.angle_min + scan.angle_increment * np.arange(len(r))
    out = r.copy()
    with np.errstate(invalid="ignore"):
        out[np.isnan(r) | (r < scan.range_min)] = np.nan
        out[(r > scan.range_max) | np.isposinf(r)] = np.inf
    return angles, out


def pose_from_transform(t) -> np.ndarray:
    """geometry_msgs/Transform -> (x, y, yaw)."""
    q = t.rotation
    return np.array([t.translation.x, t.translation.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)])


def pose_from_pose_msg(p) -> np.ndarray:
    """geometry_msgs/Pose -> (x, y, yaw)."""
    q = p.orientation
    return np.array([p.position.x, p.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)])


def transform_from_pose(pose, parent: str, child: str, stamp):
    """(x, y, yaw) -> geometry_msgs/TransformStamped parent -> child."""
    from geometry_msgs.msg import TransformStamped
    t = TransformStamped()
    t.header.frame_id, t.header.stamp, t.child_frame_id = parent, stamp, child
    t.transform.translation.x, t.transform.translation.y = float(pose[0]), float(pose[1])
    q = quaternion_from_yaw(float(pose[2]))
    (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
     t.transform.rotation.w) = q
    return t


def grid_to_msg(data: np.ndarray, resolution: float, origin, frame_id: str, stamp):
    """int8 grid (height, width), row 0 at the origin -> nav_msgs/OccupancyGrid."""
    from nav_msgs.msg import OccupancyGrid
    msg = OccupancyGrid()
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    msg.info = map_metadata(data.shape, resolution, origin, stamp)
    msg.data = np.asarray(data, dtype=np.int8).ravel().tolist()
    return msg


def map_metadata(shape, resolution: float, origin, stamp):
    from nav_msgs.msg import MapMetaData
    info = MapMetaData()
    info.map_load_time = stamp
    info.resolution = float(resolution)
    info.height, info.width = int(shape[0]), int(shape[1])
    info.origin.position.x, info.origin.position.y = float(origin[0]), float(origin[1])
    q = quaternion_from_yaw(float(origin[2]))
    (info.origin.orientation.x, info.origin.orientation.y, info.origin.orientation.z,
     info.origin.orientation.w) = q
    return info


def grid_from_msg(msg) -> tuple[np.ndarray, float, tuple]:
    """nav_msgs/OccupancyGrid -> (int8 grid (height, width), resolution, origin (x, y, yaw))."""
    info = msg.info
    data = np.asarray(msg.data, dtype=np.int8).reshape(info.height, info.width)
    return data, float(info.resolution), tuple(pose_from_pose_msg(info.origin))


def bag_tf_buffer(bag):
    """A tf2 buffer holding every /tf and /tf_static transform of a bag (no master needed).

    The messages are deserialised as tf2_msgs/TFMessage (tf2 warns about the bag's own
    generated classes); old tf/tfMessage recordings have the same layout and checksum.
    """
    import rospy
    import tf2_ros
    from tf2_msgs.msg import TFMessage
    buf = tf2_ros.Buffer(cache_time=rospy.Duration(1e6), debug=False)
    for topic, raw, _ in bag.read_messages(topics=["/tf", "/tf_static"], raw=True):
        if raw[2] != TFMessage._md5sum:
            continue
        for t in TFMessage().deserialize(raw[1]).transforms:
            if topic == "/tf_static":
                buf.set_transform_static(t, "bag")
            else:
                buf.set_transform(t, "bag")
    return buf


def odom_pose_at(scan, odoms: list, tf_buffer, odom_frame: str):
    """Laser pose (x, y, yaw) in the odom frame at the scan's stamp, or None if unknown.

    From nav_msgs/Odometry messages (linear interpolation, plus base -> laser from tf_static when
    the bag has it), else from the bag's tf (odom_frame -> scan frame).
    """
    import rospy
    stamp = scan.header.stamp
    laser_frame = scan.header.frame_id.lstrip("/")  # tf2 rejects tf1's "/frame" names
    if not odoms:
        try:
            t = tf_buffer.lookup_transform(odom_frame.lstrip("/"), laser_frame, stamp)
        except Exception:  # noqa: BLE001 - tf2's lookup errors have no common base in rospy
            return None
        return pose_from_transform(t.transform)
    times = np.array([o.header.stamp.to_sec() for o in odoms])
    ts = stamp.to_sec()
    if ts < times[0] or ts > times[-1]:
        return None
    j = int(np.clip(np.searchsorted(times, ts), 1, len(times) - 1))
    a, b = pose_from_pose_msg(odoms[j - 1].pose.pose), pose_from_pose_msg(odoms[j].pose.pose)
    f = 0.0 if times[j] == times[j - 1] else (ts - times[j - 1]) / (times[j] - times[j - 1])
    dth = (b[2] - a[2] + np.pi) % (2 * np.pi) - np.pi
    base = np.array([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * dth])
    try:
        t = tf_buffer.lookup_transform(odoms[0].child_frame_id.lstrip("/"), laser_frame,
                                       rospy.Time(0))
        offset = pose_from_transform(t.transform)
    except Exception:  # noqa: BLE001
        offset = np.zeros(3)
    return compose(base, offset)
