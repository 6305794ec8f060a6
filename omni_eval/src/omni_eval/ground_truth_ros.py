"""The path the simulated robot really drove, and its contacts with the walls (a ROS adapter for
benchmarks, tests and the demo, in a process that called rospy.init_node).

Subscribes ``/ground_truth/odom`` (nav_msgs/Odometry, world frame) and keeps every ``every``-th
pose (20 Hz of the simulator's 100 Hz): the path, its length, the smallest distance from the
robot's real outline (``omni_description.geometry.load_geometry().outline()``) to the world's
walls (:func:`omni_sim.sdf_world.outline_clearance`), and the contacts: how many times that
distance fell to 0 (a contact that lasts counts once).
"""
from __future__ import annotations

import math
import threading
import time

import numpy as np
import rospy
from nav_msgs.msg import Odometry
from scipy.ndimage import distance_transform_edt

from omni_common.conversions import (
    OccupancyGridArray,
    grid_from_msg,
    pose2d_from_pose,
    pose2d_from_transform,
)
from omni_common.grid import GridGeometry
from omni_common.se2 import transform_points
from omni_common.tf_ros import tf_listener
from omni_description.geometry import load_geometry
from omni_sim.sdf_world import load_world, outline_clearance, world_footprints


class GroundTruthTrack:
    def __init__(self, world, every: int = 5, topic: str = "/ground_truth/odom"):
        self.walls = world_footprints(load_world(world))
        self.outline = load_geometry().outline()
        self.every = every
        self.lock = threading.RLock()
        self.path: list = []  # (t [s], x [m], y [m], yaw [rad], speed [m/s])
        self.min_clearance, self.worst = math.inf, None
        self.contacts, self.touching = 0, False
        self.n = 0
        self.sub = rospy.Subscriber(topic, Odometry, self.on_odom, queue_size=50)

    def on_odom(self, msg):
        self.n += 1
        if self.n % self.every:
            return
        pose = pose2d_from_pose(msg.pose.pose)
        t = msg.twist.twist.linear
        clearance = outline_clearance(self.walls, self.outline, pose)
        with self.lock:
            self.path.append((msg.header.stamp.to_sec(), *pose, math.hypot(t.x, t.y)))
            if clearance < self.min_clearance:
                self.min_clearance, self.worst = clearance, tuple(round(v, 3) for v in pose)
            touching = clearance <= 0.0
            self.contacts += int(touching and not self.touching)
            self.touching = touching

    def poses(self) -> np.ndarray:
        """(n, 5) t, x, y, yaw, speed of the kept samples."""
        with self.lock:
            return np.array(self.path).reshape(-1, 5)

    def length(self, since: float = -math.inf) -> float:
        """Path length [m] driven since sim time ``since``."""
        p = self.poses()
        xy = p[p[:, 0] >= since, 1:3]
        return float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) if len(xy) > 1 else 0.0

    def figures(self, since: float = -math.inf) -> dict:
        with self.lock:
            return {"path_m": self.length(since), "contacts": self.contacts,
                    "min_clearance_m": self.min_clearance, "min_clearance_at": self.worst}


