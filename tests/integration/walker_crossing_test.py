#!/usr/bin/env python3
"""rostest node of walker_crossing.test: one move_base goal across a walker's line, judged on
the simulator's ground truth.

~world (str): the SDF world; ~goal ([x, y, yaw_deg]) in map (= world) frame; ~goal_timeout
[s] sim; ~xy_allowance [m]: localisation error allowed on top of xy_goal_tolerance;
~min_walker_clearance [m]: the least gap allowed between the robot's outline and the walker
(default 0: no contact).
Checks: the goal SUCCEEDED within the timeout and ended within the tolerance; no message on
/omni_sim/actor_contacts (pybullet's contact points); the robot's real outline never reached the
walker's cylinder (/omni_sim/actors against /ground_truth/odom) nor a wall; the walker did come
within 1 m of the robot (the crossing happened).
"""
import math
import threading
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseArray
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from std_msgs.msg import String

from omni_common.se2 import quaternion_from_yaw, transform_points
from omni_eval.ground_truth_ros import GroundTruthTrack
from omni_sim.sdf_world import load_world


class WalkerWatch:
    """The smallest distance from the robot's real outline to the walkers' cylinders, and the
    simulator's robot-walker contact messages."""

    def __init__(self, track, radii):
        self.track, self.radii, self.lock = track, radii, threading.Lock()
        self.min_clearance, self.worst, self.contacts = math.inf, None, []
        rospy.Subscriber('/omni_sim/actors', PoseArray, self.on_actors, queue_size=5)
        rospy.Subscriber('/omni_sim/actor_contacts', String,
                         lambda m: self.contacts.append((rospy.get_time(), m.data)),
                         queue_size=20)

    def on_actors(self, msg):
        poses = self.track.poses()
        if not len(poses):
            return
        pose = poses[-1, 1:4]
        outline = transform_points(pose, self.track.outline)
        walkers = np.array([[p.position.x, p.position.y] for p in msg.poses]).reshape(-1, 2)
        d = (np.linalg.norm(outline[:, None, :] - walkers[None], axis=-1)
             - self.radii[None, :len(walkers)]).min()
        with self.lock:
            if d < self.min_clearance:
                self.min_clearance = float(d)
                self.worst = tuple(round(float(v), 3) for v in (*pose, *walkers[0]))


class TestWalkerCrossing(unittest.TestCase):
    def test_goal_across_the_walkers_line(self):
        rospy.init_node('walker_crossing_test')
        world = rospy.get_param('~world')
        gx, gy, gyaw = (float(v) for v in rospy.get_param('~goal'))
        timeout = float(rospy.get_param('~goal_timeout', 90.0))
        allowance = float(rospy.get_param('~xy_allowance', 0.1))
        track = GroundTruthTrack(world, every=1)
        radii = np.array([a.body_size[0] for a in load_world(world).actors])
        watch = WalkerWatch(track, radii)
        client = actionlib.SimpleActionClient('move_base', MoveBaseAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(120.0)), 'no move_base')
        rospy.sleep(3.0)  # AMCL settles on the initial pose
        # the goal at a fixed sim time, so that the walker (scripted in sim time) crosses the
        # robot's way at the same point of its drive however long the stack took to start
        send_at = float(rospy.get_param('~send_at', 20.0))
        late = rospy.get_time() - send_at
        self.assertLess(late, 0.0, f'the stack was up only {late:.1f} s after ~send_at '
                                   f'({send_at} s sim): the crossing would not be the one scripted')
        while rospy.get_time() < send_at and not rospy.is_shutdown():
            rospy.sleep(0.02)
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = 'map'
        goal.target_pose.header.stamp = rospy.Time.now()
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = gx, gy
        q = quaternion_from_yaw(math.radians(gyaw))
        o = goal.target_pose.pose.orientation
        o.x, o.y, o.z, o.w = q
        t0 = rospy.get_time()
        client.send_goal(goal)
        finished = client.wait_for_result(rospy.Duration(timeout))
        sim = rospy.get_time() - t0
        state = client.get_state()
        pose = track.poses()[-1]
        err = math.hypot(pose[1] - gx, pose[2] - gy)
        tol = float(rospy.get_param('/move_base/DWAPlannerROS/xy_goal_tolerance', 0.1))
        figures = track.figures(since=t0)
        summary = (f'WALKER_CROSSING state={state} '
                   f'sim={sim:.1f}s goal_err={err:.3f}m min_walker_clearance='
                   f'{watch.min_clearance:.3f}m at {watch.worst} walker_contacts='
                   f'{len(watch.contacts)} wall_contacts={figures["contacts"]} '
                   f'min_wall_clearance={figures["min_clearance_m"]:.3f}m')
        print(summary, flush=True)
        rospy.loginfo(summary)
        self.assertTrue(finished, f'no result within {timeout:.0f} s sim: {summary}')
        self.assertEqual(state, GoalStatus.SUCCEEDED, summary)
        self.assertLessEqual(err, tol + allowance, summary)
        self.assertEqual(watch.contacts, [], summary)
        least = float(rospy.get_param("~min_walker_clearance", 0.0))
        self.assertGreater(watch.min_clearance, least, summary)
        self.assertEqual(figures['contacts'], 0, summary)
        self.assertLess(watch.min_clearance, 1.0, f'the walker never came near: {summary}')


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'walker_crossing', TestWalkerCrossing)
