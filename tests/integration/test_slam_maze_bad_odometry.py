#!/usr/bin/env python3
"""Mapping the maze on bad wheel odometry: the map meets the wall figures, no wall is folded,
and slam_replay on the run's rosbag gives the same map as the live node did.

The odometry is made bad by omni_odometry's own parameters (slam_maze_bad_odometry.test: slip
1.05, gyro_bias 0.005 rad/s, use_imu_orientation false); the test first checks that it is bad
(odom_rmse_m above 0.3 m against the ground truth), then that the SLAM map is not: placed on
the walls by the rigid motion that fits it best (``aligned_map_figures``), wall_err_m <= 0.03,
wall_far_pct <= 1 (no wall drawn twice or at an angle), wall_seen_pct >= 90, and that motion
within MAX_SHIFT and MAX_TURN_DEG: the map frame is the first scan's odometry pose, which the gyro
bias turns while the robot waits for the first map (replays of one run's bag, starting 0-20
scans later, gave maps turned by up to 2.2 degrees and within 0.009 m of the walls once placed).
The live map is the node's first one stamped at or after the tour's end (a loaded node maps
behind the scans). Then the rosbag the launch file recorded (/scan /tf /tf_static /odom) is
replayed with ``slam_replay --params omni_slam/config/gmapping_omni.yaml --since FIRST --until
STAMP`` (the live node's parameters, seed 0, the scans from the node's first map, stamped with the
first scan it mapped, up to the live map's stamp) and the two maps are
compared cell by cell: at least 90 % of the occupied cells of each lie within 0.1 m of an
occupied cell of the other, and the replayed map meets the wall figures.

Run: ``source scripts/env.sh && rostest --text tests/integration/slam_maze_bad_odometry.test``
"""
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

import numpy as np
import rospkg
import rospy
from nav_msgs.msg import OccupancyGrid
from scipy.spatial import cKDTree
from std_msgs.msg import Float64

from omni_common.conversions import grid_from_msg
from omni_eval.map_metrics import (
    aligned_map_figures,
    map_figures,
    occupied_centres,
    wall_boxes,
)
from omni_eval.mapping_ros import MappingRecorder
from omni_slam.io.map_files import load_map

PKG = Path(rospkg.RosPack().get_path("omni_slam"))
WORLD = PKG / ".." / "worlds" / "maze.world"
TOUR_TIMEOUT = 480.0  # [s] wall
CATCH_UP_TIMEOUT = 180.0  # [s] wall for the node to map the scans of the tour's end
FIRST_MAP_TIMEOUT = 120.0  # [s] wall for the node's first map
# the map frame is the first scan's odometry pose, and the heading drifts with the gyro bias
# (0.29 deg/s) while the robot waits for the first map: the map may be turned by that much
MAX_TURN_DEG = 3.0   # [deg] the map frame's turn from the world's, at most
MAX_SHIFT = 0.1      # [m] its shift, at most


def placement(pose: np.ndarray) -> list:
    """The map frame's offset from the world's, [m, m, deg]."""
    return [round(float(pose[0]), 4), round(float(pose[1]), 4),
            round(float(np.degrees(pose[2])), 3)]


def agreement(a: np.ndarray, b: np.ndarray, radius: float = 0.1) -> float:
    """Share of the points ``a`` within ``radius`` [m] of a point of ``b``."""
    d, _ = cKDTree(b).query(a, distance_upper_bound=radius)
    return float(np.mean(np.isfinite(d)))


