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

import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from log_watch import LogWatch
from navigation_test import MoveBaseCase
from rosgraph_msgs.msg import Log

ACTIONLIB_ERRORS = ("goal handle", "transition", "CommState", "DONE twice", "ActionServer",
                    "actionlib", "SimpleActionClient")


class TrajectoryPlannerTest(MoveBaseCase):
    node = "trajectory_planner_test"

    @classmethod
    def subscribe(cls):
        cls.logs = LogWatch()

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
            self.assertLess(math.hypot(pose[0] - x, pose[1] - y), self.xy_tol)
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
