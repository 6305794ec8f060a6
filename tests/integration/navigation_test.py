#!/usr/bin/env python3
"""move_base in the simulated maze, checked as a user sees it.

- a goal inside a wall ends ABORTED after planner_patience and the four default recovery
  behaviours (as ROS), its text says "goal in an obstacle"; a goal outside the map ends
  ABORTED at once with "goal off the map";
- four goals spread over the maze are each SUCCEEDED within ~goal_timeout [s sim], the robot's
  ground-truth pose within ~xy_tol [m] of each, and the ground-truth clearance between the
  robot's real outline (body 25 x 25 cm and the four wheels) and every wall stays > 0 all the way;
- ~make_plan gives a plan from the robot to a free goal and none into a wall; ~clear_costmaps
  answers;
- a cancelled goal ends PREEMPTED, the last /cmd_vel is zero and the robot stands still;
- a goal on /move_base_simple/goal runs through the action and SUCCEEDS.
~goals: list of [x, y, yaw_deg] (map = world frame); ~world: the SDF world.
"""
import math
import threading
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from goals import goal_msg
from move_base_msgs.msg import MoveBaseAction, MoveBaseActionResult
from nav_msgs.msg import Odometry
from nav_msgs.srv import GetPlan, GetPlanRequest
from std_srvs.srv import Empty

from omni_description.geometry import load_geometry
from omni_sim.sdf_world import load_world, outline_clearance, world_footprints


