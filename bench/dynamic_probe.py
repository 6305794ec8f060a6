"""bench/dynamic.py's watcher of a patrol among moving objects, in a process that called
rospy.init_node (no bench of its own):

- walkers: ``/omni_sim/actors`` (the simulator's ground truth of the actors' poses, names in
  ``/omni_sim/actor_names``) against ``/ground_truth/odom``: the smallest distance from the robot's
  real outline to a walker's cylinder; ``/omni_sim/actor_contacts`` (pybullet's contact points):
  contact messages and contact episodes (messages more than EPISODE_GAP apart start a new one);
- stale cells (:class:`StaleSampler`): every second of sim time, the latest local and global
  costmap (``<ns>/move_base/<name>/costmap`` and its ``costmap_updates``), placed in the world
  (the map frame is the world's; the odom frame by the ground truth composed with tf's pose of
  the robot's base_footprint in it at the truth's stamp, so odometry drift does not count),
  counted by :func:`omni_eval.stale_cells.stale_cells` (walls from the SDF; the moving objects'
  circles from their ground truth: the walkers' cylinders, and in a fleet the other robots'
  circumscribed circles). bench/dynamic_fleet.py runs one per robot.
"""
from __future__ import annotations

import math
import threading

import numpy as np

from omni_eval.stale_cells import WallDistances, stale_cells

EPISODE_GAP = 0.5      # [s] sim: contact messages further apart are two contacts
COSTMAPS = ("local_costmap", "global_costmap")
BASE_FRAME = "base_footprint"
TF_LAG = 0.1          # [s]
MAP_FRAME = "map"          # = the world frame in the simulator


class GridTracker:
    """One costmap's latest grid, from its full grid and its updates."""

    def __init__(self, name: str, ns: str = ""):
        import rospy
        from map_msgs.msg import OccupancyGridUpdate
        from nav_msgs.msg import OccupancyGrid
        self.name, self.lock = name, threading.Lock()
        self.data = self.resolution = self.origin = self.frame = None
        rospy.Subscriber(f"{ns}/move_base/{name}/costmap", OccupancyGrid, self.on_grid,
                         queue_size=1)
        rospy.Subscriber(f"{ns}/move_base/{name}/costmap_updates", OccupancyGridUpdate,
                         self.on_update, queue_size=5)

    def on_grid(self, msg):
        from omni_common.conversions import grid_from_msg
        data, res, origin = grid_from_msg(msg)
        with self.lock:
            self.data, self.resolution, self.origin = np.array(data), res, origin
            self.frame = msg.header.frame_id

    def on_update(self, msg):
        with self.lock:
            if self.data is None:
                return
            patch = np.asarray(msg.data, dtype=np.int8).reshape(msg.height, msg.width)
            self.data[msg.y:msg.y + msg.height, msg.x:msg.x + msg.width] = patch

    def snapshot(self):
        with self.lock:
            if self.data is None:
                return None
            return self.data.copy(), self.resolution, self.origin, self.frame


class StaleSampler:
    """One robot's local and global costmaps (under ``ns``: '' or /robotK), sampled each sim
    second for stale cells against the walls and ``circles()`` ((k, 3): x, y, radius [m] of
    the moving objects now)."""

    def __init__(self, track, circles, ns: str = "", base_frame: str = BASE_FRAME,
                 tf_buffer=None):
        import rospy
        import tf2_ros
        self.track, self.circles, self.base_frame = track, circles, base_frame
        self.wall_distance = WallDistances(track.walls)
        self.stale = {name: [] for name in COSTMAPS}   # (t, lethal, stale) per sample
        self.worst_stale = {name: None for name in COSTMAPS}
        self.grids = {name: GridTracker(name, ns) for name in COSTMAPS}
        if tf_buffer is None:
            tf_buffer = tf2_ros.Buffer(rospy.Duration(10.0))
            self.tf_listener = tf2_ros.TransformListener(tf_buffer)
        self.tf = tf_buffer
        self.next_sample = None

    def tick(self):
        """Sample the costmaps once per second of sim time (call often)."""
        import rospy
        t = rospy.get_time()
        if self.next_sample is None:
            self.next_sample = math.floor(t) + 1.0
        if t < self.next_sample:
            return
        self.next_sample = math.floor(t) + 1.0
        for name, grid in self.grids.items():
            self._sample(name, grid.snapshot(), t)

    def _sample(self, name, snap, t):
        poses = self.track.poses()
        if snap is None or not len(poses):
            return
        data, res, origin, frame = snap
        # a truth sample TF_LAG old: tf has its time (the latest may be newer than tf's)
        k = int(np.searchsorted(poses[:, 0], poses[-1, 0] - TF_LAG).clip(0, len(poses) - 1))
        frame_in_world = self._frame_in_world(frame, poses[k])
        if frame_in_world is None:
            return
        count = stale_cells(data, res, origin, frame_in_world, self.track.walls,
                            self.circles(), wall_distance=self.wall_distance)
        self.stale[name].append((t, count.lethal, count.stale))
        if count.stale and self.worst_stale[name] is None:
            self.worst_stale[name] = (round(t, 1), count.worst)

    def _frame_in_world(self, frame: str, truth):
        """The costmap frame's pose in the world: the map frame is the world's (the maps are
        drawn in it); another frame (odom) from the ground truth (t, x, y, yaw) composed with
        tf's base frame in that frame at the truth's stamp (None: tf has no such time)."""
        import rospy

        from omni_common.se2 import compose, inverse, yaw_from_quaternion
        if frame == MAP_FRAME:
            return np.zeros(3)
        try:
            tr = self.tf.lookup_transform(frame, self.base_frame,
                                          rospy.Time.from_sec(float(truth[0]))).transform
        except Exception:  # noqa: BLE001 - tf2's lookup errors: no sample this second
            return None
        q = tr.rotation
        base_in_frame = np.array([tr.translation.x, tr.translation.y,
                                  yaw_from_quaternion(q.x, q.y, q.z, q.w)])
        return compose(truth[1:4], inverse(base_in_frame))

    def figures(self) -> dict:
        out = {}
        for name, rows in self.stale.items():
            arr = np.array(rows, dtype=float).reshape(-1, 3)
            out[name] = {
                "samples": len(arr),
                "mean": round(float(arr[:, 2].mean()), 2) if len(arr) else None,
                "max": int(arr[:, 2].max()) if len(arr) else None,
                "samples_with_stale_pct": (round(100.0 * float((arr[:, 2] > 0).mean()), 1)
                                           if len(arr) else None),
                "lethal_mean": round(float(arr[:, 1].mean()), 1) if len(arr) else None,
                "first_stale": self.worst_stale[name]}
        return out


