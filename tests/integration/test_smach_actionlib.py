#!/usr/bin/env python3
"""rostest node of smach_ros.test: smach_ros.SimpleActionState against fake_move_base (goals
succeed after 1.5 s of ROS time; x > 8 m is ABORTED with a text; a cancel gives PREEMPTED), and
a machine served by smach_ros.ActionServerWrapper (action 'smach_wrapped', MoveBaseAction)."""
import json
import math
import threading
import time
import unittest

import actionlib
import rospy
import rostest
import smach
import smach_ros
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseGoal, MoveBaseResult
from std_msgs.msg import String

from omni_common.conversions import pose_stamped


@smach.cb_interface(input_keys=['x', 'y'])
def goal_from_userdata(ud, goal):
    return MoveBaseGoal(target_pose=pose_stamped((ud.x, ud.y, math.pi / 2), 'map',
                                                 rospy.Time.now()))


class Recorder:
    """A result_cb that records what it is given (declares output key 'status')."""

    def __init__(self, outcome=None):
        self.calls = []
        self.outcome = outcome
        self.cb = smach.cb_interface(output_keys=['status'],
                                     outcomes=[outcome] if outcome else [])(self._cb)

    def _cb(self, ud, status, result):
        self.calls.append((status, type(result).__name__))
        ud.status = status
        return self.outcome


