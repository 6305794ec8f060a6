#!/usr/bin/env python3
"""rostest node of patrol.test: the maze patrol through navigation_sm, move_base, amcl and the
simulator, judged on the ground truth (/ground_truth/odom, world frame = map frame).

~world (str): the SDF world (for the clearance); ~idle_at (int): the waypoint index during whose
goal "idle" is sent (once the robot is 0.7 m on its way); ~unreachable (int): the index that
must be skipped (-1: none); ~unreachable_goal ([x, y, deg]): set_goal_action's failing goal;
~xy_allowance [m] / ~yaw_allowance [rad]: localisation error allowed on top of move_base's goal
tolerances (the check is on the ground truth).
"""
import math
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseActionResult
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from sm_watch import SmWatcher, run_set_goal_action

from omni_common.se2 import wrap_angle, yaw_from_quaternion
from omni_navigation.costmap.footprint import parse_footprint
from omni_navigation.navigation_sm import load_waypoints
from omni_sim.sdf_world import distance_to_walls, load_world, world_footprints

STOPPED_SPEED = 0.02  # [m/s]


class GroundTruth:
    """Latest ground-truth pose and speed, and the minimum footprint clearance so far."""

    def __init__(self, world, footprint):
        self.shapes = world_footprints(load_world(world))
        poly = np.asarray(footprint, dtype=float)
        edges = [poly[i] + t * (poly[(i + 1) % len(poly)] - poly[i])
                 for i in range(len(poly)) for t in np.linspace(0.0, 1.0, 12, endpoint=False)]
        self.outline = np.array(edges)  # footprint boundary, every ~1 cm, body frame
        self.lock = threading.Lock()
        self.pose, self.speed, self.min_clearance, self.worst = None, 0.0, math.inf, None
        self.samples = 0
        rospy.Subscriber('/ground_truth/odom', Odometry, self.on_odom, queue_size=20)

    def on_odom(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
        speed = math.hypot(msg.twist.twist.linear.x, msg.twist.twist.linear.y)
        with self.lock:
            self.pose, self.speed = (p.x, p.y, yaw), speed
            self.samples += 1
            check = self.samples % 5 == 0  # 20 Hz of the 100 Hz stream is enough
        if check:
            c, s = math.cos(yaw), math.sin(yaw)
            pts = self.outline @ np.array([[c, s], [-s, c]]) + np.array([p.x, p.y])
            clearance = float(distance_to_walls(self.shapes, pts).min())
            with self.lock:
                if clearance < self.min_clearance:
                    self.min_clearance, self.worst = clearance, (p.x, p.y, yaw)

    def get(self):
        with self.lock:
            return self.pose, self.speed


class TestPatrol(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_patrol')
        cls.world = rospy.get_param('~world')
        cls.idle_at = int(rospy.get_param('~idle_at', 1))
        cls.unreachable = int(rospy.get_param('~unreachable', 3))
        cls.xy_allow = float(rospy.get_param('~xy_allowance', 0.10))
        cls.yaw_allow = float(rospy.get_param('~yaw_allowance', 0.15))
        cls.unreachable_goal = [str(v) for v in rospy.get_param('~unreachable_goal', [7, 3, -30])]
        cls.watch = SmWatcher()
        cls.results, cls.lock = [], threading.Lock()
        rospy.Subscriber('/move_base/result', MoveBaseActionResult, cls.on_result)
        cls.reached_poses = {}
        cls.t_start = None

    @classmethod
    def on_result(cls, msg):
        with cls.lock:
            cls.results.append((msg.status.status, msg.status.text))

    def setUp(self):
        self.w = self.watch

    def wait_ready(self):
        w = self.w
        w.wait_for(lambda: w.active_state() == 'IDLE', 120.0, 'navigation_sm in IDLE')
        w.wait_for(lambda: rospy.has_param('/move_base/local_costmap/footprint'), 120.0,
                   'move_base parameters')
        # a list, or its string form (as dynamic_reconfigure writes it back, like costmap_2d)
        footprint = parse_footprint(rospy.get_param('/move_base/local_costmap/footprint'))
        self.__class__.gt = GroundTruth(self.world, footprint)
        w.wait_for(lambda: self.gt.get()[0] is not None, 60.0, 'ground truth')
        sm_path = rospy.get_param('/navigation_sm/waypoints')
        self.__class__.waypoints = load_waypoints(sm_path)
        dwa = '/move_base/DWAPlannerROS/'
        self.__class__.xy_tol = float(rospy.get_param(dwa + 'xy_goal_tolerance', 0.1))
        self.__class__.yaw_tol = float(rospy.get_param(dwa + 'yaw_goal_tolerance', 0.1))

    def track_reached(self, stop_event):
        """Record the ground-truth pose at each 'reached' event (runs in a thread)."""
        seen = 0
        while not stop_event.is_set():
            new = self.w.progress_since(seen)
            seen += len(new)
            for p in new:
                if p.get('event') == 'reached':
                    pose, speed = self.gt.get()
                    self.reached_poses.setdefault(p['index'], (pose, speed))
            time.sleep(0.02)

    def test_1_patrol(self):
        self.wait_ready()
        w, gt = self.w, self.gt
        stop = threading.Event()
        threading.Thread(target=self.track_reached, args=(stop,), daemon=True).start()
        t0 = time.monotonic()
        sim_t0 = rospy.get_time()
        w.send('waypoint')

        # -- "idle" in the middle of the goal of waypoint idle_at, once the robot moves
        k = self.idle_at
        w.wait_for(lambda: w.last_progress().get('index') == k
                   and w.last_progress().get('goal_active'), 240.0, f'goal of waypoint {k}')
        start = gt.get()[0]

        def under_way():
            pose, speed = gt.get()
            return speed > 0.1 and math.hypot(pose[0] - start[0], pose[1] - start[1]) > 0.7
        w.wait_for(under_way, 120.0, f'robot 0.7 m on its way to waypoint {k}')
        w.send('idle')
        w.wait_for(lambda: w.active_state() == 'IDLE', 5.0, 'IDLE after "idle"')
        w.wait_for(lambda: any(s == GoalStatus.PREEMPTED for s, _ in self.results), 5.0,
                   'move_base goal PREEMPTED')
        w.wait_for(lambda: gt.get()[1] < STOPPED_SPEED, 5.0, 'robot stopped')
        p_stop = gt.get()[0]
        rospy.sleep(2.0)
        p_later = gt.get()[0]
        drift = math.hypot(p_later[0] - p_stop[0], p_later[1] - p_stop[1])
        self.assertLess(drift, 0.03, f'robot moved {drift:.3f} m while idle')
        self.assertEqual(w.last_progress()['index'], k)
        n_msgs = w.count()

        # -- "waypoint" resumes the same waypoint
        w.send('waypoint')
        w.wait_for(lambda: any(p.get('event') == 'sent' for p in w.progress_since(n_msgs)),
                   10.0, 'goal sent after resume')
        first_sent = next(p for p in w.progress_since(n_msgs) if p.get('event') == 'sent')
        self.assertEqual(first_sent['index'], k)

        # -- the rest of the patrol (loop false: ends in IDLE)
        w.wait_for(lambda: 'finished' in w.events(), 500.0, 'the end of the patrol')
        stop.set()
        wall, sim = time.monotonic() - t0, rospy.get_time() - sim_t0
        p = w.last_progress()
        n = len(self.waypoints)
        expected_reached = [0 if i == self.unreachable else 1 for i in range(n)]
        expected_skipped = [1 if i == self.unreachable else 0 for i in range(n)]
        errors = self.reach_errors()
        rospy.loginfo('patrol: %.1f s wall, %.1f s sim; reached %s skipped %s; min footprint '
                      'clearance %.3f m at %s; goal errors (xy m, yaw rad) %s', wall, sim,
                      p['reached_by_index'], p['skipped_by_index'], gt.min_clearance, gt.worst,
                      {i: (round(e[0], 3), round(e[1], 3)) for i, e in errors.items()})
        print(f'PATROL wall={wall:.1f}s sim={sim:.1f}s min_clearance={gt.min_clearance:.3f}m '
              f'errors={errors}', flush=True)
        self.assertEqual(p['reached_by_index'], expected_reached)
        self.assertEqual(p['skipped_by_index'], expected_skipped)
        self.assertGreater(gt.min_clearance, 0.0, f'contact at {gt.worst}')
        for i, (dxy, dyaw) in errors.items():
            self.assertLessEqual(dxy, self.xy_tol + self.xy_allow, f'waypoint {i}: {dxy:.3f} m')
            self.assertLessEqual(dyaw, self.yaw_tol + self.yaw_allow,
                                 f'waypoint {i}: {dyaw:.3f} rad')

        # -- the skip and its reason in the log
        skipped = [m for m in w.log_lines(Log.WARN) if 'skipped' in m]
        self.assertEqual(len(skipped), 1 if self.unreachable >= 0 else 0, skipped)
        if self.unreachable >= 0:
            self.assertIn(f'waypoint {self.unreachable}', skipped[0])
            self.assertIn('after 3 attempts: ABORTED', skipped[0])

    def reach_errors(self):
        out = {}
        for i, (pose, _) in sorted(self.reached_poses.items()):
            wp = self.waypoints[i]
            out[i] = (math.hypot(pose[0] - wp.x, pose[1] - wp.y),
                      abs(float(wrap_angle(pose[2] - math.radians(wp.yaw_deg)))))
        return out

    def test_2_set_goal_action_exit_codes(self):
        pose = self.gt.get()[0]
        x, y = pose[0] - 0.8, pose[1]  # 0.8 m west of where the patrol ended (5, 0): free
        code, out = run_set_goal_action([f'{x:.2f}', f'{y:.2f}', '180', '--timeout', '90'], 180)
        self.assertEqual(code, 0, out)
        self.assertIn('result: SUCCEEDED', out)
        code, out = run_set_goal_action([*self.unreachable_goal, '--timeout', '90'], 180)
        self.assertEqual(code, 1, out)
        self.assertIn('result: ABORTED', out)


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'patrol', TestPatrol)
