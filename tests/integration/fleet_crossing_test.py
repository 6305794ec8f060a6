#!/usr/bin/env python3
"""Two robots of launch/fleet.launch, checked as a user sees them.

- names: every node of robotK/ (launch/robot.launch pushed into the namespace) publishes and
  subscribes only robotK/ topics and the shared ones (/clock, /tf, /tf_static, /rosout, /map),
  the ones each needs among them (robotK/cmd_vel from move_base to omni_ik, robotK/odom, ...);
  tf has map -> robotK/odom -> robotK/base_footprint;
- crossing: the robots face each other in a corridor and each is sent a goal past the other
  (actionlib on robotK/move_base, at the same time); both end SUCCEEDED within ~goal_timeout
  [s sim], each within ~xy_tol [m] of its goal by the simulator's ground truth, the simulator
  counts zero physics steps of robot-robot contact (/omni_sim/robot_contacts), and robot1's
  lidar saw robot2 (scan endpoints within 0.25 m of robot2's true centre).
~goals: {robotK: [x, y, yaw_deg]} (map = world frame).
"""
import json
import math
import threading
import unittest

import actionlib
import rosgraph
import rospy
import rostest
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from goals import goal_msg
from move_base_msgs.msg import MoveBaseAction
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

ROBOTS = ("robot1", "robot2")
SHARED = {"/clock", "/tf", "/tf_static", "/rosout", "/map"}
# resolved name -> (publisher node, subscriber node) that must be wired in each namespace
WIRED = (("cmd_vel", "move_base", "omni_ik"), ("odom", "omni_odometry", "move_base"),
         ("scan", None, "amcl"), ("scan", None, "move_base"),
         ("omni_car/joint_states", None, "omni_odometry"),
         ("omni_car/joint_states", None, "robot_state_publisher"),
         ("omni_car/front_left_joint_velocity_controller/command", "omni_ik", None),
         ("state_control", None, "navigation_sm"))


class FleetCrossingTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fleet_crossing_test")
        cls.goals = rospy.get_param("~goals")
        cls.goal_timeout = float(rospy.get_param("~goal_timeout", 120.0))
        cls.xy_tol = float(rospy.get_param("~xy_tol", 0.2))
        cls.lock = threading.Lock()
        cls.truth = {}
        cls.contacts = None
        cls.saw_other = 0                # robot1 scans with beams on robot2
        cls.min_gap = math.inf           # [m] between the robots' centres
        for name in ROBOTS:
            rospy.Subscriber(f"/{name}/ground_truth/odom", Odometry, cls.on_truth,
                             callback_args=name, queue_size=20)
        rospy.Subscriber("/robot1/scan", LaserScan, cls.on_scan, queue_size=2)
        rospy.Subscriber("/omni_sim/robot_contacts", String, cls.on_contacts, queue_size=5)
        cls.clients = {n: actionlib.SimpleActionClient(f"/{n}/move_base", MoveBaseAction)
                       for n in ROBOTS}
        for name, client in cls.clients.items():
            assert client.wait_for_server(rospy.Duration(90.0)), f"no {name}/move_base"
        cls.tf = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf)
        rospy.sleep(3.0)                 # AMCL settles, the costmaps fill

    @classmethod
    def on_truth(cls, msg, name):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        with cls.lock:
            cls.truth[name] = (p.x, p.y, 2.0 * math.atan2(q.z, q.w))
            if len(cls.truth) == 2:
                (x1, y1, _), (x2, y2, _) = cls.truth.values()
                cls.min_gap = min(cls.min_gap, math.hypot(x1 - x2, y1 - y2))

    @classmethod
    def on_scan(cls, msg):
        with cls.lock:
            if len(cls.truth) < 2:
                return
            x, y, yaw = cls.truth["robot1"]
            ox, oy, _ = cls.truth["robot2"]
        hits = 0
        for i, r in enumerate(msg.ranges):
            if math.isfinite(r):
                a = yaw + msg.angle_min + i * msg.angle_increment
                hits += math.hypot(x + r * math.cos(a) - ox, y + r * math.sin(a) - oy) < 0.25
        if hits >= 3:
            cls.saw_other += 1

    @classmethod
    def on_contacts(cls, msg):
        cls.contacts = json.loads(msg.data)

    def test_1_names_under_each_namespace(self):
        pubs, subs, _ = rosgraph.Master("/fleet_crossing_test").getSystemState()
        for name in ROBOTS:
            ns = f"/{name}/"
            for kind, table in (("publishes", pubs), ("subscribes", subs)):
                for topic, nodes in table:
                    for node in nodes:
                        if node.startswith(ns):
                            self.assertTrue(topic.startswith(ns) or topic in SHARED,
                                            f"{node} {kind} {topic}, outside {ns}")
            publishers = {t: set(n) for t, n in pubs}
            subscribers = {t: set(n) for t, n in subs}
            for topic, pub, sub in WIRED:
                if pub:
                    self.assertIn(ns + pub, publishers.get(ns + topic, ()), ns + topic)
                if sub:
                    self.assertIn(ns + sub, subscribers.get(ns + topic, ()), ns + topic)
            self.assertIn(ns + "amcl", subscribers.get("/map", ()), "amcl on the shared /map")
            self.assertIn(ns + "move_base", subscribers.get("/map", ()), "static layer on /map")
            for parent, child in (("map", "odom"), ("odom", "base_footprint"),
                                  ("base_footprint", "sensor_lidar")):
                parent = parent if parent == "map" else f"{name}/{parent}"
                self.assertTrue(self.tf.can_transform(parent, f"{name}/{child}", rospy.Time(0),
                                                      rospy.Duration(10.0)),
                                f"tf {parent} -> {name}/{child}")

    def test_2_crossing_without_contact(self):
        t0 = rospy.Time.now()
        for name, client in self.clients.items():
            client.send_goal(goal_msg(*self.goals[name]))
        for client in self.clients.values():
            left = self.goal_timeout - (rospy.Time.now() - t0).to_sec()
            client.wait_for_result(rospy.Duration(max(left, 1.0)))
        took = (rospy.Time.now() - t0).to_sec()
        rospy.sleep(1.0)                 # the last contact count and ground truth
        with self.lock:
            truth, gap, saw = dict(self.truth), self.min_gap, self.saw_other
        rospy.loginfo("fleet_crossing_test: %s after %.1f s sim; truth %s; closest centres "
                      "%.2f m; robot1 saw robot2 in %d scans; contacts %s",
                      {n: c.get_state() for n, c in self.clients.items()}, took,
                      {n: tuple(round(v, 3) for v in p) for n, p in truth.items()}, gap, saw,
                      self.contacts)
        for name, client in self.clients.items():
            self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED,
                             f"{name}: {client.get_goal_status_text()}")
            gx, gy, _ = self.goals[name]
            x, y, _ = truth[name]
            self.assertLess(math.hypot(x - gx, y - gy), self.xy_tol, f"{name} at {x}, {y}")
        self.assertEqual(self.contacts, {"robot1,robot2": 0}, "robot-robot contact steps")
        self.assertGreater(saw, 0, "robot1's lidar never saw robot2")


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "fleet_crossing", FleetCrossingTest)