class TestSimpleActionState(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_smach_actionlib')
        cls.goals, cls.lock = [], threading.Lock()
        rospy.Subscriber('/fake_move_base/goals', String, cls._on_goal)

    @classmethod
    def tearDownClass(cls):
        rospy.signal_shutdown('done')  # the wrapper's action server thread is not a daemon

    @classmethod
    def _on_goal(cls, msg):
        with cls.lock:
            cls.goals.append(json.loads(msg.data))

    def wait_goals(self, n, timeout=5.0):
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            with self.lock:
                if len(self.goals) >= n:
                    return list(self.goals)
            time.sleep(0.02)
        self.fail(f'fake_move_base reported {len(self.goals)} goals, expected {n}')

    def machine(self, state, x, y):
        """The state inside a StateMachine with userdata x, y; outcomes pass through."""
        sm = smach.StateMachine(outcomes=list(state.get_registered_outcomes()))
        sm.userdata.x, sm.userdata.y = x, y
        with sm:
            smach.StateMachine.add('MOVE_BASE', state)
        return sm

    def state(self, **kwargs):
        kwargs.setdefault('goal_cb', goal_from_userdata)
        kwargs.setdefault('server_wait_timeout', 10.0)
        return smach_ros.SimpleActionState('move_base', MoveBaseAction, **kwargs)

    def test_1_succeeded_with_goal_cb_result_cb_and_result_key(self):
        rec = Recorder()
        state = self.state(result_cb=rec.cb, result_key='result')
        self.assertEqual(set(state.get_registered_output_keys()), {'status', 'result'})
        n = len(self.goals)
        sm = self.machine(state, 1.0, 2.0)
        t0 = rospy.get_time()
        self.assertEqual(sm.execute(), 'succeeded')
        self.assertGreaterEqual(rospy.get_time() - t0, 1.4)  # the fake's 1.5 s goal
        self.assertEqual(rec.calls, [(GoalStatus.SUCCEEDED, 'MoveBaseResult')])
        self.assertEqual(sm.userdata.status, GoalStatus.SUCCEEDED)
        self.assertIsInstance(sm.userdata.result, MoveBaseResult)
        goal = self.wait_goals(n + 1)[n]
        self.assertEqual((goal['x'], goal['y'], goal['result']), (1.0, 2.0, 'SUCCEEDED'))
        self.assertAlmostEqual(goal['yaw_deg'], 90.0, places=6)
        self.assertEqual(state.get_goal_status_text(), 'goal reached')

    def test_2_aborted_goal_keeps_the_servers_text(self):
        rec = Recorder()
        state = self.state(result_cb=rec.cb)
        self.assertEqual(self.machine(state, 9.0, 0.0).execute(), 'aborted')
        self.assertEqual(rec.calls, [(GoalStatus.ABORTED, 'MoveBaseResult')])
        self.assertIn('no path to the goal', state.get_goal_status_text())

    def test_3_preempted_while_active_cancels_the_goal(self):
        state = self.state()
        n = len(self.goals)
        sm = self.machine(state, 1.0, 0.0)
        result = {}
        thread = threading.Thread(target=lambda: result.setdefault('o', sm.execute()))
        thread.start()
        time.sleep(0.5)
        t0 = time.monotonic()
        sm.request_preempt()
        thread.join(5.0)
        self.assertEqual(result.get('o'), 'preempted')
        self.assertLess(time.monotonic() - t0, 1.0)
        self.assertFalse(state.preempt_requested() or sm.preempt_requested())  # serviced
        self.assertEqual(self.wait_goals(n + 1)[n]['result'], 'PREEMPTED')

    def test_4_exec_timeout_cancels_the_goal_and_aborts(self):
        state = self.state(exec_timeout=rospy.Duration(0.5))
        n = len(self.goals)
        t0 = rospy.get_time()
        self.assertEqual(self.machine(state, 1.0, 0.0).execute(), 'aborted')
        self.assertLess(rospy.get_time() - t0, 1.4)  # before the fake would have succeeded
        self.assertEqual(self.wait_goals(n + 1)[n]['result'], 'PREEMPTED')

    def test_5_no_server_aborts_after_server_wait_timeout(self):
        state = smach_ros.SimpleActionState('no_such_server', MoveBaseAction,
                                            server_wait_timeout=1.0)
        t0 = time.monotonic()
        self.assertEqual(state.execute(smach.UserData()), 'aborted')
        self.assertGreaterEqual(time.monotonic() - t0, 1.0)

    def test_6_result_cb_outcome_and_preempt_before_sending(self):
        rec = Recorder(outcome='custom')
        state = self.state(result_cb=rec.cb)
        self.assertIn('custom', state.get_registered_outcomes())
        self.assertEqual(self.machine(state, 1.0, 0.0).execute(), 'custom')
        n = len(self.goals)
        state = self.state()
        state.request_preempt()
        self.assertEqual(state.execute(smach.UserData()), 'preempted')
        time.sleep(0.5)
        self.assertEqual(len(self.goals), n)  # nothing sent

    def test_7_bad_specifications_are_invalid_state_errors(self):
        with self.assertRaisesRegex(smach.InvalidStateError, 'Goal slots'):
            smach_ros.SimpleActionState('move_base', MoveBaseAction, goal_slots=['nope'])
        with self.assertRaisesRegex(smach.InvalidStateError, 'IS NOT a function'):
            smach_ros.SimpleActionState('move_base', MoveBaseAction, result_cb='nope')

    def test_8_action_server_wrapper_runs_the_machine_per_goal(self):
        @smach.cb_interface(input_keys=['action_goal'], output_keys=['action_feedback'],
                            outcomes=['go', 'bad'])
        def check(ud):
            ud.action_feedback = MoveBaseFeedback(base_position=ud.action_goal.target_pose)
            return 'bad' if ud.action_goal.target_pose.pose.position.x > 8.0 else 'go'

        class Hold(smach.State):  # 0.2 s, or until preempted; x == 5: for ever
            def __init__(self):
                super().__init__(outcomes=['done', 'preempted'], input_keys=['action_goal'])

            def execute(self, ud):
                t0 = time.monotonic()
                forever = ud.action_goal.target_pose.pose.position.x == 5.0
                while forever or time.monotonic() - t0 < 0.2:
                    if self.preempt_requested():
                        self.service_preempt()
                        return 'preempted'
                    time.sleep(0.01)
                return 'done'

        sm = smach.StateMachine(outcomes=['succeeded', 'aborted', 'preempted'],
                                input_keys=['action_goal'], output_keys=['action_feedback'])
        with sm:
            smach.StateMachine.add('CHECK', smach.CBState(check),
                                   transitions={'go': 'HOLD', 'bad': 'aborted'})
            smach.StateMachine.add('HOLD', Hold(), transitions={'done': 'succeeded'})
        smach_ros.ActionServerWrapper('smach_wrapped', MoveBaseAction, sm,
                                      succeeded_outcomes=['succeeded'],
                                      aborted_outcomes=['aborted'],
                                      preempted_outcomes=['preempted']).run_server()
        client = actionlib.SimpleActionClient('smach_wrapped', MoveBaseAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(10.0)))
        feedback = []

        def send(x):
            goal = MoveBaseGoal(target_pose=goal_from_userdata(
                smach.UserData(x=x, y=0.0), None).target_pose)
            client.send_goal(goal, feedback_cb=feedback.append)

        send(1.0)
        self.assertTrue(client.wait_for_result(rospy.Duration(10.0)))
        self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED)
        self.assertEqual(feedback[-1].base_position.pose.position.x, 1.0)
        send(9.0)
        self.assertTrue(client.wait_for_result(rospy.Duration(10.0)))
        self.assertEqual(client.get_state(), GoalStatus.ABORTED)
        send(5.0)
        time.sleep(0.5)
        client.cancel_goal()
        self.assertTrue(client.wait_for_result(rospy.Duration(10.0)))
        self.assertEqual(client.get_state(), GoalStatus.PREEMPTED)


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'smach_actionlib', TestSimpleActionState)
