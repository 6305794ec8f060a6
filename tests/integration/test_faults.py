#!/usr/bin/env python3
"""rostest node of faults.test: the navigation graph through four faults, judged on the ground
truth (/ground_truth/odom; the maze's map frame is its world frame), in this order:

0. goals with a NaN position, off the map, with a zero quaternion or in an unknown frame end
   ABORTED with the reason (and the robot does not move);
1. the lidar silent for 2 s mid-goal (omni_sim ~set_lidar): move_base stops the robot once the
   local costmap's scan is out of date (expected_update_rate 1 s) and the goal (given with a
   quaternion of length 3) then succeeds with its heading;
2. amcl killed (SIGKILL) and respawned by roslaunch: it starts from the pose it saved in
   ~initial_pose_* (2.8 m from the launch's initial pose), not from the launch's;
3. move_base killed mid-goal of navigation_sm: the robot stops within omni_ik's cmd_timeout,
   roslaunch respawns move_base, navigation_sm sends the lost goal again and it is reached;
4. the simulator reset mid-goal (omni_sim ~reset_simulation: robot at the spawn, sim time back
   to 0): odometry, amcl and move_base log the jump and recover, nothing dies, the goal
   succeeds and amcl's pose agrees with the ground truth.
Waits are in wall time (sim time goes back in 4).
"""
import math
import os
import signal
import threading
import time
import unittest
import xmlrpc.client

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
from goals import goal_msg
from move_base_msgs.msg import MoveBaseAction
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock, Log
from sm_watch import SmWatcher
from std_srvs.srv import Empty, SetBool

from omni_common.se2 import wrap_angle, yaw_from_quaternion

STOPPED = 0.03          # [m/s] ground-truth speed of a robot that stands
GOAL_XY = 0.25          # [m] goal reached: move_base's tolerance + localisation error
NODES = ('/omni_sim', '/omni_ik', '/omni_odometry', '/robot_state_publisher', '/amcl',
         '/move_base', '/navigation_sm')


