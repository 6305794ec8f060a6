"""nav_report's adapter: a bag (rosbag's Python API) into the core's streams.

Topics (each optional; what is missing is left out of the report):
- ``/odom`` (nav_msgs/Odometry): path and speed (``--odom`` another, e.g. /ground_truth/odom);
- ``/scan`` (sensor_msgs/LaserScan): distance to the nearest obstacle;
- ``/move_base/goal`` (move_base_msgs/MoveBaseActionGoal), ``/move_base/result``
  (MoveBaseActionResult), ``/move_base/status`` (actionlib_msgs/GoalStatusArray): the goals;
- ``/move_base/recovery_status`` (move_base_msgs/RecoveryStatus): the recoveries;
- ``/rosout`` (rosgraph_msgs/Log): move_base's recovery log lines, when the bag has no
  recovery_status (ROS's move_base before navigation 1.16 does not publish it).
Messages are read by topic name and field, not by type, so a bag recorded by any stack reads.
"""
from __future__ import annotations

import numpy as np

from omni_navigation.nav_report.analysis import (
    Goal,
    Odometry,
    Recovery,
    Scans,
    goals_from_events,
    min_valid_range,
    recoveries_from_log,
)

DEFAULT_TOPICS = {"odom": "/odom", "scan": "/scan", "goal": "/move_base/goal",
                  "result": "/move_base/result", "status": "/move_base/status",
                  "recovery": "/move_base/recovery_status", "log": "/rosout"}


def _stamp(msg, t_bag) -> float:
    header = getattr(msg, "header", None)
    t = header.stamp.to_sec() if header is not None else 0.0
    return t if t > 0.0 else t_bag.to_sec()


def read_bag(path: str, topics: dict | None = None):
    """(Odometry, Scans, goals, recoveries, log recoveries) of the bag at ``path``."""
    import rosbag
    names = {**DEFAULT_TOPICS, **(topics or {})}
    by_topic = {v: k for k, v in names.items()}
    odom, scans, sent, results, statuses, recs, log = [], [], [], [], [], [], []
    with rosbag.Bag(path) as bag:
        for topic, msg, t_bag in bag.read_messages(topics=list(by_topic)):
            kind, t = by_topic[topic], _stamp(msg, t_bag)
            if kind == "odom":
                p, v = msg.pose.pose.position, msg.twist.twist.linear
                odom.append((t, p.x, p.y, v.x, v.y))
            elif kind == "scan":
                scans.append((t, min_valid_range(msg.ranges, msg.range_min, msg.range_max)))
            elif kind == "goal":
                p = msg.goal.target_pose.pose.position
                sent.append((t, msg.goal_id.id, (p.x, p.y)))
            elif kind == "result":
                results.append((t, msg.status.goal_id.id, msg.status.status, msg.status.text))
            elif kind == "status":
                statuses += [(t, s.goal_id.id, s.status) for s in msg.status_list]
            elif kind == "recovery":
                recs.append(Recovery(t_bag.to_sec(), msg.recovery_behavior_name,
                                     "recovery_status"))
            elif kind == "log":
                log.append((_stamp(msg, t_bag), msg.name, msg.msg))
    o = np.array(odom, dtype=float).reshape(-1, 5)
    s = np.array(scans, dtype=float).reshape(-1, 2)
    goals: list[Goal] = goals_from_events(sent, results, statuses)
    return (Odometry(o[:, 0], o[:, 1:3], o[:, 3:5]), Scans(s[:, 0], s[:, 1]), goals, recs,
            recoveries_from_log(log))
