#!/usr/bin/env python3
"""move_base loaded with a third-party configuration family's files, checked as a user sees it.

- each ~goals [x, y, yaw_deg] is SUCCEEDED within ~goal_timeout [s sim], the ground-truth pose
  within ~xy_tol [m] and ~yaw_tol_deg of it;
- move_base's log (its log file: its start-up lines are written before this node could hear
  them on /rosout) has no warning about a parameter but those in ~expected_warnings (substrings,
  each of which must appear: the family's own misspellings, which ROS ignores too).
"""
import glob
import math
import os

import rospkg
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from navigation_test import MoveBaseCase

from omni_common.se2 import wrap_angle

PARAMETER_WORDS = ("parameter", "map_type", "static_map", "deprecated")


def move_base_warnings() -> tuple[list[str], list[str]]:
    """move_base's log files in this launch's log directory, and their WARNING lines."""
    logdir = os.path.join(rospkg.get_log_dir(), rospy.get_param("/run_id"))
    paths = sorted(glob.glob(os.path.join(logdir, "move_base*.log")))
    lines = []
    for path in paths:
        with open(path, encoding="utf-8", errors="replace") as f:
            lines += [line.strip() for line in f if "[WARNING]" in line]
    return paths, lines


class ConfigFamilyTest(MoveBaseCase):
    node = "config_family_test"

    def test_1_goals_reached(self):
        yaw_tol = float(rospy.get_param("~yaw_tol_deg", 20.0))
        for x, y, yaw in self.goals:
            t0 = rospy.Time.now()
            state, text = self.run_goal(x, y, yaw, self.goal_timeout)
            with self.lock:
                pose = self.pose
            dyaw = math.degrees(abs(wrap_angle(pose[2] - math.radians(yaw))))
            rospy.loginfo("config_family_test: goal (%.2f, %.2f, %.0f): %d '%s' after %.1f s, "
                          "truth (%.3f, %.3f, %.1f deg)", x, y, yaw, state, text,
                          (rospy.Time.now() - t0).to_sec(), pose[0], pose[1],
                          math.degrees(pose[2]))
            self.assertEqual(state, GoalStatus.SUCCEEDED, f"goal {x, y, yaw}: {text}")
            self.assertLess(math.hypot(pose[0] - x, pose[1] - y), self.xy_tol,
                            f"goal {x, y, yaw}: truth {pose}")
            self.assertLess(dyaw, yaw_tol, f"goal {x, y, yaw}: truth {pose}")

    def test_2_no_parameter_warning_but_the_expected(self):
        expected = rospy.get_param("~expected_warnings", [])
        paths, warnings = move_base_warnings()
        self.assertTrue(paths, "no log file of move_base")
        about = [w for w in warnings if any(k in w for k in PARAMETER_WORDS)]
        for line in about:
            rospy.loginfo("config_family_test: move_base warned: %s", line)
        self.assertEqual([w for w in about if not any(e in w for e in expected)], [])
        for e in expected:
            self.assertTrue(any(e in w for w in about), f"no warning about {e}: {about}")


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "config_family", ConfigFamilyTest)
