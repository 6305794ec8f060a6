#!/usr/bin/env python3
"""rostest: the simulated robot moves as commanded, its lidar and IMU agree with ground truth.

Motions through /cmd_vel (omni_ik), 3 s each from rest after ~reset: 0.3 m/s forward, 0.3 m/s
sideways, 0.3 m/s at 45 degrees, 1 rad/s rotation. Displacement within 5 % of v * 3 s and heading
within 3 degrees (for the rotation: heading change within 3 degrees of 3 rad, drift < 5 cm).
Scan at spawn vs an exact 2-D ray cast of the SDF walls: at least 99 % of the beams that hit a
wall within 3 cm, all within 5 cm (noise sigma 0.01 m: 3 sigma = 3 cm), bias under 5 mm.
IMU z rate vs ground truth during the rotation: mean |difference| within 0.02 rad/s.
"""
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, LaserScan
from std_srvs.srv import Empty

from omni_common.se2 import wrap_angle, yaw_from_quaternion
from omni_sim.robot_model import parse_urdf
from omni_sim.sdf_world import load_world, raycast_2d, world_footprints

DURATION = 3.0           # [s] sim time per motion
DISP_TOL = 0.05          # fraction of the commanded displacement
HEADING_TOL = 3.0        # [deg]


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.gt = []        # (t, x, y, yaw, wz)
        self.imu = []       # (t, wz)
        rospy.Subscriber('/ground_truth/odom', Odometry, self.on_gt, queue_size=100)
        rospy.Subscriber('/omni_car/imu/data', Imu, self.on_imu, queue_size=100)

    def on_gt(self, m):
        q = m.pose.pose.orientation
        with self.lock:
            self.gt.append((m.header.stamp.to_sec(), m.pose.pose.position.x,
                            m.pose.pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w),
                            m.twist.twist.angular.z))

    def on_imu(self, m):
        with self.lock:
            self.imu.append((m.header.stamp.to_sec(), m.angular_velocity.z))

    def gt_array(self):
        with self.lock:
            return np.array(self.gt)

    def imu_array(self):
        with self.lock:
            return np.array(self.imu)


class SimDriveTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('sim_drive_test')
        cls.rec = Recorder()
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        cls.cmd = rospy.Publisher('/cmd_vel', Twist, queue_size=10)
        rospy.wait_for_service('/omni_sim/reset', timeout=60.0)
        cls.reset = rospy.ServiceProxy('/omni_sim/reset', Empty)
        rospy.wait_for_message('/ground_truth/odom', Odometry, timeout=60.0)
        deadline = rospy.Time.now() + rospy.Duration(30.0)
        while cls.cmd.get_num_connections() == 0 and rospy.Time.now() < deadline:
            rospy.sleep(0.1)

    def pose_at(self, t):
        gt = self.rec.gt_array()
        i = int(np.argmin(np.abs(gt[:, 0] - t)))
        self.assertLess(abs(gt[i, 0] - t), 0.05, 'no ground truth near the requested time')
        return gt[i, 1:4]

    def drive(self, vx, vy, wz):
        """Command a twist for DURATION from rest at the spawn; pose change (world frame)."""
        self.reset()
        rospy.sleep(0.5)
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
        rate = rospy.Rate(20)
        t0 = rospy.Time.now().to_sec()
        while rospy.Time.now().to_sec() < t0 + DURATION and not rospy.is_shutdown():
            self.cmd.publish(msg)
            rate.sleep()
        self.cmd.publish(Twist())
        t1 = t0 + DURATION
        rospy.sleep(0.3)
        p0, p1 = self.pose_at(t0), self.pose_at(t1)
        return p0, p1, t0, t1

    def check_translation(self, vx, vy, label):
        p0, p1, _, _ = self.drive(vx, vy, 0.0)
        want = np.array([vx, vy]) * DURATION
        got = p1[:2] - p0[:2]
        err = np.linalg.norm(got - want) / np.linalg.norm(want)
        head = np.degrees(abs(wrap_angle(p1[2] - p0[2])))
        rospy.loginfo(f'sim_drive {label}: displacement {got.round(4)} want {want.round(4)} '
                      f'error {100 * err:.2f} %, heading {head:.2f} deg')
        self.assertLess(err, DISP_TOL, f'{label}: displacement {got} vs {want}')
        self.assertLess(head, HEADING_TOL, f'{label}: heading changed {head:.2f} deg')

    def test_1_forward(self):
        self.check_translation(0.3, 0.0, 'forward')

    def test_2_sideways(self):
        self.check_translation(0.0, 0.3, 'sideways')

    def test_3_diagonal(self):
        v = 0.3 / np.sqrt(2.0)
        self.check_translation(v, v, 'diagonal')

    def test_4_rotation_and_imu(self):
        p0, p1, t0, t1 = self.drive(0.0, 0.0, 1.0)
        turned = np.degrees(wrap_angle(p1[2] - p0[2]))
        want = np.degrees(wrap_angle(DURATION * 1.0))
        drift = np.linalg.norm(p1[:2] - p0[:2])
        rospy.loginfo(f'sim_drive rotation: turned {turned:.2f} deg (want {want:.2f}), '
                      f'drift {drift:.4f} m')
        self.assertLess(abs(wrap_angle(np.radians(turned - want))), np.radians(HEADING_TOL))
        self.assertLess(drift, 0.05)
        gt, imu = self.rec.gt_array(), self.rec.imu_array()
        sel = (imu[:, 0] > t0 + 0.5) & (imu[:, 0] < t1 - 0.1)
        self.assertGreater(sel.sum(), 100, 'too few IMU samples during the rotation')
        gt_wz = np.interp(imu[sel, 0], gt[:, 0], gt[:, 4])
        diff = imu[sel, 1] - gt_wz
        rospy.loginfo(f'sim_drive imu: mean |wz_imu - wz_gt| {np.mean(np.abs(diff)):.4f} rad/s, '
                      f'bias {np.mean(diff):.4f}, mean gt wz {np.mean(gt_wz):.4f}')
        self.assertLess(np.mean(np.abs(diff)), 0.02)
        self.assertLess(abs(np.mean(gt_wz) - 1.0), 0.03)

    def test_0_scan_at_spawn(self):
        self.reset()
        rospy.sleep(0.5)
        scan = rospy.wait_for_message('/scan', LaserScan, timeout=30.0)
        pose = self.pose_at(scan.header.stamp.to_sec())
        model = parse_urdf(rospy.get_param('/robot_description'))
        t = model.fixed_transform('base_footprint', 'sensor_lidar')
        c, s = np.cos(pose[2]), np.sin(pose[2])
        origin = pose[:2] + np.array([[c, -s], [s, c]]) @ t[:2, 3]
        world = load_world(rospy.get_param('~world'))
        walls = world_footprints(world, z=float(t[2, 3]))
        angles = scan.angle_min + np.arange(len(scan.ranges)) * scan.angle_increment
        want = raycast_2d(walls, origin, angles + pose[2], scan.range_max)
        got = np.array(scan.ranges)
        hit = np.isfinite(want) & (want > scan.range_min) & (want < scan.range_max - 0.05)
        self.assertGreater(hit.sum(), 100, 'too few beams hit a wall at the spawn')
        self.assertTrue(np.all(np.isfinite(got[hit])), 'beams that should hit a wall did not')
        err = got[hit] - want[hit]
        rospy.loginfo(f'sim_drive scan: {hit.sum()} wall beams, max |err| '
                      f'{np.max(np.abs(err)):.4f} m, within 3 cm {np.mean(np.abs(err) < 0.03):.3f}'
                      f', bias {np.mean(err):.4f} m')
        self.assertGreaterEqual(np.mean(np.abs(err) < 0.03), 0.99)
        self.assertLess(np.max(np.abs(err)), 0.05)
        self.assertLess(abs(np.mean(err)), 0.005)
        far = ~np.isfinite(want)
        self.assertTrue(np.all(~np.isfinite(got[far]) | (got[far] >= scan.range_max - 0.05)),
                        'beams with no wall in range returned a hit')

    def test_5_tf_tree_from_joint_states(self):
        """robot_state_publisher gets every movable joint: rims, rollers and turret have tf."""
        for child in ('sensor_lidar', 'front_left_rim', 'rear_right_roller_7', '2_link'):
            t = self.tf_buffer.lookup_transform('base_footprint', child, rospy.Time(0),
                                                rospy.Duration(10.0))
            self.assertEqual(t.child_frame_id, child)
        t = self.tf_buffer.lookup_transform('base_footprint', 'sensor_lidar', rospy.Time(0))
        self.assertAlmostEqual(t.transform.translation.z, 0.063 + 0.04625, places=4)


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'sim_drive', SimDriveTest, sys.argv)