class Watch:
    """Ground truth, /amcl_pose, /cmd_vel, /clock and /rosout, kept for the checks."""

    def __init__(self):
        self.lock = threading.Lock()
        self.pose, self.speed = None, 0.0
        self.amcl = []          # (wall time, stamp [s], x, y, yaw)
        self.cmd = []           # (wall time, vx, vy, wz)
        self.clock = None
        self.clock_went_back = False
        self.logs = []          # (node, level, text)
        rospy.Subscriber('/ground_truth/odom', Odometry, self.on_truth, queue_size=20)
        rospy.Subscriber('/amcl_pose', PoseWithCovarianceStamped, self.on_amcl, queue_size=5)
        rospy.Subscriber('/cmd_vel', Twist, self.on_cmd, queue_size=20)
        rospy.Subscriber('/clock', Clock, self.on_clock, queue_size=20)
        rospy.Subscriber('/rosout', Log, self.on_log, queue_size=200)

    def on_truth(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        with self.lock:
            self.pose = (p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))
            self.speed = math.hypot(msg.twist.twist.linear.x, msg.twist.twist.linear.y)

    def on_amcl(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        with self.lock:
            self.amcl.append((time.monotonic(), msg.header.stamp.to_sec(), p.x, p.y,
                              yaw_from_quaternion(q.x, q.y, q.z, q.w)))

    def on_cmd(self, msg):
        with self.lock:
            self.cmd.append((time.monotonic(), msg.linear.x, msg.linear.y, msg.angular.z))

    def on_clock(self, msg):
        t = msg.clock.to_sec()
        with self.lock:
            if self.clock is not None and t < self.clock - 1.0:
                self.clock_went_back = True
            self.clock = t

    def on_log(self, msg):
        with self.lock:
            self.logs.append((msg.name, msg.level, msg.msg))

    def truth(self):
        with self.lock:
            return self.pose, self.speed

    def logged(self, node, text):
        with self.lock:
            return [m for n, _, m in self.logs if n == node and text in m]


def wait_until(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError(f'timed out after {timeout:.0f} s waiting for {what}')


def node_pid(name):
    master = xmlrpc.client.ServerProxy(os.environ['ROS_MASTER_URI'])
    code, _, uri = master.lookupNode('/test_faults', name)
    if code != 1:
        return None
    try:
        return int(xmlrpc.client.ServerProxy(uri).getPid('/test_faults')[2])
    except (OSError, xmlrpc.client.Fault):
        return None


class Faults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_faults')
        cls.watch = Watch()
        cls.sm = SmWatcher()
        cls.client = actionlib.SimpleActionClient('move_base', MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(120.0)), 'no move_base'
        wait_until(lambda: cls.watch.amcl, 60.0, 'a first /amcl_pose')
        cls.set_lidar = rospy.ServiceProxy('/omni_sim/set_lidar', SetBool)
        cls.reset_sim = rospy.ServiceProxy('/omni_sim/reset_simulation', Empty)

    def drive_to(self, x, y, yaw_deg, timeout=120.0):
        self.client.send_goal(goal_msg(x, y, yaw_deg))
        wait_until(lambda: self.client.get_state() not in (GoalStatus.PENDING,
                                                           GoalStatus.ACTIVE),
                   timeout, f'the goal ({x}, {y}) to end')
        return self.client.get_state()

    def assert_at(self, x, y, tol=GOAL_XY):
        pose, _ = self.watch.truth()
        self.assertLess(math.hypot(pose[0] - x, pose[1] - y), tol, f'robot at {pose}')

    def moving(self):
        return self.watch.truth()[1] > 0.1

    def test_0_bad_goals_end_aborted_with_the_reason(self):
        for goal, says in ((goal_msg(math.nan, 0.0, 0.0), 'not finite'),
                           (goal_msg(1.0e12, 0.0, 0.0), 'off the map'),
                           (goal_msg(-1.0, 0.0, 0.0, scale=0.0), 'invalid quaternion'),
                           (goal_msg(-1.0, 0.0, 0.0, frame='nowhere'), 'cannot transform')):
            self.client.send_goal(goal)
            wait_until(lambda: self.client.get_state() not in (GoalStatus.PENDING,
                                                               GoalStatus.ACTIVE),
                       30.0, 'a bad goal to end')
            self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
            self.assertIn(says, self.client.get_goal_status_text())
        self.assertLess(self.watch.truth()[1], STOPPED)

    def test_1_lidar_silent_for_2_s_stops_the_robot_and_it_resumes(self):
        goal = (-2.8, 0.0, 180.0)
        self.client.send_goal(goal_msg(*goal, scale=3.0))  # a non-normalised quaternion
        wait_until(self.moving, 60.0, 'the robot to move')
        wait_until(lambda: self.watch.truth()[0][0] < -1.0, 60.0, 'the robot past x = -1')
        self.set_lidar(False)
        t0 = time.monotonic()
        speeds = []
        while time.monotonic() - t0 < 2.0:              # rtf 1: wall = sim time
            speeds.append((time.monotonic() - t0, self.watch.truth()[1]))
            time.sleep(0.05)
        self.set_lidar(True)
        late = [v for t, v in speeds if t > 1.6]      # 1 s out of date + stopping
        self.assertTrue(late and max(late) < STOPPED, f'speed while the lidar was silent: '
                        f'{speeds}')
        # stopped by the stale scan (local costmap) or, first, by the stale map -> odom (amcl
        # publishes it on scans, as ROS amcl): either is logged
        self.assertTrue(self.watch.logged('/move_base', 'sensor data out of date')
                        or self.watch.logged('/move_base', 's old'), 'no log line of the stop')
        self.assertEqual(self.client.get_state(), GoalStatus.ACTIVE, 'the goal was dropped')
        wait_until(lambda: self.client.get_state() != GoalStatus.ACTIVE, 120.0, 'the goal')
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED,
                         self.client.get_goal_status_text())
        self.assert_at(goal[0], goal[1])
        yaw = self.watch.truth()[0][2]
        self.assertLess(abs(wrap_angle(yaw - math.pi)), 0.3, f'heading {yaw:.2f} rad')

    def test_2_amcl_respawns_from_its_saved_pose(self):
        self.client.cancel_all_goals()                 # whatever test 1 left running
        wait_until(lambda: not self.moving(), 20.0, 'the robot to stand')
        pose, _ = self.watch.truth()

        def saved_here():                              # save_pose_rate 0.5 Hz
            saved = (rospy.get_param('/amcl/initial_pose_x'),
                     rospy.get_param('/amcl/initial_pose_y'))
            return math.hypot(saved[0] - pose[0], saved[1] - pose[1]) < 0.15
        wait_until(saved_here, 10.0, 'amcl to save the pose where the robot stands')
        old = node_pid('/amcl')
        os.kill(old, signal.SIGKILL)
        killed = time.monotonic()
        wait_until(lambda: node_pid('/amcl') not in (None, old), 60.0, 'amcl to respawn')
        wait_until(lambda: self.watch.amcl[-1][0] > killed + 0.5, 60.0,
                   'a pose from the new amcl')
        _, _, x, y, _ = self.watch.amcl[-1]
        pose, _ = self.watch.truth()
        self.assertLess(math.hypot(x - pose[0], y - pose[1]), 0.2,
                        f'respawned amcl at ({x:.2f}, {y:.2f}), robot at {pose}')

    def test_3_move_base_killed_the_robot_stops_and_the_goal_is_sent_again(self):
        self.client.cancel_all_goals()
        n0 = self.sm.count()
        self.sm.control.publish('waypoint')
        wait_until(self.moving, 60.0, 'the robot to move to the waypoint')
        time.sleep(1.0)
        old = node_pid('/move_base')
        os.kill(old, signal.SIGKILL)
        # in sim time, the clock of omni_ik's cmd_timeout: on a loaded machine the sim runs
        # slower than the wall clock
        killed, wall = self.watch.clock, time.monotonic()
        speeds = []
        while self.watch.clock - killed < 1.5 and time.monotonic() - wall < 60.0:
            speeds.append((self.watch.clock - killed, self.watch.truth()[1]))
            time.sleep(0.05)
        late = [v for t, v in speeds if t > 0.9]       # cmd_timeout 0.5 s + stopping [sim s]
        self.assertTrue(late and max(late) < STOPPED, f'speed after the kill: {speeds}')
        wait_until(lambda: node_pid('/move_base') not in (None, old), 60.0,
                   'move_base to respawn')
        wait_until(lambda: 'finished' in self.sm.events()[n0:], 180.0,
                   'navigation_sm to finish its waypoint')
        events = [p for p in self.sm.progress_since(n0)]
        retries = [p for p in events if p.get('event') == 'retry']
        self.assertTrue(retries, f'no retry after the kill: {events}')
        self.assertIn('LOST', retries[0].get('reason', ''))
        self.assertEqual(events[-1].get('reached'), 1, events[-1])
        self.assert_at(-0.6, 0.0)

    def test_4_simulator_reset_mid_goal(self):
        pids = {n: node_pid(n) for n in NODES}
        goal = (-2.4, 0.0, 180.0)
        self.client.send_goal(goal_msg(*goal))
        wait_until(self.moving, 60.0, 'the robot to move')
        time.sleep(2.0)
        self.reset_sim()
        reset = time.monotonic()
        wait_until(lambda: self.watch.clock_went_back, 10.0, '/clock to go back')
        wait_until(lambda: self.client.get_state() != GoalStatus.ACTIVE, 150.0, 'the goal')
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED,
                         self.client.get_goal_status_text())
        self.assert_at(goal[0], goal[1])
        for node, text in (('/omni_odometry', 'went back'), ('/amcl', 'time went back'),
                           ('/move_base', 'time went back')):
            self.assertTrue(self.watch.logged(node, text), f'{node} did not log the jump')
        self.assertEqual({n: node_pid(n) for n in NODES}, pids, 'a node died or restarted')
        after = [a for a in self.watch.amcl if a[0] > reset + 5.0]
        self.assertTrue(after, 'no amcl pose after the reset')
        pose, _ = self.watch.truth()
        _, _, x, y, yaw = after[-1]
        self.assertLess(math.hypot(x - pose[0], y - pose[1]), 0.15, (x, y, pose))
        self.assertLess(abs(wrap_angle(yaw - pose[2])), math.radians(8.0))
        for node in NODES:
            tracebacks = self.watch.logged(node, 'Traceback')
            self.assertEqual(tracebacks, [], node)


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'faults', Faults)
