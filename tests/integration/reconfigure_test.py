#!/usr/bin/env python3
"""dynamic_reconfigure on the running stack, through ROS's own tool (``rosrun
dynamic_reconfigure dynparam``), as a user would:

- goal 1 along the corridor at the profile's speed (0.5 m/s): the robot's ground-truth speed
  peaks above 0.3 m/s;
- ``dynparam set /move_base/DWAPlannerROS "{max_vel_x: S, max_vel_trans: S}"`` (S = ~slow_speed)
  then goal 2 back: the speed (a 0.5 s moving average) stays below S + 0.03 m/s and reaches
  0.6 S; ``dynparam get`` shows S;
- ``sim_time: 0`` is refused (the planner needs > 0): ``dynparam get`` still shows the old value;
- the global costmap's inflation layer takes ``inflation_radius: 0.2``: fewer inflated cells in
  the costmap as a subscriber sees it (the full grid, then the costmap_updates applied);
- ``dynparam list`` shows ROS's servers: /amcl, /move_base, /move_base/DWAPlannerROS, each
  costmap and its layers;
- ``rosrun map_server map_server MAP _frame_idd:=map`` warns about ~frame_idd by name, suggesting
  ~frame_id.
"""
import math
import subprocess
import threading
import unittest

import actionlib
import numpy as np
import rospy
import rostest
import yaml
from actionlib_msgs.msg import GoalStatus
from goals import goal_msg
from map_msgs.msg import OccupancyGridUpdate
from move_base_msgs.msg import MoveBaseAction
from nav_msgs.msg import OccupancyGrid, Odometry

from omni_common.conversions import with_update

DWA = "/move_base/DWAPlannerROS"


def dynparam(*args, timeout=30.0) -> str:
    out = subprocess.run(["rosrun", "dynamic_reconfigure", "dynparam", *args],
                         capture_output=True, text=True, timeout=timeout)
    assert out.returncode == 0, f"dynparam {' '.join(args)}: {out.stderr}"
    return out.stdout


class ReconfigureTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("reconfigure_test")
        cls.goals = rospy.get_param("~goals")
        cls.slow = float(rospy.get_param("~slow_speed"))
        cls.lock = threading.Lock()
        cls.speeds = []  # (t [s sim], ground-truth translational speed [m/s])
        cls.costmap = None
        rospy.Subscriber("/ground_truth/odom", Odometry, cls.on_truth, queue_size=50)
        rospy.Subscriber("/move_base/global_costmap/costmap", OccupancyGrid, cls.on_costmap,
                         queue_size=1)
        rospy.Subscriber("/move_base/global_costmap/costmap_updates", OccupancyGridUpdate,
                         cls.on_costmap_update, queue_size=10)
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(60.0)), "no move_base action server"
        rospy.sleep(3.0)  # AMCL settles, the costmaps fill

    @classmethod
    def on_truth(cls, msg):
        t = msg.twist.twist
        with cls.lock:
            cls.speeds.append((msg.header.stamp.to_sec(), math.hypot(t.linear.x, t.linear.y)))

    @classmethod
    def on_costmap(cls, msg):
        with cls.lock:
            cls.costmap = msg

    @classmethod
    def on_costmap_update(cls, msg):
        """The changed cells, applied to the last full grid (as rviz does)."""
        with cls.lock:
            if cls.costmap is not None:
                cls.costmap = with_update(cls.costmap, msg)

    def drive(self, x, y, yaw):
        """Run one goal; the 0.5 s moving averages of the speed while it ran."""
        with self.lock:
            self.speeds.clear()
        self.client.send_goal(goal_msg(x, y, yaw))
        self.client.wait_for_result(rospy.Duration(90.0))
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED,
                         self.client.get_goal_status_text())
        with self.lock:
            t, v = np.array(self.speeds).T
        n = max(1, int(round(0.5 / np.median(np.diff(t)))))
        return np.convolve(v, np.ones(n) / n, mode="valid")

    def get(self, server):
        return yaml.safe_load(dynparam("get", server))

    def test_1_max_speed_follows(self):
        fast = self.drive(*self.goals[0])
        rospy.loginfo("reconfigure_test: peak speed %.3f m/s at the profile's limits", fast.max())
        self.assertGreater(fast.max(), 0.3)
        dynparam("set", DWA, f"{{max_vel_x: {self.slow}, max_vel_trans: {self.slow}}}")
        cfg = self.get(DWA)
        self.assertAlmostEqual(cfg["max_vel_x"], self.slow)
        self.assertAlmostEqual(cfg["max_vel_trans"], self.slow)
        slow = self.drive(*self.goals[1])
        rospy.loginfo("reconfigure_test: peak speed %.3f m/s after dynparam set %.2f",
                      slow.max(), self.slow)
        self.assertLess(slow.max(), self.slow + 0.03)
        self.assertGreater(slow.max(), 0.6 * self.slow)

    def test_2_bad_value_refused(self):
        before = self.get(DWA)["sim_time"]
        dynparam("set", DWA, "sim_time", "0.0")
        self.assertAlmostEqual(self.get(DWA)["sim_time"], before)

    def test_3_layer_takes_effect(self):
        def inflated():
            rospy.sleep(2.5)  # > one update and one publish period (5 Hz, 1 Hz)
            with self.lock:
                data = np.asarray(self.costmap.data, dtype=np.int8)
            return int(np.count_nonzero((data > 0) & (data < 99)))
        wide = inflated()
        dynparam("set", "/move_base/global_costmap/inflation_layer", "inflation_radius", "0.2")
        narrow = inflated()
        rospy.loginfo("reconfigure_test: inflated cells %d -> %d", wide, narrow)
        self.assertLess(narrow, 0.7 * wide)

    def test_4_servers_listed(self):
        names = set(dynparam("list").split())
        for name in ("/amcl", "/move_base", DWA, "/move_base/global_costmap",
                     "/move_base/global_costmap/static_layer",
                     "/move_base/global_costmap/obstacle_layer",
                     "/move_base/global_costmap/inflation_layer", "/move_base/local_costmap",
                     "/move_base/local_costmap/obstacle_layer",
                     "/move_base/local_costmap/inflation_layer"):
            self.assertIn(name, names)

    def test_5_unknown_parameter_warned(self):
        proc = subprocess.Popen(["rosrun", "map_server", "map_server", rospy.get_param("~map"),
                                 "__name:=typo_map_server", "_frame_idd:=map", "map:=/typo_map",
                                 "map_metadata:=/typo_map_metadata",
                                 "static_map:=/typo_static_map"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # read until the warning is out (a fresh node on a loaded machine can take longer to
        # start than a fixed wait: a 5 s sleep once ended it before it had warned)
        lines, warned = [], threading.Event()

        def read():
            for line in proc.stdout:
                lines.append(line)
                if "did you mean /typo_map_server/frame_id?" in line:
                    warned.set()
        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        warned.wait(timeout=60.0)
        proc.terminate()
        proc.wait(timeout=20.0)
        reader.join(timeout=5.0)
        out = "".join(lines)
        self.assertIn("unknown parameter /typo_map_server/frame_idd ignored", out)
        self.assertIn("did you mean /typo_map_server/frame_id?", out)


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "reconfigure", ReconfigureTest)
