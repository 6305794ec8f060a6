#!/usr/bin/env python3
"""Mapping the maze with the tour meets the map figures; map_saver -> map_server round-trips it.

Figures (bench/slam_maze.py prints the same): wall_err_m <= 0.03, wall_seen_pct >= 95,
traj_rmse_m <= 0.05. Then the map is saved with map_saver, served again by map_server under
another name, and compared cell for cell with the /map message map_saver saved.

Run: ``source scripts/env.sh && rostest --text tests/integration/slam_maze.test``
"""
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np
import rospkg
import rospy
from nav_msgs.msg import OccupancyGrid

from omni_common.conversions import grid_from_msg
from omni_eval.map_metrics import map_figures, wall_boxes
from omni_eval.mapping_ros import MappingRecorder

PKG = Path(rospkg.RosPack().get_path("omni_slam"))
TOUR_TIMEOUT = 480.0  # [s] wall
CATCH_UP_TIMEOUT = 180.0  # [s] wall for the node to map the scans of the tour's end


class SlamMaze(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_slam_maze")
        cls.maps = []
        rospy.Subscriber("/map", OccupancyGrid, cls.maps.append)
        cls.rec = MappingRecorder()
        cls.finished = cls.rec.wait_done(TOUR_TIMEOUT)
        cls.done_at = rospy.Time.now()
        # the map of the whole tour: on a loaded machine the node maps seconds behind the scans
        cls.map = cls.rec.map_after(cls.done_at, CATCH_UP_TIMEOUT)

    def test_1_map_figures(self):
        self.assertTrue(self.finished, "the tour did not finish")
        behind = (self.done_at - self.map.header.stamp).to_sec()
        self.assertLessEqual(behind, 0.0, f"the node's map was still {behind:.1f} s of sim time "
                             f"behind the end of the tour {CATCH_UP_TIMEOUT:.0f} s after it")
        data, res, origin = grid_from_msg(self.map)
        fig = map_figures(data, res, origin, wall_boxes(PKG / ".." / "worlds" / "maze.world"))
        fig.update(self.rec.figures())
        print("maze figures:", fig)
        self.assertLessEqual(fig["wall_err_m"], 0.03, fig)
        self.assertGreaterEqual(fig["wall_seen_pct"], 95.0, fig)
        self.assertLessEqual(fig["traj_rmse_m"], 0.05, fig)

    def test_2_saver_server_round_trip(self):
        tmp = Path(tempfile.mkdtemp(prefix="slam_maze_"))
        saver = subprocess.run([sys.executable, str(PKG / "nodes" / "map_saver"), "-f",
                                str(tmp / "maze")], capture_output=True, text=True, timeout=60)
        self.assertEqual(saver.returncode, 0, saver.stderr)
        server = subprocess.Popen([sys.executable, str(PKG / "nodes" / "map_server"),
                                   str(tmp / "maze.yaml"), "map:=/map_copy",
                                   "map_metadata:=/map_copy_metadata",
                                   "static_map:=/map_copy_static", "__name:=map_copy_server"])
        try:
            copy = rospy.wait_for_message("/map_copy", OccupancyGrid, timeout=30.0)
        finally:
            server.terminate()
            server.wait(timeout=10)
        served, res, origin = grid_from_msg(copy)
        matches = [m for m in self.maps if grid_from_msg(m)[0].shape == served.shape
                   and np.array_equal(grid_from_msg(m)[0], served)]
        self.assertTrue(matches, "the served copy equals none of the published maps")
        self.assertAlmostEqual(res, self.maps[-1].info.resolution, places=6)


if __name__ == "__main__":
    import rostest
    rostest.rosrun("omni_tests", "slam_maze", SlamMaze)