class DynamicProbe:
    """Walker clearance and contacts, and stale costmap cells sampled each sim second."""

    def __init__(self, track, world_path):
        import rospy
        from geometry_msgs.msg import PoseArray
        from std_msgs.msg import String

        from omni_sim.sdf_world import load_world
        self.track, self.lock = track, threading.Lock()
        actors = load_world(world_path).actors
        self.radius = {a.name: a.body_size[0] for a in actors}
        self.names: list[str] = []
        self.walkers = np.zeros((0, 3))       # (x, y, radius) of each actor, latest
        self.min_walker_clearance, self.worst_walker = math.inf, None
        self.contact_msgs, self.episodes, self.last_contact = 0, 0, -math.inf
        self.contact_names: set[str] = set()
        self.sampler = StaleSampler(track, self.walker_circles)
        if actors:
            rospy.Subscriber("/omni_sim/actors", PoseArray, self.on_actors, queue_size=5)
            rospy.Subscriber("/omni_sim/actor_contacts", String, self.on_contacts,
                             queue_size=20)

    def on_actors(self, msg):
        import rospy
        if not self.names:
            self.names = list(rospy.get_param("/omni_sim/actor_names", []))
        xy = np.array([[p.position.x, p.position.y] for p in msg.poses]).reshape(-1, 2)
        radii = np.array([self.radius.get(n, 0.25) for n in self.names[:len(xy)]]
                         + [0.25] * (len(xy) - len(self.names)))
        with self.lock:
            self.walkers = np.column_stack([xy, radii])
        self._walker_clearance(msg.header.stamp.to_sec())

    def _walker_clearance(self, t: float):
        from omni_common.se2 import transform_points
        poses = self.track.poses()
        if not len(poses) or not len(self.walkers):
            return
        pose = poses[-1, 1:4]
        outline = transform_points(pose, self.track.outline)
        d = (np.linalg.norm(outline[:, None, :] - self.walkers[None, :, :2], axis=-1)
             - self.walkers[None, :, 2]).min()
        with self.lock:
            if d < self.min_walker_clearance:
                self.min_walker_clearance = float(d)
                self.worst_walker = (round(t, 2), *(round(float(v), 3) for v in pose))

    def on_contacts(self, msg):
        import rospy
        t = rospy.get_time()
        with self.lock:
            self.contact_msgs += 1
            self.episodes += int(t - self.last_contact > EPISODE_GAP)
            self.last_contact = t
            self.contact_names.update(n for n in msg.data.split(",") if n)

    def walker_circles(self) -> np.ndarray:
        with self.lock:
            return self.walkers.copy()

    def tick(self):
        """Sample the costmaps once per second of sim time (call often)."""
        self.sampler.tick()

    def figures(self) -> dict:
        out = {"walker_contacts": self.episodes, "walker_contact_msgs": self.contact_msgs,
               "walker_contact_names": sorted(self.contact_names),
               "min_walker_clearance_m": (None if math.isinf(self.min_walker_clearance)
                                          else round(self.min_walker_clearance, 3)),
               "worst_walker_pose": self.worst_walker,
               "stale_cells": self.sampler.figures()}
        return out
