#!/usr/bin/env python3
"""map_server serves a map file cell for cell; map_saver saves it again identically; bad files fail.

Run: ``source scripts/env.sh && rostest --text tests/integration/map_io.test``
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
from nav_msgs.srv import GetMap

from omni_slam.io.map_files import load_map, save_map

# rows top (high y) to bottom; '#' occupied, '.' free, '?' unknown
MAP_ART = """
##########??
#........#??
#..##....#..
#..##....#..
#........#..
####..####??
""".strip().splitlines()
CELL = {"#": 100, ".": 0, "?": -1}
RESOLUTION, ORIGIN = 0.05, (-1.5, 2.25, 0.0)


def art_grid() -> np.ndarray:
    return np.flipud(np.array([[CELL[c] for c in row] for row in MAP_ART], dtype=np.int8))


def node_cmd(name: str, *args: str) -> list[str]:
    path = Path(rospkg.RosPack().get_path("omni_slam")) / "nodes" / name
    return [sys.executable, str(path), *args]


class MapIoNodes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_map_io_nodes")
        cls.tmp = Path(tempfile.mkdtemp(prefix="map_io_test_"))

    def run_node(self, name: str, *args: str, timeout: float = 30.0):
        return subprocess.run(node_cmd(name, *args), capture_output=True, text=True,
                              timeout=timeout)

    def test_serve_and_save_round_trip(self):
        expected = art_grid()
        _, yml = save_map(self.tmp / "room", expected, RESOLUTION, ORIGIN)
        server = subprocess.Popen(node_cmd("map_server", str(yml), "__name:=map_server"))
        try:
            msg = rospy.wait_for_message("/map", OccupancyGrid, timeout=30.0)
            got = np.array(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
            np.testing.assert_array_equal(got, expected, err_msg=f"served map:\n{got}")
            self.assertAlmostEqual(msg.info.resolution, RESOLUTION, places=6)
            self.assertAlmostEqual(msg.info.origin.position.x, ORIGIN[0], places=6)
            self.assertAlmostEqual(msg.info.origin.position.y, ORIGIN[1], places=6)
            self.assertEqual(msg.header.frame_id, "map")
            rospy.wait_for_service("/static_map", timeout=10.0)
            srv = rospy.ServiceProxy("/static_map", GetMap)().map
            self.assertEqual(list(srv.data), list(msg.data))
            saved = self.run_node("map_saver", "-f", str(self.tmp / "saved"))
            self.assertEqual(saved.returncode, 0, saved.stderr)
            self.assertNotIn("overwriting", saved.stdout + saved.stderr)
            again = self.run_node("map_saver", "-f", str(self.tmp / "saved"))
            self.assertEqual(again.returncode, 0, again.stderr)
            for f in ("saved.pgm", "saved.yaml"):    # replacing files is said in the log
                self.assertIn(f"overwriting {self.tmp / f}", again.stdout + again.stderr)
        finally:
            server.terminate()
            server.wait(timeout=10)
        again = load_map(self.tmp / "saved.yaml")
        np.testing.assert_array_equal(again.data, expected, err_msg=f"saved map:\n{again.data}")
        self.assertEqual((self.tmp / "saved.pgm").read_bytes()[-expected.size:],
                         (self.tmp / "room.pgm").read_bytes()[-expected.size:])
        self.assertAlmostEqual(again.resolution, RESOLUTION)
        np.testing.assert_allclose(again.origin, ORIGIN, atol=1e-6)

    def test_saver_refuses_a_missing_directory_at_once(self):
        """No map is published here: map_saver must fail before waiting for one."""
        target = self.tmp / "no" / "such" / "mymap"
        t0 = time.monotonic()
        res = self.run_node("map_saver", "-f", str(target), timeout=20.0)
        self.assertEqual(res.returncode, 1, res.stdout + res.stderr)
        self.assertIn(f"directory {self.tmp / 'no' / 'such'} does not exist", res.stderr)
        self.assertLess(time.monotonic() - t0, 10.0)
        self.assertFalse((self.tmp / "no").exists())

    def assert_fails_naming(self, path: Path):
        t0 = time.monotonic()
        res = self.run_node("map_server", str(path))
        self.assertNotEqual(res.returncode, 0)
        self.assertIn(str(path), res.stderr + res.stdout)
        self.assertLess(time.monotonic() - t0, 30.0)

    def test_missing_file_fails_clearly(self):
        self.assert_fails_naming(self.tmp / "does_not_exist.yaml")

    def test_malformed_yaml_fails_clearly(self):
        bad = self.tmp / "no_resolution.yaml"
        bad.write_text("image: room.pgm\norigin: [0, 0, 0]\nnegate: 0\n"
                       "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
        self.assert_fails_naming(bad)

    def test_missing_image_fails_clearly(self):
        bad = self.tmp / "no_image.yaml"
        bad.write_text("image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                       "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
        self.assert_fails_naming(self.tmp / "nowhere.pgm")


if __name__ == "__main__":
    import rostest
    rostest.rosrun("omni_tests", "map_io_nodes", MapIoNodes)
