#!/usr/bin/env python3
"""rostest: the amcl node's ROS contract, without the simulator.

The test drives everything itself on sim time: /clock, tf odom -> base_footprint (robot at rest
at the odom origin) and base_footprint -> sensor_lidar, and 5 Hz scans ray-cast exactly from the
SDF walls at the true pose (2, 3, 0.3) in the map (omni_sim.sdf_world.raycast_2d). It checks:
/amcl_pose (frame map, converges after /initialpose + request_nomotion_update), the tf
map -> odom stamped scan time + transform_tolerance, /particlecloud (frame, size within
[min, max]_particles), an /initialpose in a wrong frame is ignored, global_localization spreads
max_particles over the map, and set_map answers.
"""
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped, TransformStamped
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import SetMap
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_srvs.srv import Empty

from omni_common.se2 import quaternion_from_yaw, wrap_angle, yaw_from_quaternion
from omni_sim.sdf_world import load_world, raycast_2d, world_footprints

TRUTH = np.array([2.0, 3.0, 0.3])  # base_footprint in the map (= world) frame
# Without motion the filter cannot refine below its best initial particles (no motion noise),
# so "near the truth" here is 8 cm / 3 deg; the 5 cm / 2 deg accuracy is amcl.test's (driving).
NEAR_D, NEAR_A = 0.08, np.deg2rad(3.0)
LASER = (-0.0071, 0.0)  # sensor_lidar in base_footprint [m]


def _tf(parent, child, x, y, yaw, stamp):
    t = TransformStamped()
    t.header.frame_id, t.child_frame_id, t.header.stamp = parent, child, stamp
    t.transform.translation.x, t.transform.translation.y = x, y
    q = quaternion_from_yaw(yaw)
    (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
     t.transform.rotation.w) = q
    return t


class World(threading.Thread):
    """Publishes /clock (about 2x real time), tf and scans until shutdown."""

    def __init__(self, world_path):
        super().__init__(daemon=True)
        self.shapes = world_footprints(load_world(world_path))
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.scan_pub = rospy.Publisher("/scan", LaserScan, queue_size=2)
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.scan_stamps = []

    def scan(self, stamp):
        c, s = np.cos(TRUTH[2]), np.sin(TRUTH[2])
        origin = TRUTH[:2] + (c * LASER[0] - s * LASER[1], s * LASER[0] + c * LASER[1])
        angles = -np.pi + np.arange(360) * np.pi / 180
        msg = LaserScan()
        msg.header.frame_id, msg.header.stamp = "sensor_lidar", stamp
        msg.angle_min, msg.angle_increment = -np.pi, np.pi / 180
        msg.angle_max = msg.angle_min + 359 * msg.angle_increment
        msg.range_min, msg.range_max = 0.12, 5.0
        msg.ranges = raycast_2d(self.shapes, origin, TRUTH[2] + angles, 5.0).tolist()
        return msg

    def run(self):
        t = 1.0
        self.static_tf.sendTransform(_tf("base_footprint", "sensor_lidar", *LASER, 0.0,
                                         rospy.Time(t)))
        k = 0
        while not rospy.is_shutdown():
            stamp = rospy.Time(t)
            self.clock_pub.publish(Clock(clock=stamp))
            if k % 2 == 0:
                self.tf.sendTransform(_tf("odom", "base_footprint", 0.0, 0.0, 0.0, stamp))
            if k % 20 == 10:
                self.scan_pub.publish(self.scan(stamp))
                self.scan_stamps.append(stamp.to_sec())
            k += 1
            t += 0.01
            rospy.rostime.wallsleep(0.004)


class AmclContractTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("amcl_contract_test")
        cls.world = World(rospy.get_param("~world"))
        cls.lock = threading.Lock()
        cls.poses, cls.clouds, cls.map_to_odom = [], [], []
        rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, cls.on_pose)
        rospy.Subscriber("/particlecloud", PoseArray, cls.on_cloud)
        rospy.Subscriber("/tf", tf2_ros.TFMessage, cls.on_tf)
        cls.initial_pub = rospy.Publisher("/initialpose", PoseWithCovarianceStamped,
                                          queue_size=1, latch=True)
        cls.world.start()
        for name in ("request_nomotion_update", "global_localization", "set_map"):
            rospy.wait_for_service(name, timeout=60.0)
        cls.nomotion = rospy.ServiceProxy("request_nomotion_update", Empty)

    @classmethod
    def on_pose(cls, m):
        with cls.lock:
            cls.poses.append(m)

    @classmethod
    def on_cloud(cls, m):
        with cls.lock:
            cls.clouds.append(m)

    @classmethod
    def on_tf(cls, m):
        with cls.lock:
            cls.map_to_odom += [t for t in m.transforms if t.child_frame_id == "odom"]

    def wait_for(self, what, n, timeout=20.0):
        end = rospy.get_rostime() + rospy.Duration(timeout)
        while len(getattr(self, what)) < n and rospy.get_rostime() < end:
            rospy.sleep(0.1)
        self.assertGreaterEqual(len(getattr(self, what)), n, f"no {what}")

    def initial_pose(self, frame, x, y, yaw):
        m = PoseWithCovarianceStamped()
        m.header.frame_id = frame
        m.pose.pose.position.x, m.pose.pose.position.y = x, y
        q = quaternion_from_yaw(yaw)
        (m.pose.pose.orientation.x, m.pose.pose.orientation.y, m.pose.pose.orientation.z,
         m.pose.pose.orientation.w) = q
        cov = np.zeros((6, 6))
        cov[0, 0] = cov[1, 1] = 0.01
        cov[5, 5] = 0.01
        m.pose.covariance = cov.ravel().tolist()
        self.initial_pub.publish(m)
        rospy.sleep(0.5)

    def converge(self, n=8):
        for _ in range(n):
            self.nomotion()
            rospy.sleep(0.25)
        rospy.sleep(0.5)
        with self.lock:
            p = self.poses[-1].pose.pose
        return (np.hypot(p.position.x - TRUTH[0], p.position.y - TRUTH[1]),
                abs(wrap_angle(yaw_from_quaternion(p.orientation.x, p.orientation.y,
                                                   p.orientation.z, p.orientation.w) - TRUTH[2])))

    def test_1_pose_tf_and_cloud(self):
        self.initial_pose("map", 2.1, 2.92, 0.25)
        d, a = self.converge(15)
        print(f"AMCL contract: static convergence {d * 100:.1f} cm, {np.rad2deg(a):.2f} deg")
        self.assertLess(d, NEAR_D)
        self.assertLess(a, NEAR_A)
        with self.lock:
            pose, cloud, tfs = self.poses[-1], self.clouds[-1], list(self.map_to_odom)
        self.assertEqual(pose.header.frame_id, "map")
        self.assertEqual(cloud.header.frame_id, "map")
        self.assertTrue(500 <= len(cloud.poses) <= 3000, len(cloud.poses))
        tol = rospy.get_param("/amcl/transform_tolerance")
        scans = np.array(self.world.scan_stamps)
        for t in tfs[-5:]:
            self.assertEqual(t.header.frame_id, "map")
            lag = t.header.stamp.to_sec() - tol
            self.assertLess(np.min(np.abs(scans - lag)), 1e-6, "tf not scan stamp + tolerance")
        # odom sits at the origin of the robot's motion: map -> odom is the pose itself
        tr = tfs[-1].transform
        self.assertLess(np.hypot(tr.translation.x - TRUTH[0], tr.translation.y - TRUTH[1]), NEAR_D)

    def test_2_wrong_frame_initial_pose_ignored(self):
        self.initial_pose("odom", -3.0, 7.0, 0.0)
        d, _ = self.converge(3)
        self.assertLess(d, NEAR_D)

    def test_3_global_localization(self):
        with self.lock:
            n_before = len(self.clouds)
        rospy.ServiceProxy("global_localization", Empty)()
        self.nomotion()
        self.wait_for("clouds", n_before + 1)
        with self.lock:
            cloud = self.clouds[n_before]
        xy = np.array([(p.position.x, p.position.y) for p in cloud.poses])
        self.assertGreaterEqual(len(xy), 0.9 * rospy.get_param("/amcl/max_particles"))
        self.assertGreater(np.ptp(xy[:, 0]), 8.0)
        self.assertGreater(np.ptp(xy[:, 1]), 8.0)

    def test_4_set_map(self):
        grid = rospy.wait_for_message("/map", OccupancyGrid, timeout=10.0)
        init = PoseWithCovarianceStamped()
        init.header.frame_id = "map"
        init.pose.pose.position.x, init.pose.pose.position.y = TRUTH[:2]
        init.pose.pose.orientation.z, init.pose.pose.orientation.w = quaternion_from_yaw(
            TRUTH[2])[2:]
        init.pose.covariance = (np.eye(6) * 0.01).ravel().tolist()
        self.assertTrue(rospy.ServiceProxy("set_map", SetMap)(grid, init).success)
        d, a = self.converge()
        self.assertLess(d, NEAR_D)


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "amcl_contract", AmclContractTest, sys.argv)
