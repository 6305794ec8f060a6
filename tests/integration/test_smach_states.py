#!/usr/bin/env python3
"""rostest node of smach_ros.test: smach_ros.MonitorState on a topic published by this test
(std_msgs/Int32 on /smach_monitor/value), ServiceState against a service of this test
(std_srvs/SetBool on /smach_states/switch) and ConditionState."""
import threading
import time
import unittest

import rospy
import rostest
import smach
import smach_ros
from std_msgs.msg import Int32
from std_srvs.srv import SetBool, SetBoolRequest, SetBoolResponse

TOPIC = '/smach_monitor/value'
SERVICE = '/smach_states/switch'


class TestSmachStates(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_smach_states')
        cls.pub = rospy.Publisher(TOPIC, Int32, queue_size=10)
        cls.requests = []
        rospy.Service(SERVICE, SetBool, cls._on_switch)

    @classmethod
    def _on_switch(cls, req):
        cls.requests.append(req.data)
        return SetBoolResponse(success=req.data, message='on' if req.data else 'off')

    def run_state(self, state, values, ud=None, preempt_after=None):
        """Run ``state`` in a thread, publish ``values`` (0.1 s apart) once it subscribed;
        its outcome."""
        ud = ud if ud is not None else smach.UserData()
        result = {}
        t0 = time.monotonic()
        while self.pub.get_num_connections() > 0:  # the last monitor's subscription is gone
            self.assertLess(time.monotonic() - t0, 5.0, 'a subscription stayed')
            time.sleep(0.01)
        thread = threading.Thread(target=lambda: result.setdefault('o', state.execute(ud)))
        thread.start()
        while self.pub.get_num_connections() == 0:
            self.assertLess(time.monotonic() - t0, 5.0, 'the monitor did not subscribe')
            time.sleep(0.01)
        for value in values:
            self.pub.publish(Int32(data=value))
            time.sleep(0.1)
        if preempt_after is not None:
            time.sleep(preempt_after)
            state.request_preempt()
        thread.join(5.0)
        self.assertFalse(thread.is_alive())
        return result['o']

    def test_1_a_failing_message_ends_it_invalid(self):
        seen = []

        def below_five(ud, msg):
            seen.append(msg.data)
            return msg.data < 5

        state = smach_ros.MonitorState(TOPIC, Int32, below_five)
        self.assertEqual(self.run_state(state, [1, 2, 3, 7, 8]), 'invalid')
        self.assertEqual(seen, [1, 2, 3, 7])  # not called after the decision

    def test_2_max_checks_passing_messages_end_it_valid(self):
        seen = []
        state = smach_ros.MonitorState(TOPIC, Int32, lambda ud, m: seen.append(m.data) or True,
                                       max_checks=3)
        self.assertEqual(self.run_state(state, [4, 5, 6, 7]), 'valid')
        self.assertEqual(seen, [4, 5, 6])

    def test_3_preempt_ends_it_preempted_and_unsubscribes(self):
        state = smach_ros.MonitorState(TOPIC, Int32, lambda ud, m: True)
        self.assertEqual(self.run_state(state, [1], preempt_after=0.2), 'preempted')
        self.assertFalse(state.preempt_requested())
        t0 = time.monotonic()
        while self.pub.get_num_connections() and time.monotonic() - t0 < 3.0:
            time.sleep(0.05)
        self.assertEqual(self.pub.get_num_connections(), 0)

    def test_4_the_condition_uses_userdata_and_an_error_ends_it_invalid(self):
        @smach.cb_interface(input_keys=['limit'], output_keys=['last'])
        def under_limit(ud, msg):
            ud.last = msg.data
            if msg.data == 99:
                raise RuntimeError('bad value')
            return msg.data < ud.limit

        state = smach_ros.MonitorState(TOPIC, Int32, under_limit)
        self.assertEqual(set(state.get_registered_input_keys()), {'limit'})
        sm = smach.StateMachine(outcomes=['valid', 'invalid', 'preempted'])
        sm.userdata.limit = 10
        with sm:
            smach.StateMachine.add('MONITOR', state)
        self.assertEqual(self.run_state(sm, [3, 12]), 'invalid')
        self.assertEqual(sm.userdata.last, 12)
        self.assertEqual(self.run_state(smach_ros.MonitorState(TOPIC, Int32, under_limit),
                                        [99], ud=smach.UserData(limit=100)), 'invalid')


    def test_5_service_state_request_slots_response_cb_and_key(self):
        @smach.cb_interface(outcomes=['refused'], output_keys=['text'])
        def response_cb(ud, response):
            ud.text = response.message
            return None if response.success else 'refused'

        def state():
            return smach_ros.ServiceState(SERVICE, SetBool, request_slots=['data'],
                                          response_cb=response_cb, response_key='response')

        sm = smach.StateMachine(outcomes=['succeeded', 'aborted', 'preempted', 'refused'])
        sm.userdata.data = True
        with sm:
            smach.StateMachine.add('SWITCH', state())
        self.assertEqual(sm.execute(), 'succeeded')
        self.assertEqual((sm.userdata.text, sm.userdata.response.success), ('on', True))
        sm.userdata.data = False
        self.assertEqual(sm.execute(), 'refused')
        self.assertEqual(self.requests[-2:], [True, False])
        request = SetBoolRequest(data=True)
        fixed = smach_ros.ServiceState(SERVICE, SetBool, request=request)
        self.assertEqual(fixed.execute(smach.UserData()), 'succeeded')
        missing = smach_ros.ServiceState(SERVICE, SetBool, request_key='req')
        self.assertEqual(missing.execute(smach.Remapper(smach.UserData(), ['req'], [])),
                         'aborted')  # the request key is not in userdata

    def test_6_service_state_waits_for_the_service_until_preempted(self):
        state = smach_ros.ServiceState('/no/such/service', SetBool)
        result = {}
        thread = threading.Thread(target=lambda: result.setdefault(
            'o', state.execute(smach.UserData())))
        thread.start()
        time.sleep(1.5)
        self.assertTrue(thread.is_alive())  # still waiting for the service
        state.request_preempt()
        thread.join(5.0)
        self.assertEqual(result.get('o'), 'preempted')

    def test_7_condition_state_checks_up_to_max_checks(self):
        calls = []

        def third_time(ud):
            calls.append(rospy.get_time())
            return len(calls) == 3

        self.assertEqual(smach_ros.ConditionState(third_time, poll_rate=0.05,
                                                  max_checks=5).execute(smach.UserData()),
                         'true')
        self.assertEqual(len(calls), 3)
        calls.clear()
        self.assertEqual(smach_ros.ConditionState(lambda ud: calls.append(1) and False,
                                                  max_checks=4).execute(smach.UserData()),
                         'false')
        self.assertEqual(len(calls), 4)
        state = smach_ros.ConditionState(lambda ud: False, max_checks=-1, timeout=0.5)
        t0 = rospy.get_time()
        self.assertEqual(state.execute(smach.UserData()), 'false')
        self.assertGreaterEqual(rospy.get_time() - t0, 0.5)


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'smach_states', TestSmachStates)