class UnknownApproach:
    """How fast the robot really drove towards space its local costmap had not seen.

    At each ``topic`` message (a costmap published as nav_msgs/OccupancyGrid, e.g.
    ``/move_base/local_costmap/costmap``, tracking unknown space) the robot's pose in the
    costmap's frame (tf, at the message's stamp) gives the gap from its circumscribed circle
    (``radius`` [m]) to the nearest unknown cell, and the ground truth ``track`` gives its
    velocity, turned into that frame: the component towards that cell is the approach speed.
    ``limit(gap)`` [m/s] is the speed allowed at a gap; ``figures()`` reports the largest
    excess of the approach speed over it (<= 0: never faster than allowed) and the fastest
    approach within ``near`` [m] of unknown space.
    """

    def __init__(self, topic: str, track: GroundTruthTrack, radius: float, limit, base_frame:
                 str = "base_footprint", near: float = 0.3):
        self.track, self.radius, self.limit, self.near = track, radius, limit, near
        self.base_frame = base_frame
        self.tf, self.listener = tf_listener(20.0)
        self.samples: list = []  # (gap [m], approach speed [m/s])
        self.sub = rospy.Subscriber(topic, OccupancyGridArray, self.on_costmap, queue_size=2)

    def on_costmap(self, msg):
        try:
            data, res, origin = grid_from_msg(msg)
            t = self.tf.lookup_transform(msg.header.frame_id, self.base_frame, msg.header.stamp,
                                         rospy.Duration(0.5))
        except Exception:  # noqa: BLE001 - no transform (yet) or a bad grid: skip this one
            return
        unknown = data < 0
        if not unknown.any():
            return
        pose = pose2d_from_transform(t)
        geometry = GridGeometry(origin[0], origin[1], res, data.shape[1], data.shape[0])
        ix, iy = geometry.world_to_cell(pose[0], pose[1])
        if not geometry.contains(ix, iy):
            return
        mx, my = int(ix), int(iy)
        dist, (iy, ix) = distance_transform_edt(~unknown, return_indices=True)
        toward = np.array([ix[my, mx] - mx, iy[my, mx] - my], dtype=float)
        gap = max(float(dist[my, mx]) * res - self.radius, 0.0)
        truth = self.track.poses()
        if not len(truth) or np.hypot(*toward) == 0.0:
            return
        k = int(np.argmin(np.abs(truth[:, 0] - msg.header.stamp.to_sec())))
        _, _, _, yaw_w, _ = truth[k]
        vel = self._world_velocity(truth, k)
        turn = pose[2] - yaw_w  # world -> costmap frame
        v = transform_points((0.0, 0.0, turn), vel)
        self.samples.append((gap, float(v @ toward / np.hypot(*toward))))

    @staticmethod
    def _world_velocity(truth: np.ndarray, k: int) -> np.ndarray:
        a, b = max(k - 1, 0), min(k + 1, len(truth) - 1)
        dt = truth[b, 0] - truth[a, 0]
        return (truth[b, 1:3] - truth[a, 1:3]) / dt if dt > 0 else np.zeros(2)

    def figures(self) -> dict:
        s = np.array(self.samples).reshape(-1, 2)
        if not len(s):
            return {"unknown_samples": 0}
        excess = s[:, 1] - np.array([self.limit(g) for g in s[:, 0]])
        near = s[s[:, 0] <= self.near, 1]
        return {"unknown_samples": int(len(s)), "unknown_speed_excess_mps": float(excess.max()),
                "approach_near_unknown_mps": float(near.max()) if len(near) else 0.0}


def approach_of_move_base(track: GroundTruthTrack, limit_of, move_base: str = "/move_base",
                          timeout: float = 60.0) -> UnknownApproach:
    """An :class:`UnknownApproach` on move_base's local costmap, once move_base's parameters
    are on the server (at most ``timeout`` [s] of wall time): the circumscribed radius from its
    local costmap's footprint, the limit from ``limit_of(dwa)`` (``dwa``: the
    ``DWAPlannerROS`` parameter dict; it returns the speed allowed at a gap)."""
    deadline = time.monotonic() + timeout
    while not rospy.has_param(f"{move_base}/local_costmap/footprint"):
        if time.monotonic() > deadline:
            raise RuntimeError(f"{move_base}'s parameters never came ({timeout:.0f} s)")
        time.sleep(0.5)
    # here, not at the top: GroundTruthTrack's users (the demo, whole_job) need no navigation code
    from omni_navigation.costmap.footprint import parse_footprint
    # a list, or its string form once the costmap's dynamic_reconfigure server has written
    # its config back (costmap_2d's footprint is a str parameter): which one depends on timing
    fp = parse_footprint(rospy.get_param(f"{move_base}/local_costmap/footprint"))
    return UnknownApproach(f"{move_base}/local_costmap/costmap", track,
                           float(np.hypot(fp[:, 0], fp[:, 1]).max()),
                           limit_of(rospy.get_param(f"{move_base}/DWAPlannerROS")))
