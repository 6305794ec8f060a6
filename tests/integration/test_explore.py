#!/usr/bin/env python3
"""rostest node of explore.test: the robot maps a world by itself; judged on the ground truth.

~world (str): the SDF world; ~spawn ([x, y, yaw]): where the robot started (the map frame's
pose in the world); ~sim_limit [s]: sim time allowed from the first motion to "exploration
complete". Figures (bench/explore.py prints the same): explored_pct >= 95, wall_err_m <= 0.03,
contacts == 0, unknown_speed_excess_mps <= 0.05.

:class:`ExploreRun` (what a test sees of a run: progress, the "exploration complete" line, the
frontier markers, the ground truth, the map's figures) serves test_explore_boundary.py too.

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
from omni_eval.ground_truth_ros import GroundTruthTrack, UnknownApproach, approach_of_move_base
from omni_eval.world_truth import map_figures
from omni_navigation.dwa import ALIASES, DWAParams
from omni_navigation.local_planner.critics import make_critics

STOPPED = 0.02  # [m/s]


def watch_unknown(track) -> UnknownApproach:
    """The real approach speed to space the local costmap has not seen, against the
    UnknownSpeed critic's limit (built from move_base's DWAPlannerROS parameters)."""
    return approach_of_move_base(track, lambda d: make_critics(
        ["UnknownSpeed"], from_mapping(DWAParams, d, ALIASES))[0].limit)


class ExploreRun:
    """What a test sees of an exploration run (after rospy.init_node): the ground truth track,
    the approach speed to unseen space, /explore/progress, the "exploration complete" lines,
    and the points of every frontier marker published (``frontier_points``, (n, 2) arrays in
    the map frame)."""

    def __init__(self, world: str):
        self.track = GroundTruthTrack(world)
        self.approach = watch_unknown(self.track)
        self.lock = threading.Lock()
        self.progress, self.complete_lines, self.markers = {}, [], 0
        self.frontier_points: list[np.ndarray] = []
        self.done_at = None
        rospy.Subscriber("/explore/progress", String, self.on_progress, queue_size=5)
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=50)
        rospy.Subscriber("/explore/frontiers", MarkerArray, self.on_markers, queue_size=5)

    def on_progress(self, msg):
        with self.lock:
            self.progress = json.loads(msg.data)
            if self.progress.get("state") == "complete" and self.done_at is None:
                self.done_at = rospy.get_time()

    def on_log(self, msg):
        if "exploration complete" in msg.msg:
            with self.lock:
                self.complete_lines.append(msg.msg)

    def on_markers(self, msg):
        pts = [np.array([[p.x, p.y] for p in m.points]).reshape(-1, 2) for m in msg.markers
               if m.ns == "frontiers" or m.ns.startswith("dropped")]
        with self.lock:
            self.markers += 1
            self.frontier_points.extend(pts)

    def moving_since(self) -> float | None:
        """Sim time [s] of the robot's first motion (None: it has not moved)."""
        p = self.track.poses()
        moving = p[p[:, 4] > STOPPED, 0]
        return float(moving[0]) if len(moving) else None

    def wait(self, sim_limit: float, wall_limit: float) -> float:
        """Wait for "complete" on ~progress, at most ``sim_limit`` [s] of sim time from the
        first motion and ``wall_limit`` [s] of wall time; the first motion's sim time."""
        wall0 = time.monotonic()
        while self.done_at is None and not rospy.is_shutdown():
            since = self.moving_since()
            if since is not None and rospy.get_time() - since > sim_limit:
                break
            if time.monotonic() - wall0 > wall_limit:
                break
            time.sleep(0.5)
        since = self.moving_since()
        assert since is not None, "the robot never moved"
        assert self.done_at is not None, (f"exploration not complete after "
                                          f"{rospy.get_time() - since:.0f} s sim: "
                                          f"{self.progress}")
        return since

    def figures(self, spawn, since: float, region=None) -> dict:
        """The map (from /dynamic_map, 3 s after the end) judged on the SDF (map_figures;
        ``region`` a reachable_region to count in), and the run's figures."""
        rospy.sleep(3.0)  # the last map, and the robot at rest
        msg = rospy.ServiceProxy("/dynamic_map", GetMap)().map
        data, res, origin = grid_from_msg(msg)
        fig = map_figures(data, res, origin[:2], spawn, self.track.walls, spawn[:2],
                          robot_radius(), region)
        fig.update(self.track.figures(since=since), **self.approach.figures(),
                   time_s=self.done_at - since)
        return fig

    def assert_stopped(self, test: unittest.TestCase):
        speed = self.track.poses()[-20:, 4]  # the last second
        test.assertTrue(np.all(speed < STOPPED), f"robot still moving: {speed.max():.3f} m/s")

    def assert_one_complete_line(self, test: unittest.TestCase):
        with self.lock:
            lines = list(self.complete_lines)
        test.assertEqual(len(lines), 1, lines)
        for what in ("m^2 explored in", "s, path", "m ("):
            test.assertIn(what, lines[0])


def robot_radius() -> float:
    """[m] the robot outline's farthest point from its centre (the reachable area's margin)."""
    outline = load_geometry().outline()
    return float(np.hypot(outline[:, 0], outline[:, 1]).max())


class TestExplore(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_explore")
        cls.world = rospy.get_param("~world")
        cls.spawn = [float(v) for v in rospy.get_param("~spawn", [0.0, 0.0, 0.0])]
        cls.sim_limit = float(rospy.get_param("~sim_limit", 440.0))
        cls.watch = ExploreRun(cls.world)

    def test_explore(self):
        wall0 = time.monotonic()
        since = self.watch.wait(self.sim_limit, 400.0)
        fig = self.watch.figures(self.spawn, since)
        fig["wall_s"] = time.monotonic() - wall0
        print("EXPLORE", json.dumps(fig), flush=True)
        rospy.loginfo("explore figures: %s", fig)
        self.assertLessEqual(fig["time_s"], self.sim_limit, fig)
        self.assertGreaterEqual(fig["explored_pct"], 95.0, fig)
        self.assertLessEqual(fig["wall_err_m"], 0.03, fig)
        self.assertEqual(fig["contacts"], 0, fig)
        self.assertGreater(fig["min_clearance_m"], 0.0, fig)
        # never faster towards unseen space than the critic allows (0.05 m/s: one control
        # cycle of latency at the costmap's 2 Hz sampling)
        self.assertGreater(fig["unknown_samples"], 50, fig)
        self.assertLessEqual(fig["unknown_speed_excess_mps"], 0.05, fig)
        self.watch.assert_one_complete_line(self)
        self.watch.assert_stopped(self)
        self.assertGreater(self.watch.markers, 0, "no frontier markers")
        self.assertTrue(math.isfinite(fig["path_m"]) and fig["path_m"] > 10.0, fig)


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "explore_maze", TestExplore)
