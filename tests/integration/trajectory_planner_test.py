#!/usr/bin/env python3
"""move_base with TrajectoryPlannerROS in the simulated maze, and a plain SimpleActionClient.

- each ~goals [x, y, yaw_deg] is SUCCEEDED within ~goal_timeout [s sim], the ground-truth pose
  within 0.15 m of it, and the ground-truth clearance between the robot's real outline and the
  walls stays > 0 all the way (no contact);
- a SimpleActionClient, as any ROS user writes one, sends five goals in a row (three at the
  robot's own pose, two turning it by 90 degrees), each SUCCEEDED; no message on /rosout from
  any node, nor a log record of this one, is an actionlib error such as "Got a transition
  callback on a goal handle that we're not tracking".
"""
import math
import threading
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from log_watch import LogWatch
from move_base_msgs.msg import MoveBaseAction
from nav_msgs.msg import Odometry
from navigation_test import make_goal
from rosgraph_msgs.msg import Log

from omni_description.geometry import load_geometry
from omni_sim.sdf_world import load_world, outline_clearance, world_footprints

ACTIONLIB_ERRORS = ("goal handle", "transition", "CommState", "DONE twice", "ActionServer",
                    "actionlib", "SimpleActionClient")


class TrajectoryPlannerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("trajectory_planner_test")
        cls.walls = world_footprints(load_world(rospy.get_param("~world")))
        cls.outline = load_geometry().outline(0.01)
        cls.goals = rospy.get_param("~goals")
        cls.goal_timeout = float(rospy.get_param("~goal_timeout", 100.0))
        cls.lock = threading.Lock()
        cls.pose, cls.min_clearance = None, np.inf
        rospy.Subscriber("/ground_truth/odom", Odometry, cls.on_truth, queue_size=20)
        cls.logs = LogWatch()
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(60.0)), "no move_base action server"
        end = rospy.Time.now() + rospy.Duration(30.0)
        while cls.pose is None and rospy.Time.now() < end:
            rospy.sleep(0.2)
        rospy.sleep(3.0)  # let AMCL settle and the costmaps fill

    @classmethod
    def on_truth(cls, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = 2.0 * math.atan2(q.z, q.w)
        clearance = outline_clearance(cls.walls, cls.outline, (p.x, p.y, yaw))
        with cls.lock:
            cls.pose = (p.x, p.y, yaw)
            cls.min_clearance = min(cls.min_clearance, clearance)

    def run_goal(self, x, y, yaw_deg, timeout):
        self.client.send_goal(make_goal(x, y, yaw_deg))
        self.client.wait_for_result(rospy.Duration(timeout))
        return self.client.get_state(), self.client.get_goal_status_text()

    def test_1_two_maze_goals_without_contact(self):
        for x, y, yaw in self.goals:
            t0 = rospy.Time.now()
            state, text = self.run_goal(x, y, yaw, self.goal_timeout)
            with self.lock:
                pose, clearance = self.pose, self.min_clearance
            rospy.loginfo("trajectory_planner_test: goal (%.2f, %.2f, %.0f): %d '%s' after "
                          "%.1f s, truth (%.3f, %.3f, %.1f deg), min clearance %.3f m", x, y,
                          yaw, state, text, (rospy.Time.now() - t0).to_sec(), pose[0],
                          pose[1], math.degrees(pose[2]), clearance)
            self.assertEqual(state, GoalStatus.SUCCEEDED, f"goal {x, y, yaw}: {text}")
            self.assertLess(math.hypot(pose[0] - x, pose[1] - y), 0.15)
            self.assertGreater(clearance, 0.0, "the robot touched a wall")

    def test_2_five_goals_in_a_row_without_actionlib_errors(self):
        with self.lock:
            x, y, yaw = self.pose
        yaw_deg = math.degrees(yaw)
        for dyaw in (0.0, 90.0, 0.0, -90.0, 0.0):
            with self.lock:
                here = self.pose
            target = yaw_deg + dyaw if dyaw else math.degrees(here[2])
            state, text = self.run_goal(here[0], here[1], target, 40.0)
            self.assertEqual(state, GoalStatus.SUCCEEDED, text)
            if dyaw:
                yaw_deg += dyaw
        rospy.sleep(2.0)  # late status messages
        self.assertEqual(self.logs.matching(Log.ERROR, *ACTIONLIB_ERRORS), [])


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "trajectory_planner", TrajectoryPlannerTest)
