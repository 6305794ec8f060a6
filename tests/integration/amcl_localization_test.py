#!/usr/bin/env python3
"""rostest: AMCL in the simulated maze against ground truth (/ground_truth/odom, world = map).

~mode "track": AMCL starts from an initial pose ~0.15 m / 6 deg off the spawn; after
  request_nomotion_update calls the estimate must be within 5 cm and 2 deg of ground truth; then
  the robot drives (forward, sideways, rotation, back) and every /amcl_pose during the drive,
  compared with ground truth at the pose's stamp, must stay within ~drive_tol_d / ~drive_tol_a;
  stopped at the end, within 5 cm and 2 deg again, also through tf map -> base_footprint.
~mode "global": the robot is spawned where AMCL's initial pose is not; after global_localization
  (particles over the whole map) the robot turns on the spot and moves a little; the estimate
  must end within 5 cm and 2 deg.
The worst errors are printed (stdout) for the report.
"""
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from std_srvs.srv import Empty

from omni_common.se2 import wrap_angle, yaw_from_quaternion

TOL_D = 0.05  # [m]
TOL_A = np.deg2rad(2.0)  # [rad]
POSE_WAIT = 10.0  # [s] (sim) for a pose after the last second, at most


def _yaw(q):
    return yaw_from_quaternion(q.x, q.y, q.z, q.w)


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.gt = []  # (t, x, y, yaw)
        self.amcl = []  # (t, x, y, yaw)
        self.clouds = []  # (stamp of arrival [s], size, extent [m])
        rospy.Subscriber("/ground_truth/odom", Odometry, self.on_gt, queue_size=200)
        rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, self.on_amcl, queue_size=20)
        rospy.Subscriber("/particlecloud", PoseArray, self.on_cloud, queue_size=5)

    def on_gt(self, m):
        p = m.pose.pose
        with self.lock:
            self.gt.append((m.header.stamp.to_sec(), p.position.x, p.position.y,
                            _yaw(p.orientation)))

    def on_amcl(self, m):
        p = m.pose.pose
        with self.lock:
            self.amcl.append((m.header.stamp.to_sec(), p.position.x, p.position.y,
                              _yaw(p.orientation)))

    def on_cloud(self, m):
        xy = np.array([(p.position.x, p.position.y) for p in m.poses]).reshape(-1, 2)
        extent = float(np.ptp(xy, axis=0).max()) if len(xy) else 0.0
        with self.lock:
            self.clouds.append((rospy.get_time(), len(m.poses), extent))

    def truth_at(self, t):
        with self.lock:
            gt = np.array(self.gt)
        k = int(np.argmin(np.abs(gt[:, 0] - t)))
        return gt[k, 1:], abs(gt[k, 0] - t)

    def errors_since(self, t0):
        """(d [m], a [rad]) of every /amcl_pose stamped after t0 against ground truth."""
        with self.lock:
            poses = [a for a in self.amcl if a[0] > t0]
        out = []
        for t, x, y, th in poses:
            truth, dt = self.truth_at(t)
            if dt < 0.05:
                out.append((np.hypot(x - truth[0], y - truth[1]), abs(wrap_angle(th - truth[2]))))
        return np.array(out).reshape(-1, 2)


class AmclTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("amcl_localization_test")
        cls.rec = Recorder()
        cls.cmd = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        for name in ("request_nomotion_update", "global_localization"):
            rospy.wait_for_service(name, timeout=120.0)
        cls.nomotion = rospy.ServiceProxy("request_nomotion_update", Empty)
        cls.global_loc = rospy.ServiceProxy("global_localization", Empty)
        deadline = rospy.Time.now() + rospy.Duration(60.0)
        while not (cls.rec.gt and cls.rec.amcl) and rospy.Time.now() < deadline:
            rospy.sleep(0.1)

    def drive(self, vx, vy, wz, duration):
        tw = Twist()
        tw.linear.x, tw.linear.y, tw.angular.z = vx, vy, wz
        end = rospy.Time.now() + rospy.Duration(duration)
        while rospy.Time.now() < end and not rospy.is_shutdown():
            self.cmd.publish(tw)
            rospy.sleep(0.05)
        self.cmd.publish(Twist())
        rospy.sleep(0.5)

    def settle(self, n=8):
        """n no-motion updates (one per scan at 5 Hz)."""
        for _ in range(n):
            self.nomotion()
            rospy.sleep(0.3)

    def latest_error(self, wait: float = POSE_WAIT):
        """The error of the latest /amcl_pose of the last second, or of the first one after it
        within ``wait`` [s, sim] (a loaded amcl publishes the update of a no-motion request
        late)."""
        t0 = rospy.Time.now().to_sec() - 1.0
        rospy.sleep(0.6)
        deadline = rospy.get_time() + wait
        e = self.rec.errors_since(t0)
        while not len(e) and rospy.get_time() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.1)
            e = self.rec.errors_since(t0)
        self.assertGreater(len(e), 0, f"no /amcl_pose in the last second nor {wait:.0f} s after")
        return e[-1]

    def tf_error(self):
        t = self.tf_buffer.lookup_transform("map", "base_footprint", rospy.Time(0),
                                            rospy.Duration(2.0))
        truth, _ = self.rec.truth_at(t.header.stamp.to_sec())
        tr = t.transform
        return (np.hypot(tr.translation.x - truth[0], tr.translation.y - truth[1]),
                abs(wrap_angle(_yaw(tr.rotation) - truth[2])))

    def report(self, what, d, a):
        print(f"AMCL {what}: error {d * 100:.1f} cm, {np.rad2deg(a):.2f} deg", flush=True)

    def test_localization(self):
        mode = rospy.get_param("~mode", "track")
        if mode == "global":
            self.run_global()
        else:
            self.run_track()

    def run_track(self):
        self.settle(10)
        d, a = self.latest_error()
        self.report("after initial-pose convergence", d, a)
        self.assertLess(d, TOL_D)
        self.assertLess(a, TOL_A)
        t0 = rospy.Time.now().to_sec()
        for vx, vy, wz, dur in ((0.25, 0.0, 0.0, 5.0), (0.0, 0.2, 0.0, 4.0), (0.0, 0.0, 0.6, 3.0),
                                (0.0, 0.0, -0.6, 3.0), (-0.15, -0.15, 0.0, 4.0),
                                (-0.2, 0.0, 0.3, 3.0)):
            self.drive(vx, vy, wz, dur)
        e = self.rec.errors_since(t0)
        self.assertGreater(len(e), 15, "too few filter updates while driving")
        worst = e.max(axis=0)
        self.report(f"worst while driving ({len(e)} updates, median "
                    f"{np.median(e[:, 0]) * 100:.1f} cm)", *worst)
        self.assertLess(worst[0], rospy.get_param("~drive_tol_d", 0.10))
        self.assertLess(worst[1], np.deg2rad(rospy.get_param("~drive_tol_a_deg", 5.0)))
        self.settle(5)
        d, a = self.latest_error()
        self.report("stopped after driving", d, a)
        self.assertLess(d, TOL_D)
        self.assertLess(a, TOL_A)
        d, a = self.tf_error()
        self.report("tf map->base_footprint", d, a)
        self.assertLess(d, TOL_D)
        self.assertLess(a, TOL_A)

    def run_global(self):
        self.settle(2)
        d0, _ = self.latest_error()
        self.assertGreater(d0, 1.0, "the initial pose should be wrong in this test")
        t0 = rospy.get_time()
        self.global_loc()
        rospy.sleep(1.0)
        with self.rec.lock:
            spread = [c for c in self.rec.clouds if c[0] >= t0 and c[2] > 5.0]
        self.assertTrue(spread, "particles not spread over the map")
        for _ in range(2):
            self.drive(0.0, 0.0, 0.5, 13.0)  # about one turn
            self.drive(0.15, 0.0, 0.0, 2.0)
            self.drive(-0.15, 0.0, 0.0, 2.0)
        self.settle(8)
        d, a = self.latest_error()
        self.report("after global localization", d, a)
        self.assertLess(d, TOL_D)
        self.assertLess(a, TOL_A)
        sizes = [c[1] for c in self.rec.clouds]
        print(f"AMCL particle cloud sizes: max {max(sizes)}, last {sizes[-1]}", flush=True)
        self.assertLess(sizes[-1], max(sizes), "KLD sampling did not shrink the set")


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "amcl_localization", AmclTest, sys.argv)
