"""Rosbags for offline replay: sensor_msgs/LaserScan plus odometry (nav_msgs/Odometry or tf).

Readings are :class:`omni_slam.io.carmen.LaserReading`, as for CARMEN logs. A ROS adapter (rosbag,
the messages): ``slam_replay`` imports it only for a ``.bag`` log.
"""
from __future__ import annotations

from pathlib import Path

import rosbag

from omni_slam.conversions import bag_tf_buffer, odom_pose_at, odom_times, scan_to_arrays
from omni_slam.io.carmen import LaserReading, LogFormatError


def read_rosbag(path, scan_topic: str | None = None, odom_topic: str | None = None,
                odom_frame: str = "odom") -> list[LaserReading]:
    """LaserScans of a bag with the laser pose from nav_msgs/Odometry (plus the static base ->
    laser transform if the bag has one) or, without an odometry topic, from the bag's tf.

    Ranges are converted as the slam_gmapping node converts them (:mod:`omni_slam.conversions`).
    """
    path = Path(path)
    try:
        bag = rosbag.Bag(str(path))
    except (OSError, rosbag.ROSBagException) as e:
        raise LogFormatError(f"{path}: cannot read bag: {e}") from e
    with bag:
        topics = bag.get_type_and_topic_info().topics
        scan_topic = scan_topic or _topic_of(topics, "sensor_msgs/LaserScan", path)
        if odom_topic is None:
            odom_topic = _odometry_topic(topics, path)
        scans = [m for _, m, _ in bag.read_messages(topics=[scan_topic])]
        odom = [m for _, m, _ in bag.read_messages(topics=[odom_topic])] if odom_topic else []
        tf_buffer = bag_tf_buffer(bag)
    if not scans:
        raise LogFormatError(f"{path}: no LaserScan on {scan_topic}")
    out = []
    times = odom_times(odom)
    for scan in scans:
        pose = odom_pose_at(scan, odom, tf_buffer, odom_frame, times)
        if pose is None:
            continue
        angles, ranges = scan_to_arrays(scan)
        out.append(LaserReading(scan.header.stamp.to_sec(), angles, ranges, pose,
                                float(scan.range_max)))
    if not out:
        source = (f"on {odom_topic}" if odom_topic else
                  f"in tf ({odom_frame} -> {scans[0].header.frame_id}; no nav_msgs/Odometry topic)")
        raise LogFormatError(f"{path}: no scan with an odometry pose {source}")
    return out


def _odometry_topic(topics: dict, path: Path) -> str | None:
    """The bag's odometry topic: /odom if there, else the only nav_msgs/Odometry one, else None.

    Several without /odom (e.g. /ground_truth/odom next to /wheel_odom) is an error: which one is
    the robot's odometry cannot be guessed, and a ground truth must never be taken for it.
    """
    odoms = sorted(t for t, i in topics.items() if i.msg_type == "nav_msgs/Odometry")
    if "/odom" in odoms:
        return "/odom"
    if len(odoms) > 1:
        raise LogFormatError(f"{path}: several nav_msgs/Odometry topics ({', '.join(odoms)}): "
                             "name the odometry with --odom-topic")
    return odoms[0] if odoms else None


def _topic_of(topics: dict, msg_type: str, path: Path) -> str:
    found = [t for t, info in topics.items() if info.msg_type == msg_type]
    if not found:
        raise LogFormatError(f"{path}: no {msg_type} topic")
    return found[0]
