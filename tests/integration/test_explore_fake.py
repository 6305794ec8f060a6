#!/usr/bin/env python3
"""rostest node of explore_fake.test: the explore node against a fake robot and fake SLAM.

The world is two rooms joined by a door (ASCII below, 0.05 m cells); the map shows what lies
within 2 m of every place the robot has been (walls and free space from the truth, no
occlusion). The robot jumps to each goal fake_move_base reports SUCCEEDED.

Run: ``source scripts/env.sh && rostest --text tests/integration/explore_fake.test``
"""
import json
import subprocess
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import Twist
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from omni_common.conversions import grid_to_msg, transform_stamped

RES, REACH, YAW = 0.05, 2.0, 0.3
ROOMS = ["####################",
         "#........#.........#",
         "#........#.........#",
         "#..................#",
         "#........#.........#",
         "####################"]


class FakeRobot:
    def __init__(self):
        truth = np.array([[c == "#" for c in r] for r in ROOMS[::-1]])
        self.truth = np.kron(truth, np.ones((5, 5), dtype=bool))  # 0.25 m per character
        self.known = np.full(self.truth.shape, -1, dtype=np.int8)
        self.pose = np.array([0.6, 0.6, YAW])
        self.lock = threading.Lock()
        self.map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
        self.tf = tf2_ros.TransformBroadcaster()
        rospy.Subscriber("/fake_move_base/goals", String, self.on_goal, queue_size=20)
        self.reveal()
        rospy.Timer(rospy.Duration(0.05), self.publish_tf)
        rospy.Timer(rospy.Duration(1.0), lambda _e: self.publish_map())

    def reveal(self):
        h, w = self.truth.shape
        iy, ix = np.mgrid[0:h, 0:w]
        near = np.hypot((ix + 0.5) * RES - self.pose[0], (iy + 0.5) * RES - self.pose[1]) <= REACH
        self.known[near] = np.where(self.truth[near], 100, 0)

    def on_goal(self, msg):
        g = json.loads(msg.data)
        if g["result"] == "SUCCEEDED":
            with self.lock:
                self.pose = np.array([g["x"], g["y"], np.radians(g["yaw_deg"])])
                self.reveal()

    def publish_tf(self, _event):
        with self.lock:
            pose = self.pose.copy()
        self.tf.sendTransform(transform_stamped(pose, "map", "base_footprint",
                                                rospy.Time.now()))

    def publish_map(self, data=None):
        with self.lock:
            msg = grid_to_msg(self.known if data is None else data, RES, (0.0, 0.0, 0.0), "map",
                              rospy.Time.now())
        self.map_pub.publish(msg)
        return msg


class TestExploreFake(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_explore_fake")
        cls.progress, cls.logs, cls.markers, cls.cmds, cls.goals = {}, [], 0, [], []
        rospy.Subscriber("/explore/progress", String,
                         lambda m: cls.progress.update(json.loads(m.data)), queue_size=10)
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append(m), queue_size=100)
        rospy.Subscriber("/explore/frontiers", MarkerArray, cls.on_markers, queue_size=5)
        rospy.Subscriber("/cmd_vel", Twist, cls.cmds.append, queue_size=10)
        rospy.Subscriber("/fake_move_base/goals", String,
                         lambda m: cls.goals.append(json.loads(m.data)), queue_size=20)
        while rospy.get_time() == 0.0:
            time.sleep(0.05)
        cls.robot = FakeRobot()

    @classmethod
    def on_markers(cls, _msg):
        cls.markers += 1

    def wait(self, what, cond, timeout):
        end = time.monotonic() + timeout
        while not cond():
            self.assertLess(time.monotonic(), end, f"timed out waiting for {what}")
            time.sleep(0.1)

    def test_1_explores_to_completion(self):
        self.wait("a first goal", lambda: self.goals, 30.0)
        bad = grid_to_msg(np.zeros((4, 4), dtype=np.int8), RES, (0, 0, 0), "map",
                          rospy.Time.now())
        bad.data = bad.data[:-3]  # 13 values for 4 x 4 cells
        self.robot.map_pub.publish(bad)
        self.wait("a warning about the bad map",
                  lambda: any("grid dropped" in m.msg and m.level == Log.WARN
                              for m in self.logs), 10.0)
        self.robot.publish_map()
        self.wait("exploration complete", lambda: self.progress.get("state") == "complete",
                  60.0)
        time.sleep(1.0)
        done = [m.msg for m in self.logs if "exploration complete" in m.msg]
        self.assertEqual(len(done), 1, done)
        free = np.count_nonzero(~self.robot.truth) * RES * RES
        self.assertAlmostEqual(self.progress["explored_m2"], free, delta=0.05 * free)
        self.assertIn(f"{self.progress['explored_m2']:.1f} m^2 explored", done[0])
        self.assertTrue(all(abs(g["yaw_deg"] - np.degrees(YAW)) < 0.01 for g in self.goals),
                        self.goals)  # the heading is kept
        self.assertGreater(self.markers, 0)
        self.assertTrue(self.cmds and self.cmds[-1] == Twist(), "no zero cmd_vel at the end")
        names = subprocess.run(["rosnode", "list"], capture_output=True, text=True).stdout
        self.assertIn("/explore", names.split())  # still up, ~progress latched

    def test_2_bad_parameter_names_itself(self):
        res = subprocess.run(["rosrun", "omni_navigation", "explore", "__name:=explore_bad",
                              "_planner_frequency:=0.0"], capture_output=True, text=True,
                             timeout=60)
        self.assertEqual(res.returncode, 1)
        self.assertIn("planner_frequency", res.stdout + res.stderr)

    def test_3_bad_boundary_says_what_it_accepts(self):
        res = subprocess.run(["rosrun", "omni_navigation", "explore", "__name:=explore_bow",
                              "_boundary:=[[0, 0], [1, 1], [1, 0], [0, 1]]"],
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(res.returncode, 1)
        for what in ("~boundary", "at least 3 [x, y] points", "edge 0 crosses edge 2"):
            self.assertIn(what, res.stdout + res.stderr)


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "explore_fake", TestExploreFake, sys.argv)
