"""Watch a mapping run on a live ROS graph: ground truth vs the SLAM pose, CPU of slam_gmapping.

Used by bench/slam_maze.py and tests/integration/test_slam_maze.py, in a process that has called
rospy.init_node. The SLAM pose is tf ``map -> base_footprint`` at the ground truth's stamps (map
frame = world frame when the robot starts at the world origin, as the maze spawn does). The same
lookup of ``odom -> base_footprint`` gives the baseline: how far the odometry alone is off
(``odom_rmse_m``; the odom frame starts at the spawn too).
"""
from __future__ import annotations

import threading
import time
import xmlrpc.client

import numpy as np
import rosgraph
import rosnode
import rospy
from nav_msgs.msg import Odometry
from nav_msgs.srv import GetMap
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Bool

from omni_common.tf_ros import tf_listener
from omni_eval.procs import cpu_seconds
from omni_eval.trajectory_metrics import trajectory_rmse


class MappingRecorder:
    def __init__(self, base_frame: str = "base_footprint", map_frame: str = "map",
                 period: float = 0.5, node: str = "/slam_gmapping"):
        self.base_frame, self.map_frame = base_frame, map_frame
        self.period, self.node = period, node
        self.buffer, self.listener = tf_listener(60.0)
        self.lock = threading.Lock()
        self.truth: list = []
        self.pairs: list = []     # (truth x, y, estimate x, y)
        self.odom_pairs: list = []  # (truth x, y, odometry x, y)
        self.scans = 0
        self.done = False
        self.last_sample = -np.inf
        self.cpu0 = None
        rospy.Subscriber("/ground_truth/odom", Odometry, self.on_truth, queue_size=50)
        rospy.Subscriber("/scan", LaserScan, self.on_scan, queue_size=50)
        rospy.Subscriber("/tour/done", Bool, self.on_done, queue_size=1)

    def on_scan(self, _msg) -> None:
        self.scans += 1
        if self.cpu0 is None:
            self.cpu0 = self.cpu_seconds()

    def on_done(self, msg) -> None:
        self.done = self.done or bool(msg.data)

    def on_truth(self, msg) -> None:
        t = msg.header.stamp.to_sec()
        with self.lock:
            self.truth.append((t, msg.pose.pose.position.x, msg.pose.pose.position.y))
        if t - self.last_sample < self.period:
            return
        try:
            tf = self.buffer.lookup_transform(self.map_frame, self.base_frame, msg.header.stamp,
                                              rospy.Duration(0.0))
        except Exception:  # noqa: BLE001 - tf not (yet) available at this stamp: skip it
            return
        self.last_sample = t
        tr = tf.transform.translation
        truth = (msg.pose.pose.position.x, msg.pose.pose.position.y)
        with self.lock:
            self.pairs.append((*truth, tr.x, tr.y))
        try:
            odom = self.buffer.lookup_transform("odom", self.base_frame, msg.header.stamp,
                                                rospy.Duration(0.0)).transform.translation
        except Exception:  # noqa: BLE001 - same as above
            return
        with self.lock:
            self.odom_pairs.append((*truth, odom.x, odom.y))

    def wait_done(self, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not self.done and time.monotonic() < deadline:
            time.sleep(0.5)
        return self.done

    @staticmethod
    def map_after(stamp, timeout: float, service: str = "/dynamic_map"):
        """The SLAM node's latest map (nav_msgs/OccupancyGrid) once it is stamped at or after
        ``stamp`` (a busy node maps seconds behind its scans), or when ``timeout`` [s, wall]
        has passed."""
        get_map = rospy.ServiceProxy(service, GetMap)
        deadline = time.monotonic() + timeout
        msg = get_map().map
        while msg.header.stamp < stamp and time.monotonic() < deadline:
            time.sleep(1.0)
            msg = get_map().map
        return msg

    def cpu_seconds(self) -> float | None:
        """User + system CPU [s] of the SLAM node's process (it must run on this machine)."""
        try:
            uri = rosnode.get_api_uri(rosgraph.Master("/mapping_eval"), self.node)
            pid = xmlrpc.client.ServerProxy(uri).getPid("/mapping_eval")[2]
            return cpu_seconds(pid)
        except Exception:  # noqa: BLE001 - node gone or not local: no figure
            return None

    def figures(self) -> dict:
        with self.lock:
            pairs = np.array(self.pairs)
            odom_pairs = np.array(self.odom_pairs)
        cpu = self.cpu_seconds()
        out = {"scans": self.scans, "traj_samples": int(len(pairs))}
        if len(pairs):
            err = np.hypot(pairs[:, 2] - pairs[:, 0], pairs[:, 3] - pairs[:, 1])
            out["traj_rmse_m"] = trajectory_rmse(pairs[:, 2:], pairs[:, :2])
            out["traj_err_p50_m"] = float(np.median(err))
            out["traj_err_max_m"] = float(err.max())
            out["traj_err_last_m"] = float(err[-1])
            out["traj_err_mean_xy_m"] = [float(v) for v in (pairs[:, 2:] - pairs[:, :2]).mean(0)]
        if len(odom_pairs):
            out["odom_rmse_m"] = trajectory_rmse(odom_pairs[:, 2:], odom_pairs[:, :2])
        if cpu is not None and self.cpu0 is not None and self.scans:
            out["cpu_ms_per_scan"] = 1000.0 * (cpu - self.cpu0) / self.scans
        return out
