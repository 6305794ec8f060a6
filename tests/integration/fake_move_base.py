#!/usr/bin/env python3
"""A tiny stand-in for move_base, for the ROS-wiring tests of navigation_sm and set_goal_action.

Action server ``move_base`` (move_base_msgs/MoveBaseAction). Rule: a goal with
x > ``~unreachable_x_above`` [m] is ABORTED at once with the text "no path to the goal (fake
rule ...)"; any other goal is SUCCEEDED after ``~duration`` [s] of ROS time, with feedback
(base_position moving in a straight line from the last goal) every 0.05 s; a cancel gives
PREEMPTED. Publishes ``/clock`` at the wall-clock rate when ``~publish_clock`` (default true),
so /use_sim_time works without a simulator, and ``~goals`` (std_msgs/String JSON
``{"x", "y", "yaw_deg", "result"}``) when each goal ends.
"""
import json
import math
import threading
import time

import actionlib
import rospy
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseResult
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String


def publish_clock(stop: threading.Event) -> None:
    pub = rospy.Publisher('/clock', Clock, queue_size=10)
    t0 = time.time()
    while not stop.is_set() and not rospy.is_shutdown():
        try:
            pub.publish(Clock(clock=rospy.Time.from_sec(1.0 + time.time() - t0)))
        except rospy.ROSException:  # closed at shutdown
            return
        time.sleep(0.005)


class FakeMoveBase:
    def __init__(self):
        self.duration = float(rospy.get_param('~duration', 1.5))
        self.limit_x = float(rospy.get_param('~unreachable_x_above', 8.0))
        self.pose = (0.0, 0.0)
        self.goals_pub = rospy.Publisher('~goals', String, queue_size=50, latch=True)
        self.server = actionlib.SimpleActionServer('move_base', MoveBaseAction,
                                                   execute_cb=self.execute, auto_start=False)
        self.server.start()

    def report(self, goal, result):
        p = goal.target_pose.pose
        yaw = math.degrees(2.0 * math.atan2(p.orientation.z, p.orientation.w))
        self.goals_pub.publish(String(data=json.dumps(
            {'x': p.position.x, 'y': p.position.y, 'yaw_deg': yaw, 'result': result})))

    def execute(self, goal):
        target = goal.target_pose.pose
        if target.position.x > self.limit_x:
            self.report(goal, 'ABORTED')
            self.server.set_aborted(MoveBaseResult(), f'no path to the goal (fake rule: x > '
                                    f'{self.limit_x:g} m)')
            return
        start, t0 = self.pose, rospy.get_time()
        while not rospy.is_shutdown():
            if self.server.is_preempt_requested():
                self.report(goal, 'PREEMPTED')
                self.server.set_preempted(MoveBaseResult(), 'cancelled')
                return
            s = min(1.0, (rospy.get_time() - t0) / self.duration)
            fb = MoveBaseFeedback()
            fb.base_position.header.frame_id = 'map'
            fb.base_position.header.stamp = rospy.Time.now()
            fb.base_position.pose.position.x = start[0] + s * (target.position.x - start[0])
            fb.base_position.pose.position.y = start[1] + s * (target.position.y - start[1])
            fb.base_position.pose.orientation = target.orientation
            self.server.publish_feedback(fb)
            if s >= 1.0:
                self.pose = (target.position.x, target.position.y)
                self.report(goal, 'SUCCEEDED')
                self.server.set_succeeded(MoveBaseResult(), 'goal reached')
                return
            time.sleep(0.05)


def main():
    rospy.init_node('fake_move_base')
    stop = threading.Event()
    if rospy.get_param('~publish_clock', True):
        threading.Thread(target=publish_clock, args=(stop,), daemon=True).start()
    # no goal before this node sees the clock: a goal taken at time 0 would "last" 1.5 s from
    # 0, i.e. end 0.5 s after the clock starts at 1.0 (a smach_ros.test failure in CI)
    while rospy.get_time() == 0.0 and not rospy.is_shutdown():
        time.sleep(0.01)
    FakeMoveBase()
    rospy.spin()
    stop.set()
    rospy.signal_shutdown('done')


if __name__ == '__main__':
    main()