class MoveBaseCase(unittest.TestCase):
    """What the move_base suites share: the ground truth watched (pose, speed, the clearance
    between the robot's real outline and the walls of ~world), a SimpleActionClient of
    move_base, ~goals, ~goal_timeout [s sim], ~xy_tol [m]. ``subscribe`` adds a suite's own."""

    node = "move_base_test"

    @classmethod
    def setUpClass(cls):
        rospy.init_node(cls.node)
        cls.walls = world_footprints(load_world(rospy.get_param("~world")))
        cls.outline = load_geometry().outline(0.01)
        cls.goals = rospy.get_param("~goals")
        cls.goal_timeout = float(rospy.get_param("~goal_timeout", 120.0))
        cls.xy_tol = float(rospy.get_param("~xy_tol", 0.15))
        cls.lock = threading.Lock()
        cls.pose, cls.speed, cls.min_clearance = None, None, np.inf
        rospy.Subscriber("/ground_truth/odom", Odometry, cls.on_truth, queue_size=20)
        cls.subscribe()
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(60.0)), "no move_base action server"
        end = rospy.Time.now() + rospy.Duration(30.0)
        while cls.pose is None and rospy.Time.now() < end:
            rospy.sleep(0.2)
        rospy.sleep(3.0)  # let AMCL settle and the costmaps fill

    @classmethod
    def subscribe(cls):
        """A suite's own subscriptions (before the client waits for move_base)."""

    @classmethod
    def on_truth(cls, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = 2.0 * math.atan2(q.z, q.w)
        clearance = outline_clearance(cls.walls, cls.outline, (p.x, p.y, yaw))
        t = msg.twist.twist
        with cls.lock:
            cls.pose = (p.x, p.y, yaw)
            cls.speed = math.hypot(t.linear.x, t.linear.y) + 0.2 * abs(t.angular.z)
            cls.min_clearance = min(cls.min_clearance, clearance)

    def run_goal(self, x, y, yaw_deg, timeout, **callbacks):
        self.client.send_goal(goal_msg(x, y, yaw_deg), **callbacks)
        self.client.wait_for_result(rospy.Duration(timeout))
        return self.client.get_state(), self.client.get_goal_status_text()


class NavigationTest(MoveBaseCase):
    node = "navigation_test"

    @classmethod
    def subscribe(cls):
        cls.cmd, cls.amcl, cls.feedback = None, None, 0
        rospy.Subscriber("/cmd_vel", Twist, cls.on_cmd, queue_size=5)
        rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, cls.on_amcl, queue_size=5)

    @classmethod
    def on_amcl(cls, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        cls.amcl = (p.x, p.y, 2.0 * math.atan2(q.z, q.w))

    @classmethod
    def on_cmd(cls, msg):
        cls.cmd = (msg.linear.x, msg.linear.y, msg.angular.z)

    def on_feedback(self, fb):
        type(self).feedback += 1

    def run_goal(self, x, y, yaw_deg, timeout):
        return super().run_goal(x, y, yaw_deg, timeout, feedback_cb=self.on_feedback)

    def test_1_goal_in_wall_aborted(self):
        t0 = rospy.Time.now()
        state, text = self.run_goal(1.04, 1.0, 0.0, 90.0)  # inside Wall_53
        took = (rospy.Time.now() - t0).to_sec()
        self.assertEqual(state, GoalStatus.ABORTED, text)
        self.assertIn("goal in an obstacle", text)
        self.assertIn("after 4 recovery behaviours", text)
        self.assertGreater(took, 4 * 5.0, "the planner_patience of 5 s before each recovery")

    def test_2_goal_off_map_aborted(self):
        state, text = self.run_goal(30.0, 30.0, 0.0, 20.0)
        self.assertEqual(state, GoalStatus.ABORTED, text)
        self.assertIn("goal off the map", text)

    def test_3_four_goals(self):
        with self.lock:
            type(self).min_clearance = np.inf
        for x, y, yaw in self.goals:
            t0 = rospy.Time.now()
            state, text = self.run_goal(x, y, yaw, self.goal_timeout)
            with self.lock:
                pose, clearance = self.pose, self.min_clearance
            rospy.loginfo("navigation_test: goal (%.2f, %.2f, %.0f): %s '%s' after %.1f s, "
                          "truth (%.3f, %.3f, %.1f deg), amcl (%.3f, %.3f, %.1f deg), "
                          "min clearance %.3f m", x, y, yaw,
                          GoalStatus.to_string(state) if hasattr(GoalStatus, "to_string")
                          else state, text, (rospy.Time.now() - t0).to_sec(), pose[0], pose[1],
                          math.degrees(pose[2]), self.amcl[0], self.amcl[1],
                          math.degrees(self.amcl[2]), clearance)
            self.assertEqual(state, GoalStatus.SUCCEEDED, f"goal {x, y, yaw}: {text}")
            self.assertLess(math.hypot(pose[0] - x, pose[1] - y), self.xy_tol)
            dyaw = abs((pose[2] - math.radians(yaw) + math.pi) % (2 * math.pi) - math.pi)
            self.assertLess(math.degrees(dyaw), 25.0)  # yaw tolerance + AMCL's heading error
            self.assertGreater(clearance, 0.0, "the robot touched a wall")
        self.assertGreater(self.feedback, 10, "no action feedback")

    def test_4_services(self):
        rospy.wait_for_service("/move_base/make_plan", 10.0)
        req = GetPlanRequest()
        req.goal = goal_msg(5.0, 0.0, 0.0).target_pose
        plan = rospy.ServiceProxy("/move_base/make_plan", GetPlan)(req).plan
        self.assertGreater(len(plan.poses), 20)
        start, end = plan.poses[0].pose.position, plan.poses[-1].pose.position
        with self.lock:
            pose = self.pose
        self.assertLess(math.hypot(start.x - pose[0], start.y - pose[1]), 0.2)
        self.assertLess(math.hypot(end.x - 5.0, end.y - 0.0), 1e-6)
        req.goal = goal_msg(1.04, 1.0, 0.0).target_pose  # inside a wall: an empty plan
        self.assertEqual(len(rospy.ServiceProxy("/move_base/make_plan", GetPlan)(req)
                             .plan.poses), 0)
        rospy.ServiceProxy("/move_base/clear_costmaps", Empty)()

    def test_5_cancel_stops_robot(self):
        x, y, yaw = self.goals[0]
        self.client.send_goal(goal_msg(x, y, yaw))
        end = rospy.Time.now() + rospy.Duration(30.0)
        while rospy.Time.now() < end and (self.speed or 0.0) < 0.1:
            rospy.sleep(0.1)
        self.assertGreater(self.speed, 0.1, "the robot did not start moving")
        rospy.sleep(2.0)
        self.client.cancel_goal()
        self.client.wait_for_result(rospy.Duration(10.0))
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED,
                         self.client.get_goal_status_text())
        rospy.sleep(1.5)
        self.assertEqual(self.cmd, (0.0, 0.0, 0.0))
        self.assertLess(self.speed, 0.02, "the robot is still moving after the cancel")

    def test_6_simple_goal_topic(self):
        results = []
        rospy.Subscriber("/move_base/result", MoveBaseActionResult,
                         lambda m: results.append(m.status.status), queue_size=5)
        pub = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
        x, y, yaw = self.goals[-1]
        pub.publish(goal_msg(x, y, yaw).target_pose)
        end = rospy.Time.now() + rospy.Duration(self.goal_timeout)
        while not results and rospy.Time.now() < end:
            rospy.sleep(0.2)
        self.assertEqual(results[:1], [GoalStatus.SUCCEEDED])
        with self.lock:
            pose = self.pose
        self.assertLess(math.hypot(pose[0] - x, pose[1] - y), self.xy_tol)


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "navigation", NavigationTest)