class SlamMazeBadOdometry(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_slam_maze_bad_odometry")
        cls.updates = 0  # the live filter's updates: one ~entropy message each
        rospy.Subscriber("/slam_gmapping/entropy", Float64, cls.on_update, queue_size=100)
        # the node's first map is stamped with the first scan it mapped: the replay starts there
        cls.first_map = None
        first = rospy.Subscriber("/map", OccupancyGrid, cls.on_map, queue_size=1)
        cls.rec = MappingRecorder()
        deadline = time.monotonic() + FIRST_MAP_TIMEOUT
        while cls.first_map is None and time.monotonic() < deadline:
            time.sleep(0.2)
        first.unregister()
        cls.finished = cls.rec.wait_done(TOUR_TIMEOUT)
        # the map of the whole tour: on a loaded machine the node maps seconds behind the scans
        cls.done_at = rospy.Time.now()
        msg = cls.rec.map_after(cls.done_at, CATCH_UP_TIMEOUT)
        cls.live, cls.live_stamp = grid_from_msg(msg), msg.header.stamp
        cls.stopped = subprocess.run(["rosnode", "kill", "/record"], capture_output=True,
                                     text=True, timeout=30)
        cls.figures = cls.rec.figures()
        cls.live_updates = cls.updates

    @classmethod
    def on_update(cls, _msg):
        cls.updates += 1

    @classmethod
    def on_map(cls, msg):
        if cls.first_map is None:
            cls.first_map = msg.header.stamp

    def test_1_map_figures_despite_the_odometry(self):
        self.assertTrue(self.finished, "the tour did not finish")
        behind = (self.done_at - self.live_stamp).to_sec()
        self.assertLessEqual(behind, 0.0, f"the node's map was still {behind:.1f} s of sim time "
                             f"behind the end of the tour {CATCH_UP_TIMEOUT:.0f} s after it")
        data, res, origin = self.live
        world = map_figures(data, res, origin, wall_boxes(WORLD))
        fig, placed = aligned_map_figures(data, res, origin, wall_boxes(WORLD))
        fig = {**fig, **self.figures, "updates": self.live_updates,
               "in_the_world_frame": world, "frame_offset": placement(placed)}
        print("maze figures on bad odometry:", fig)
        self.assertGreater(fig["odom_rmse_m"], 0.3, f"the odometry is not bad: {fig}")
        self.assert_map(fig, placed)

    def assert_map(self, fig: dict, placed: np.ndarray):
        """The map in itself (placed on the walls) and its frame's offset from the world's."""
        self.assertLessEqual(fig["wall_err_m"], 0.03, fig)
        self.assertLessEqual(fig["wall_far_pct"], 1.0, fig)
        self.assertGreaterEqual(fig["wall_seen_pct"], 90.0, fig)
        self.assertLessEqual(np.hypot(placed[0], placed[1]), MAX_SHIFT, fig)
        self.assertLessEqual(abs(np.degrees(placed[2])), MAX_TURN_DEG, fig)

    def test_2_replay_of_the_rosbag_gives_the_same_map(self):
        bag = Path(rospy.get_param("/bag"))
        self.assertEqual(self.stopped.returncode, 0, self.stopped.stderr)
        deadline = time.monotonic() + 60.0
        while not bag.exists() and time.monotonic() < deadline:
            time.sleep(0.5)
        self.assertTrue(bag.exists(), f"rosbag record did not close {bag}")
        out = Path(tempfile.mkdtemp(prefix="replay_"))
        since = [] if self.first_map is None else ["--since", f"{self.first_map.to_sec():.9f}"]
        run = subprocess.run([sys.executable, str(PKG / "nodes" / "slam_replay"), str(bag),
                              "--out", str(out), "--params",
                              str(PKG / "config" / "gmapping_omni.yaml"), "--seed", "0",
                              *since, "--until", f"{self.live_stamp.to_sec():.9f}",
                              "--no-progress"], capture_output=True, text=True, timeout=600)
        self.assertEqual(run.returncode, 0, run.stderr)
        replayed = load_map(out / "map.yaml")
        fig, placed = aligned_map_figures(replayed.data, replayed.resolution, replayed.origin,
                                          wall_boxes(WORLD))
        fig["frame_offset"] = placement(placed)
        print("replayed map:", fig, run.stdout.strip(), "; live updates:", self.live_updates)
        self.assert_map(fig, placed)
        live = occupied_centres(*self.live)
        again = occupied_centres(replayed.data, replayed.resolution, replayed.origin)
        shares = agreement(live, again), agreement(again, live)
        print("occupied cells within 0.1 m of the other map's: live %.3f, replay %.3f" % shares)
        self.assertGreaterEqual(min(shares), 0.9, f"{shares}: {run.stdout.strip()}; the live "
                                f"node made {self.live_updates} updates")


if __name__ == "__main__":
    import rostest
    rostest.rosrun("omni_tests", "slam_maze_bad_odometry", SlamMazeBadOdometry)
