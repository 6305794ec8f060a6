"""omni_slam.io.bagfile_ros.read_rosbag without an Odometry topic: the laser pose from the bag's tf.

The bag (written with the rosbag API) holds /scan in frame ``laser``, /tf odom -> base_link on
a straight path (1 m in x, 0.3 m in y, 0.5 rad of turn, linear in time, so tf2's interpolation
between two samples is exact) and /tf_static base_link -> laser at (0.1, 0, 0, yaw 0). The
expected laser pose is the closed form odom -> base_link composed with the laser offset.
"""
from __future__ import annotations

import re

import numpy as np
import pytest
import rosbag
import rospy
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage

from omni_common.se2 import quaternion_from_yaw
from omni_slam.io.bagfile_ros import read_rosbag
from omni_slam.io.carmen import LogFormatError

T0 = 50.0                     # [s] stamp of the first tf
DURATION = 2.0                # [s] of the path
LASER_X = 0.1                 # [m] laser origin ahead of base_link
TF_STAMPS = T0 + 0.1 * np.arange(21)
SCAN_STAMPS = T0 + 0.05 + 0.1 * np.arange(20)   # between two tf samples each
EARLY_STAMPS = T0 - np.array([0.3, 0.2, 0.1])   # before the first tf: no pose


def base_pose(t: float) -> np.ndarray:
    """odom -> base_link (x, y, yaw) at time t [s]."""
    s = (t - T0) / DURATION
    return np.array([1.0 * s, 0.3 * s, 0.5 * s])


def laser_pose(t: float) -> np.ndarray:
    """odom -> laser at time t, by hand: base pose plus the rotated 0.1 m offset."""
    x, y, yaw = base_pose(t)
    return np.array([x + LASER_X * np.cos(yaw), y + LASER_X * np.sin(yaw), yaw])


def transform(parent: str, child: str, stamp: float, pose) -> TransformStamped:
    t = TransformStamped()
    t.header.frame_id, t.child_frame_id = parent, child
    t.header.stamp = rospy.Time.from_sec(stamp)
    t.transform.translation.x, t.transform.translation.y = float(pose[0]), float(pose[1])
    r = t.transform.rotation
    r.x, r.y, r.z, r.w = quaternion_from_yaw(float(pose[2]))
    return t


def scan(stamp: float, frame: str) -> LaserScan:
    s = LaserScan()
    s.header.stamp, s.header.frame_id = rospy.Time.from_sec(stamp), frame
    s.angle_min, s.angle_increment, s.range_min, s.range_max = -0.5, 0.25, 0.1, 5.0
    s.ranges = [1.0, 2.0, float("inf"), 0.05, 3.0]
    return s


def write_bag(path, slash: str = "", with_tf: bool = True) -> None:
    """Scans (3 early ones first), tf every 0.1 s, tf_static recorded half-way through."""
    odom, base, laser = slash + "odom", slash + "base_link", slash + "laser"
    with rosbag.Bag(str(path), "w") as bag:
        for t in EARLY_STAMPS:
            bag.write("/scan", scan(t, laser), rospy.Time.from_sec(t))
        events = [(t, "tf") for t in TF_STAMPS] + [(t, "scan") for t in SCAN_STAMPS]
        for t, kind in sorted(events):
            stamp = rospy.Time.from_sec(t)
            if kind == "scan":
                bag.write("/scan", scan(t, laser), stamp)
            elif with_tf:
                wheel = transform(base, "wheel", t, (0.1, 0.1, 1.0))  # not on the chain
                bag.write("/tf", TFMessage([transform(odom, base, t, base_pose(t)), wheel]),
                          stamp)
            if with_tf and t == TF_STAMPS[10]:
                bag.write("/tf_static", TFMessage([transform(base, laser, T0, (LASER_X, 0, 0))]),
                          stamp)


@pytest.mark.parametrize("slash", ["", "/"], ids=["frames", "legacy_leading_slash"])
def test_laser_pose_from_tf_without_odometry(tmp_path, slash):
    path = tmp_path / "tf_only.bag"
    write_bag(path, slash)
    readings = read_rosbag(path)
    np.testing.assert_allclose([r.stamp for r in readings], SCAN_STAMPS, atol=1e-9)
    expected = np.array([laser_pose(t) for t in SCAN_STAMPS])
    np.testing.assert_allclose(np.array([r.odom for r in readings]), expected, atol=1e-6)
    assert expected[-1, 2] > 0.45 and expected[-1, 0] > 1.0   # the path turned and moved
    np.testing.assert_allclose(readings[0].angles, [-0.5, -0.25, 0.0, 0.25, 0.5])
    assert np.isposinf(readings[0].ranges[2]) and np.isnan(readings[0].ranges[3])


def test_a_bag_without_odometry_or_tf_is_rejected_naming_the_file(tmp_path):
    path = tmp_path / "scans_only.bag"
    write_bag(path, with_tf=False)
    with pytest.raises(LogFormatError, match=re.escape(f"{path}: no scan with an odometry pose")):
        read_rosbag(path)


def odometry(stamp: float, pose) -> Odometry:
    m = Odometry()
    m.header.stamp, m.header.frame_id, m.child_frame_id = rospy.Time.from_sec(stamp), "odom", \
        "base_link"
    m.pose.pose.position.x, m.pose.pose.position.y = pose[0], pose[1]
    (m.pose.pose.orientation.x, m.pose.pose.orientation.y, m.pose.pose.orientation.z,
     m.pose.pose.orientation.w) = quaternion_from_yaw(pose[2])
    return m


def add_odometry(path, topic: str, offset: float) -> None:
    with rosbag.Bag(str(path), "a") as bag:
        for t in TF_STAMPS:
            p = base_pose(t) + (offset, 0.0, 0.0)
            bag.write(topic, odometry(t, p), rospy.Time.from_sec(t))


def test_the_odometry_topic_is_odom_never_a_guess(tmp_path):
    path = tmp_path / "two.bag"
    write_bag(path)
    add_odometry(path, "/ground_truth/odom", 5.0)
    add_odometry(path, "/wheel_odom", 0.0)
    with pytest.raises(LogFormatError, match="several nav_msgs/Odometry topics "
                                             r"\(/ground_truth/odom, /wheel_odom\)"):
        read_rosbag(path)
    by_name = read_rosbag(path, odom_topic="/wheel_odom")
    expected = np.array([laser_pose(t) for t in SCAN_STAMPS])
    np.testing.assert_allclose(np.array([r.odom for r in by_name]), expected, atol=1e-6)
    path2 = tmp_path / "with_odom.bag"
    write_bag(path2)
    add_odometry(path2, "/ground_truth/odom", 5.0)
    add_odometry(path2, "/odom", 0.0)
    readings = read_rosbag(path2)  # /odom, not the ground truth 5 m away
    np.testing.assert_allclose(np.array([r.odom for r in readings]), expected, atol=1e-6)
