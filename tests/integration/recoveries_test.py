#!/usr/bin/env python3
"""move_base's custom recovery list, run in its order when the robot is boxed in.

A goal (~goal [x, y, yaw_deg]) outside the closed box the robot stands in ends ABORTED with
"no path (goal unreachable)" and "after 3 recovery behaviours"; ~recovery_status named the
behaviours in the order of ~expected, each after planner_patience (5 s) without a plan; the
robot turned a full circle (ground truth, within 0.4 rad) between the start of ``spin`` and of
the next one, and stayed in the box; move_base logged each clearing on the layer named.
"""
import math
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from goals import goal_msg
from log_watch import LogWatch
from move_base_msgs.msg import MoveBaseAction, RecoveryStatus
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log


class RecoveriesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("recoveries_test")
        cls.goal = rospy.get_param("~goal")
        cls.expected = rospy.get_param("~expected")
        cls.pose, cls.turned, cls.last_yaw = None, 0.0, None
        cls.statuses = []
        rospy.Subscriber("/ground_truth/odom", Odometry, cls.on_truth, queue_size=50)
        rospy.Subscriber("/move_base/recovery_status", RecoveryStatus, cls.on_status,
                         queue_size=10)
        cls.logs = LogWatch()
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(60.0)), "no move_base action server"
        while cls.pose is None and not rospy.is_shutdown():
            rospy.sleep(0.2)
        rospy.sleep(3.0)

    @classmethod
    def on_truth(cls, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = 2.0 * math.atan2(q.z, q.w)
        if cls.last_yaw is not None:
            cls.turned += abs((yaw - cls.last_yaw + math.pi) % (2 * math.pi) - math.pi)
        cls.pose, cls.last_yaw = (p.x, p.y), yaw

    @classmethod
    def on_status(cls, msg):
        cls.statuses.append((msg.recovery_behavior_name, msg.current_recovery_number,
                             msg.total_number_of_recoveries, rospy.get_time(), cls.turned))

    def test_custom_list_in_order_then_aborted(self):
        t0 = rospy.get_time()
        self.client.send_goal(goal_msg(*self.goal))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(120.0)), "no result")
        state, text = self.client.get_state(), self.client.get_goal_status_text()
        rospy.loginfo("recoveries_test: %s after %.1f s: %s; statuses %s", state,
                      rospy.get_time() - t0, text, self.statuses)
        self.assertEqual(state, GoalStatus.ABORTED, text)
        self.assertIn("no path (goal unreachable)", text)
        self.assertIn("after 3 recovery behaviours", text)
        names = [s[0] for s in self.statuses]
        self.assertEqual(names, self.expected)
        self.assertEqual([s[1:3] for s in self.statuses], [(0, 3), (1, 3), (2, 3)])
        starts = [t0] + [s[3] for s in self.statuses]
        self.assertGreater(starts[1] - starts[0], 4.5, "planner_patience before the first")
        self.assertGreater(starts[3] - starts[2], 4.5 + 2 * math.pi / 1.5)
        spin = names.index("spin")
        turned = self.statuses[spin + 1][4] - self.statuses[spin][4]
        self.assertAlmostEqual(turned, 2 * math.pi, delta=0.4)
        self.assertLess(math.hypot(*self.pose), 0.3, "the robot left its spot in the box")
        cleared = self.logs.matching(Log.WARN, ": cleared ")
        for name in ("clear_far: cleared obstacle_layer of global_costmap outside",
                     "clear_far: cleared obstacle_layer of local_costmap outside",
                     "clear_near: cleared obstacle_layer of local_costmap inside"):
            self.assertTrue(any(name in m for m in cleared), (name, cleared))
        self.assertFalse(any("clear_near: cleared obstacle_layer of global_costmap" in m
                             for m in cleared), "affected_maps: local")


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "recoveries", RecoveriesTest)
