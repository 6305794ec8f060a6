#!/usr/bin/env python3
"""rostest node of navigation_sm_fake.test: navigation_sm and set_goal_action on a real master
against fake_move_base (goals succeed after 1.5 s; x > 8 m is aborted).

Waypoints (tests/integration/fake.waypoints.yaml): 0 (1, 0), 1 (2, 1), 2 (9, 9) unreachable,
3 (0, 0); loop false, max_retries 2. The tests run in name order and build on each other.
"""
import json
import subprocess
import threading
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log
from sm_watch import SmWatcher, run_set_goal_action
from smach_ros.introspection import decode_userdata
from std_msgs.msg import String

WAYPOINTS = [(1.0, 0.0), (2.0, 1.0), (9.0, 9.0), (0.0, 0.0)]


class TestNavigationSmFake(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_navigation_sm_fake')
        cls.watch = SmWatcher()
        cls.goals, cls.goals_lock = [], threading.Lock()
        rospy.Subscriber('/fake_move_base/goals', String, cls._on_goal)

    @classmethod
    def _on_goal(cls, msg):
        with cls.goals_lock:
            cls.goals.append(json.loads(msg.data))

    def fake_goals(self):
        with self.goals_lock:
            return list(self.goals)

    def test_1_starts_in_idle_and_rejects_unknown_words(self):
        w = self.watch
        w.wait_for(lambda: w.active_state() == 'IDLE', 30.0, 'IDLE')
        w.send('patrol')
        w.wait_for(lambda: any("'patrol'" in m and "accepted words are 'idle', 'waypoint'" in m
                               for m in w.log_lines(Log.WARN)), 10.0, 'rejection warning')
        rospy.sleep(0.5)
        self.assertEqual(w.active_state(), 'IDLE')
        self.assertEqual(self.fake_goals(), [])

    def test_2_idle_cancels_the_goal_and_waypoint_resumes_at_the_same_index(self):
        w = self.watch
        w.send('waypoint')
        w.wait_for(lambda: w.last_progress().get('reached') == 1
                   and w.last_progress().get('event') == 'sent', 20.0, 'goal of waypoint 1')
        self.assertEqual(w.last_progress()['index'], 1)
        rospy.sleep(0.5)  # the goal (1.5 s) is executing on the fake server
        w.send('idle')
        w.wait_for(lambda: w.active_state() == 'IDLE', 5.0, 'IDLE after "idle"')
        w.wait_for(lambda: len(self.fake_goals()) == 2, 5.0, 'fake server result of goal 1')
        goal = self.fake_goals()[1]
        self.assertEqual((goal['x'], goal['y'], goal['result']), (2.0, 1.0, 'PREEMPTED'))
        self.assertEqual(w.last_progress()['index'], 1)  # index kept
        rospy.sleep(1.0)
        self.assertEqual(len(self.fake_goals()), 2)  # nothing sent while idle
        w.send('waypoint')
        w.wait_for(lambda: len(self.fake_goals()) >= 3, 10.0, 'resumed goal')
        goal = self.fake_goals()[2]
        self.assertEqual((goal['x'], goal['y'], goal['result']), (2.0, 1.0, 'SUCCEEDED'))

    def test_3_unreachable_waypoint_is_skipped_after_the_retries(self):
        w = self.watch
        w.wait_for(lambda: 'finished' in w.events(), 30.0, 'finished')
        w.wait_for(lambda: w.active_state() == 'IDLE', 5.0, 'IDLE after the last waypoint')
        p = w.last_progress()
        self.assertEqual((p['reached'], p['skipped']), (3, 1))
        self.assertEqual(p['skipped_by_index'], [0, 0, 1, 0])
        results = [(g['x'], g['result']) for g in self.fake_goals()]
        self.assertEqual(results[3:], [(9.0, 'ABORTED')] * 3 + [(0.0, 'SUCCEEDED')])
        skipped = [m for m in w.log_lines(Log.WARN) if 'skipped' in m]
        self.assertEqual(len(skipped), 1, skipped)
        self.assertIn("waypoint 2 'unreachable'", skipped[0])
        self.assertIn('after 3 attempts: ABORTED: no path to the goal', skipped[0])
        retries = [m for m in w.log_lines(Log.WARN) if 'retry' in m]
        self.assertEqual(len(retries), 2, retries)

    def test_4_introspection_shows_states_and_transitions(self):
        w = self.watch
        w.wait_for(lambda: w.structure() is not None, 10.0, 'the structure heartbeat')
        structure = w.structure()
        self.assertEqual(list(structure.children), ['IDLE', 'WAYPOINT_LOOP'])
        edges = set(zip(structure.internal_outcomes, structure.outcomes_from,
                        structure.outcomes_to, strict=True))
        self.assertLessEqual({('to_waypoint_loop', 'IDLE', 'WAYPOINT_LOOP'),
                              ('to_idle', 'WAYPOINT_LOOP', 'IDLE')}, edges)
        status = w.root_statuses()
        taken = [s.info for s in status if s.info.startswith('TRANSITION')]
        self.assertEqual(taken, ['TRANSITION: IDLE --to_waypoint_loop--> WAYPOINT_LOOP',
                                 'TRANSITION: WAYPOINT_LOOP --to_idle--> IDLE',
                                 'TRANSITION: IDLE --to_waypoint_loop--> WAYPOINT_LOOP',
                                 'TRANSITION: WAYPOINT_LOOP --to_idle--> IDLE'])
        self.assertTrue(all(s.path == '/SM_ROOT' and 'progress' in decode_userdata(s.local_data)
                            for s in status))
        self.assertEqual(decode_userdata(status[-1].local_data)['progress']['reached'], 3)

    def test_5_set_goal_action_exit_codes(self):
        code, out = run_set_goal_action(['1.5', '-0.5', '-30', '--timeout', '20'], 60)
        self.assertEqual(code, 0, out)
        self.assertIn('result: SUCCEEDED', out)
        self.assertIn('feedback: x=', out)
        code, out = run_set_goal_action(['9', '9', '0', '--timeout', '20'], 60)
        self.assertEqual(code, 1, out)
        self.assertIn('result: ABORTED (no path to the goal', out)
        code, out = run_set_goal_action(['1', 'two', '0'], 60)
        self.assertEqual(code, 2, out)
        self.assertIn('usage: set_goal_action', out)
        code, out = run_set_goal_action(['1', '0', '0', '--action', 'no_such_server',
                                         '--server-timeout', '1'], 60)
        self.assertEqual(code, 3, out)
        self.assertIn("action server 'no_such_server' not available", out)

    def test_6_bad_parameters_exit_non_zero_naming_the_parameter(self):
        for name, remap, needle in (
                ('bad_sm_1', '_max_retries:=-1',
                 '~max_retries = -1 is out of range: accepted an integer in [0, 100]'),
                ('bad_sm_2', '_waypoints:=/nonexistent.yaml', 'cannot read waypoints')):
            proc = subprocess.run(['rosrun', 'omni_navigation', 'navigation_sm',
                                   f'__name:={name}', remap],
                                  capture_output=True, text=True, timeout=60)
            self.assertEqual(proc.returncode, 1, proc.stdout + proc.stderr)
            self.assertIn(needle, proc.stdout + proc.stderr)


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'navigation_sm_fake', TestNavigationSmFake)
