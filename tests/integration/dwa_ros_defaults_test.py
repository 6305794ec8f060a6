#!/usr/bin/env python3
"""move_base with DWAPlannerROS at ROS's stock parameters, checked against the ground truth.

- every ~DWAPlannerROS parameter on the server is DWAPlannerROS's default (DWAParams'), the
  omni profile's values all overridden by dwa_ros_defaults.yaml;
- each ~goals [x, y, yaw_deg] is SUCCEEDED (no "oscillation" abort, no controller failure)
  within ~goal_time [s sim], about twice the drive and the turns (the planner that stopped short
  of the goal and turned there took 22-28 s for these goals), the ground-truth pose within
  xy_goal_tolerance + ~amcl_xy [m] and yaw_goal_tolerance + ~amcl_yaw [rad] of it.
"""
import dataclasses
import math

import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from navigation_test import MoveBaseCase

from omni_common.se2 import wrap_angle
from omni_navigation.dwa import DWAParams

NS = "/move_base/DWAPlannerROS/"


class DWARosDefaultsTest(MoveBaseCase):
    node = "dwa_ros_defaults_test"

    def test_1_parameters_are_ros_defaults(self):
        defaults = DWAParams()
        names = {f.name for f in dataclasses.fields(DWAParams)} - {"controller_frequency"}
        on_server = {n: rospy.get_param(NS + n) for n in names if rospy.has_param(NS + n)}
        self.assertIn("forward_point_distance", on_server)
        for name, value in on_server.items():
            value = tuple(value) if isinstance(value, list) else value  # YAML lists: tuples
            self.assertEqual(value, getattr(defaults, name), name)
        self.assertEqual(rospy.get_param(NS + "controller_frequency"),
                         rospy.get_param("/move_base/controller_frequency"))

    def test_2_goals_reached_within_the_tolerances(self):
        d = DWAParams()
        xy_tol = d.xy_goal_tolerance + float(rospy.get_param("~amcl_xy", 0.05))
        yaw_tol = d.yaw_goal_tolerance + float(rospy.get_param("~amcl_yaw", 0.1))
        goal_time = float(rospy.get_param("~goal_time", 18.0))
        for x, y, yaw in self.goals:
            t0 = rospy.Time.now()
            state, text = self.run_goal(x, y, yaw, self.goal_timeout)
            took = (rospy.Time.now() - t0).to_sec()
            rospy.sleep(0.5)  # the last ground-truth messages
            with self.lock:
                pose = self.pose
            err = math.hypot(pose[0] - x, pose[1] - y)
            dyaw = abs(float(wrap_angle(pose[2] - math.radians(yaw))))
            rospy.loginfo("dwa_ros_defaults_test: goal (%.2f, %.2f, %.0f): %d '%s' after %.1f s,"
                          " truth (%.3f, %.3f, %.1f deg): %.3f m, %.3f rad off", x, y, yaw,
                          state, text, took, pose[0], pose[1],
                          math.degrees(pose[2]), err, dyaw)
            self.assertEqual(state, GoalStatus.SUCCEEDED, f"goal {x, y, yaw}: {text}")
            self.assertLess(took, goal_time, f"goal {x, y, yaw}")
            self.assertLess(err, xy_tol, f"goal {x, y, yaw}")
            self.assertLess(dyaw, yaw_tol, f"goal {x, y, yaw}")


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "dwa_ros_defaults", DWARosDefaultsTest)
