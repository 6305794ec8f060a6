#!/usr/bin/env python3
"""The real stack's commands on the simulator, in the order a ROS user runs them:

1. gmapping (real_stack/gmapping.launch, started by the .test) maps while the tour drives;
2. ``rosrun map_server map_saver -f DIR/map`` writes DIR/map.pgm and DIR/map.yaml: its occupied
   cells lie within 0.05 m (mean) of the true walls, and it holds at least 150 of them;
3. slam_gmapping is stopped (``rosnode kill``) and ``roslaunch real_stack/navigation.launch
   map_file:=DIR/map.yaml`` starts map_server, amcl (initial pose: where the SLAM had the robot)
   and move_base;
4. AMCL's pose is within 0.15 m of the truth, and a goal sent to move_base ends SUCCEEDED with
   the robot (ground truth) within 0.15 m of it.
The SLAM's map frame is where the robot started (~spawn in the world frame, yaw 0): world
coordinates are map coordinates plus the spawn.
"""
import math
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import unittest
from pathlib import Path

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseWithCovarianceStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry
from std_msgs.msg import Bool

from omni_common.conversions import pose2d_from_transform
from omni_eval.map_metrics import map_figures, wall_boxes
from omni_slam.io.map_files import load_map

TOUR_TIMEOUT = 120.0  # [s]


class RealStackTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("real_stack_test")
        cls.spawn = np.array(rospy.get_param("~spawn"), dtype=float)
        cls.goal = rospy.get_param("~goal")
        cls.dir = Path(tempfile.mkdtemp(prefix="real_stack_"))
        cls.lock = threading.Lock()
        cls.truth = cls.amcl = None
        cls.done = False
        cls.nav = None
        cls.tf = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf)
        rospy.Subscriber("/ground_truth/odom", Odometry, cls.on_truth, queue_size=5)
        rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, cls.on_amcl, queue_size=5)
        rospy.Subscriber("/tour/done", Bool, cls.on_done, queue_size=1)

    @classmethod
    def tearDownClass(cls):
        if cls.nav is not None and cls.nav.poll() is None:
            cls.nav.send_signal(signal.SIGINT)
            try:
                cls.nav.wait(timeout=30.0)
            except subprocess.TimeoutExpired:
                os.killpg(cls.nav.pid, signal.SIGKILL)
        shutil.rmtree(cls.dir, ignore_errors=True)

    @classmethod
    def on_truth(cls, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        with cls.lock:
            cls.truth = (p.x, p.y, 2.0 * math.atan2(q.z, q.w))

    @classmethod
    def on_amcl(cls, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        with cls.lock:
            cls.amcl = (p.x, p.y, 2.0 * math.atan2(q.z, q.w))

    @classmethod
    def on_done(cls, msg):
        cls.done = cls.done or msg.data

    def to_world(self, x, y):
        return x + self.spawn[0], y + self.spawn[1]

    def test_1_map_and_save(self):
        end = rospy.Time.now() + rospy.Duration(TOUR_TIMEOUT)
        while not self.done and rospy.Time.now() < end:
            rospy.sleep(0.5)
        self.assertTrue(self.done, "the tour did not finish")
        rospy.sleep(3.0)  # the SLAM's next map (map_update_interval)
        saver = subprocess.run(["rosrun", "map_server", "map_saver", "-f", str(self.dir / "map")],
                               capture_output=True, text=True, timeout=60.0)
        self.assertEqual(saver.returncode, 0, saver.stderr)
        m = load_map(self.dir / "map.yaml")
        walls = wall_boxes(rospy.get_param("~world"))
        origin = (m.origin[0] + self.spawn[0], m.origin[1] + self.spawn[1])
        fig = map_figures(m.data, m.resolution, origin, walls)
        rospy.loginfo("real_stack_test: saved map %d x %d: %s", m.width, m.height, fig)
        self.assertLessEqual(fig["wall_err_m"], 0.05, fig)
        self.assertGreaterEqual(fig["occupied_cells"], 150, fig)

    def test_2_navigate_on_the_saved_map(self):
        self.assertTrue((self.dir / "map.yaml").exists(), "no saved map")
        tf = self.tf.lookup_transform("map", "base_footprint", rospy.Time(0), rospy.Duration(5.0))
        x, y, yaw = pose2d_from_transform(tf)  # where the SLAM has the robot, as rviz shows it
        subprocess.run(["rosnode", "kill", "/slam_gmapping", "/tour"], capture_output=True,
                       timeout=30.0)
        rospy.sleep(1.0)
        type(self).nav = subprocess.Popen(
            ["roslaunch", rospy.get_param("~navigation_launch"),
             f"map_file:={self.dir / 'map.yaml'}", f"profile:={rospy.get_param('~profile')}",
             f"initial_pose_x:={x}", f"initial_pose_y:={y}", f"initial_pose_a:={yaw}"],
            start_new_session=True)
        client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(90.0)), "no move_base")
        rospy.sleep(3.0)  # amcl's first updates, the costmaps fill
        gx, gy, gyaw = self.goal
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = "map"
        goal.target_pose.header.stamp = rospy.Time.now()
        goal.target_pose.pose.position.x = gx - self.spawn[0]
        goal.target_pose.pose.position.y = gy - self.spawn[1]
        goal.target_pose.pose.orientation.z = math.sin(math.radians(gyaw) / 2.0)
        goal.target_pose.pose.orientation.w = math.cos(math.radians(gyaw) / 2.0)
        client.send_goal(goal)
        client.wait_for_result(rospy.Duration(90.0))
        rospy.sleep(1.0)  # the last amcl update at rest
        with self.lock:
            truth, amcl = self.truth, self.amcl
        self.assertIsNotNone(amcl, "no /amcl_pose")
        ax, ay = self.to_world(amcl[0], amcl[1])
        rospy.loginfo("real_stack_test: goal %s: %s '%s'; truth (%.3f, %.3f), amcl (%.3f, %.3f)",
                      self.goal, client.get_state(), client.get_goal_status_text(), truth[0],
                      truth[1], ax, ay)
        self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED, client.get_goal_status_text())
        self.assertLess(math.hypot(truth[0] - gx, truth[1] - gy), 0.15)
        self.assertLess(math.hypot(truth[0] - ax, truth[1] - ay), 0.15)


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "real_stack", RealStackTest)
