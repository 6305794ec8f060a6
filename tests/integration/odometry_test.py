#!/usr/bin/env python3
"""rostest: /odom (encoders_imu) against /ground_truth/odom on a 2 m square and a rotation.

The robot drives a 2 m square holonomically at constant heading (forward, strafe left, back,
strafe right), closed loop on /odom, then turns two revolutions in place at 1 rad/s. After each
motion, with the robot at rest, the motion measured by /odom is compared with the ground truth's
(both taken relative to their own pose at the start of the motion).
Tolerances (issue 3's targets for encoders_imu): position error <= 2 % of the distance travelled
(8 m square: 0.16 m), heading error <= 1 deg per revolution turned, at least 1 deg.
"""
import math
import threading
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry

from omni_common.se2 import relative, wrap_angle, yaw_from_quaternion

SPEED = 0.3          # [m/s]
TURN = 1.0           # [rad/s]


def pose_of(msg):
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    return np.array([p.x, p.y, yaw_from_quaternion(o.x, o.y, o.z, o.w)])


class Tracker:
    """Latest /odom and /ground_truth/odom, and the ground-truth path length and rotation."""

    def __init__(self):
        self.lock = threading.Lock()
        self.odom = self.gt = None
        self.path = 0.0
        self.turned = 0.0
        rospy.Subscriber('/odom', Odometry, self.on_odom, queue_size=10)
        rospy.Subscriber('/ground_truth/odom', Odometry, self.on_gt, queue_size=10)

    def on_odom(self, msg):
        with self.lock:
            self.odom = pose_of(msg)

    def on_gt(self, msg):
        pose = pose_of(msg)
        with self.lock:
            if self.gt is not None:
                self.path += float(np.hypot(*(pose[:2] - self.gt[:2])))
                self.turned += abs(float(wrap_angle(pose[2] - self.gt[2])))
            self.gt = pose

    def snapshot(self):
        with self.lock:
            return self.odom.copy(), self.gt.copy(), self.path, self.turned


class OdometryTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('odometry_test')
        cls.pub = rospy.Publisher('/cmd_vel', Twist, queue_size=1)
        cls.tracker = Tracker()
        deadline = rospy.Time.now() + rospy.Duration(60.0)
        while not rospy.is_shutdown() and (cls.tracker.odom is None or cls.tracker.gt is None
                                           or cls.pub.get_num_connections() == 0):
            if rospy.Time.now() > deadline:
                raise RuntimeError('no /odom, /ground_truth/odom or omni_ik within 60 s')
            rospy.sleep(0.1)
        rospy.sleep(1.0)

    def send(self, vx=0.0, vy=0.0, wz=0.0):
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
        self.pub.publish(msg)

    def settle(self):
        for _ in range(10):
            self.send()
            rospy.sleep(0.1)
        rospy.sleep(1.0)

    def go_to(self, goal, theta0, timeout=30.0):
        """Closed loop on /odom to ``goal`` (odom frame) holding the heading ``theta0``."""
        rate = rospy.Rate(20)
        end = rospy.Time.now() + rospy.Duration(timeout)
        while not rospy.is_shutdown() and rospy.Time.now() < end:
            odom = self.tracker.snapshot()[0]
            err = np.asarray(goal) - odom[:2]
            dist = float(np.hypot(*err))
            if dist < 0.01:
                break
            v_world = err / dist * min(SPEED, 1.0 * dist + 0.02)
            c, s = math.cos(odom[2]), math.sin(odom[2])
            vx, vy = c * v_world[0] + s * v_world[1], -s * v_world[0] + c * v_world[1]
            self.send(vx, vy, 1.0 * float(wrap_angle(theta0 - odom[2])))
            rate.sleep()
        self.settle()

    def turn(self, angle):
        """Open loop in place: ``angle`` [rad] at TURN rad/s, timed on sim time."""
        rate = rospy.Rate(20)
        end = rospy.Time.now() + rospy.Duration(abs(angle) / TURN)
        while not rospy.is_shutdown() and rospy.Time.now() < end:
            self.send(wz=math.copysign(TURN, angle))
            rate.sleep()
        self.settle()

    def errors(self, start, end):
        """(position error [m], heading error [rad], path [m], turned [rad]) between snapshots."""
        d_odom = relative(start[0], end[0])
        d_gt = relative(start[1], end[1])
        return (float(np.hypot(*(d_odom[:2] - d_gt[:2]))),
                abs(float(wrap_angle(d_odom[2] - d_gt[2]))),
                end[2] - start[2], end[3] - start[3])

    def test_1_square(self):
        start = self.tracker.snapshot()
        x0, y0, th0 = start[0]
        c, s = math.cos(th0), math.sin(th0)
        for bx, by in [(2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.0, 0.0)]:
            self.go_to((x0 + c * bx - s * by, y0 + s * bx + c * by), th0)
        pos_err, yaw_err, path, _ = self.errors(start, self.tracker.snapshot())
        rospy.loginfo('square: path %.3f m, position error %.4f m (%.2f %%), heading %.3f deg',
                      path, pos_err, 100 * pos_err / path, math.degrees(yaw_err))
        self.assertGreater(path, 7.5)
        self.assertLessEqual(pos_err, 0.02 * path)
        self.assertLessEqual(math.degrees(yaw_err), 1.0)

    def test_2_rotation_in_place(self):
        start = self.tracker.snapshot()
        self.turn(4.0 * math.pi)
        end = self.tracker.snapshot()
        pos_err, yaw_err, path, turned = self.errors(start, end)
        revs = turned / (2.0 * math.pi)
        rospy.loginfo('rotation: %.3f rev turned, heading error %.3f deg (%.3f deg/rev), '
                      'position error %.4f m', revs, math.degrees(yaw_err),
                      math.degrees(yaw_err) / revs, pos_err)
        self.assertGreater(revs, 1.8)
        self.assertLessEqual(math.degrees(yaw_err), max(1.0, revs * 1.0))
        self.assertLessEqual(pos_err, 0.05)


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'odometry_square_and_rotation', OdometryTest)
