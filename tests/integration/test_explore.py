#!/usr/bin/env python3
"""rostest node of explore.test: the robot maps a world by itself; judged on the ground truth.

~world (str): the SDF world; ~spawn ([x, y, yaw]): where the robot started (the map frame's
pose in the world); ~sim_limit [s]: sim time allowed from the first motion to "exploration
complete". Figures (bench/explore.py prints the same): explored_pct >= 95, wall_err_m <= 0.03,
contacts == 0, unknown_speed_excess_mps <= 0.05.

Run: ``source scripts/env.sh && rostest --text tests/integration/explore.test``
"""
import json
import math
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.srv import GetMap
from rosgraph_msgs.msg import Log
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from omni_common.conversions import grid_from_msg
from omni_common.params import from_mapping
from omni_description.geometry import load_geometry
from omni_navigation.dwa import ALIASES, DWAParams
from omni_navigation.local_planner.critics import make_critics
from omni_sim.ground_truth_ros import GroundTruthTrack, UnknownApproach, approach_of_move_base
from omni_sim.map_truth import map_figures

STOPPED = 0.02  # [m/s]


def watch_unknown(track) -> UnknownApproach:
    """The real approach speed to space the local costmap has not seen, against the
    UnknownSpeed critic's limit (built from move_base's DWAPlannerROS parameters)."""
    return approach_of_move_base(track, lambda d: make_critics(
        ["UnknownSpeed"], from_mapping(DWAParams, d, ALIASES))[0].limit)


class TestExplore(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_explore")
        cls.world = rospy.get_param("~world")
        cls.spawn = [float(v) for v in rospy.get_param("~spawn", [0.0, 0.0, 0.0])]
        cls.sim_limit = float(rospy.get_param("~sim_limit", 440.0))
        cls.track = GroundTruthTrack(cls.world)
        cls.approach = watch_unknown(cls.track)
        cls.lock = threading.Lock()
        cls.progress, cls.complete_lines, cls.markers = {}, [], 0
        cls.done_at = None
        rospy.Subscriber("/explore/progress", String, cls.on_progress, queue_size=5)
        rospy.Subscriber("/rosout", Log, cls.on_log, queue_size=50)
        rospy.Subscriber("/explore/frontiers", MarkerArray, cls.on_markers, queue_size=1)

    @classmethod
    def on_progress(cls, msg):
        with cls.lock:
            cls.progress = json.loads(msg.data)
            if cls.progress.get("state") == "complete" and cls.done_at is None:
                cls.done_at = rospy.get_time()

    @classmethod
    def on_log(cls, msg):
        if "exploration complete" in msg.msg:
            with cls.lock:
                cls.complete_lines.append(msg.msg)

    @classmethod
    def on_markers(cls, msg):
        cls.markers += 1

    def test_explore(self):
        wall0 = time.monotonic()
        while self.done_at is None and not rospy.is_shutdown():
            p = self.track.poses()
            moving = p[p[:, 4] > STOPPED, 0]
            if len(moving) and rospy.get_time() - moving[0] > self.sim_limit:
                break
            if time.monotonic() - wall0 > 400.0:
                break
            time.sleep(0.5)
        p = self.track.poses()
        moving = p[p[:, 4] > STOPPED, 0]
        self.assertTrue(len(moving), "the robot never moved")
        self.assertIsNotNone(self.done_at, f"exploration not complete after "
                             f"{rospy.get_time() - moving[0]:.0f} s sim: {self.progress}")
        took = self.done_at - moving[0]
        rospy.sleep(3.0)  # the last map, and the robot at rest
        msg = rospy.ServiceProxy("/dynamic_map", GetMap)().map
        data, res, origin = grid_from_msg(msg)
        outline = load_geometry().outline()
        fig = map_figures(data, res, origin[:2], self.spawn, self.track.walls, self.spawn[:2],
                          float(np.hypot(outline[:, 0], outline[:, 1]).max()))
        fig.update(self.track.figures(since=moving[0]), **self.approach.figures(),
                   time_s=took, wall_s=time.monotonic() - wall0)
        print("EXPLORE", json.dumps({k: v for k, v in fig.items()}), flush=True)
        rospy.loginfo("explore figures: %s", fig)
        self.assertLessEqual(took, self.sim_limit, fig)
        self.assertGreaterEqual(fig["explored_pct"], 95.0, fig)
        self.assertLessEqual(fig["wall_err_m"], 0.03, fig)
        self.assertEqual(fig["contacts"], 0, fig)
        self.assertGreater(fig["min_clearance_m"], 0.0, fig)
        # never faster towards unseen space than the critic allows (0.05 m/s: one control
        # cycle of latency at the costmap's 2 Hz sampling)
        self.assertGreater(fig["unknown_samples"], 50, fig)
        self.assertLessEqual(fig["unknown_speed_excess_mps"], 0.05, fig)
        with self.lock:
            lines = list(self.complete_lines)
        self.assertEqual(len(lines), 1, lines)
        for what in ("m^2 explored in", "s, path", "m ("):
            self.assertIn(what, lines[0])
        speed = self.track.poses()[-20:, 4]  # the last second
        self.assertTrue(np.all(speed < STOPPED), f"robot still moving: {speed.max():.3f} m/s")
        self.assertGreater(self.markers, 0, "no frontier markers")
        self.assertTrue(math.isfinite(fig["path_m"]) and fig["path_m"] > 10.0, fig)


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "explore_maze", TestExplore)
