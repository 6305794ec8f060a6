#!/usr/bin/env python3
"""rostest node of smach_ros.test: smach_ros.IntrospectionServer's smach_msgs messages for a
nested machine run by this test, the init command (IntrospectionClient), and smach_graph
(rosrun smach_ros smach_graph) drawing it."""
import os
import subprocess
import tempfile
import threading
import time
import unittest

import rospy
import rostest
import smach
import smach_ros
from smach_msgs.msg import SmachContainerStatus, SmachContainerStructure
from smach_ros.introspection import decode_userdata

SERVER = '/smach_test_server'


class Gate(smach.State):
    """Waits until its event is set (or a preempt), then returns 'open'."""

    def __init__(self, event):
        super().__init__(outcomes=['open', 'preempted'], io_keys=['count'])
        self.event = event

    def execute(self, ud):
        ud.count += 1
        while not self.event.wait(0.01):
            if self.preempt_requested():
                self.service_preempt()
                return 'preempted'
        return 'open'


class TestIntrospection(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_smach_introspection')
        cls.lock = threading.Lock()
        cls.statuses, cls.structures = [], {}
        rospy.Subscriber(SERVER + '/smach/container_status', SmachContainerStatus,
                         cls._on_status, queue_size=100)
        rospy.Subscriber(SERVER + '/smach/container_structure', SmachContainerStructure,
                         cls._on_structure, queue_size=100)
        cls.gates = {'A': threading.Event(), 'B': threading.Event()}
        cls.sm = cls.build()
        cls.server = smach_ros.IntrospectionServer(SERVER, cls.sm, '/SM_ROOT')
        time.sleep(0.5)  # let the subscriptions connect
        cls.server.start()
        cls.result = {}
        cls.thread = threading.Thread(target=lambda: cls.result.setdefault('o',
                                                                           cls.sm.execute()))
        cls.thread.start()

    @classmethod
    def tearDownClass(cls):
        cls.sm.request_preempt()
        cls.thread.join(5.0)
        cls.server.stop()

    @classmethod
    def build(cls):
        root = smach.StateMachine(outcomes=['done', 'preempted'])
        root.userdata.count = 0
        root.userdata.name = 'introspected'
        with root:
            smach.StateMachine.add('START', Gate(cls.gates['A']),
                                   transitions={'open': 'WORK'})
            work = smach.StateMachine(outcomes=['finished', 'preempted'], input_keys=['count'],
                                      output_keys=['count'])
            with work:
                smach.StateMachine.add('B', Gate(cls.gates['B']),
                                       transitions={'open': 'finished'})
            smach.StateMachine.add('WORK', work, transitions={'finished': 'done'})
        return root

    @classmethod
    def _on_status(cls, msg):
        with cls.lock:
            cls.statuses.append((time.monotonic(), msg))

    @classmethod
    def _on_structure(cls, msg):
        with cls.lock:
            cls.structures[msg.path] = msg

    def wait_for(self, predicate, timeout, what):
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            if predicate():
                return
            time.sleep(0.02)
        self.fail(f'timed out after {timeout} s waiting for {what}')

    def latest(self, path):
        with self.lock:
            found = [m for _, m in self.statuses if m.path == path]
        return found[-1] if found else None

    def test_1_structure_of_every_container(self):
        self.wait_for(lambda: len(self.structures) == 2, 5.0, 'two structures')
        root, work = self.structures['/SM_ROOT'], self.structures['/SM_ROOT/WORK']
        self.assertEqual(list(root.children), ['START', 'WORK'])
        self.assertEqual(sorted(zip(root.internal_outcomes, root.outcomes_from, root.outcomes_to,
                                    strict=True)),
                         [('finished', 'WORK', 'done'), ('open', 'START', 'WORK'),
                          ('preempted', 'START', 'None'), ('preempted', 'WORK', 'None')])
        self.assertEqual(sorted(root.container_outcomes), ['done', 'preempted'])
        self.assertEqual(list(work.children), ['B'])
        self.assertEqual(sorted(work.container_outcomes), ['finished', 'preempted'])

    def test_2_status_follows_the_machine_with_its_userdata(self):
        self.wait_for(lambda: (self.latest('/SM_ROOT') or SmachContainerStatus()).active_states
                      == ['START'], 5.0, 'START active')
        status = self.latest('/SM_ROOT')
        self.assertEqual(list(status.initial_states), ['START'])
        data = decode_userdata(status.local_data)
        self.assertEqual((data['count'], data['name']), (1, 'introspected'))
        self.gates['A'].set()
        self.wait_for(lambda: (self.latest('/SM_ROOT/WORK') or SmachContainerStatus())
                      .active_states == ['B'], 5.0, 'WORK/B active')
        self.assertEqual(list(self.latest('/SM_ROOT').active_states), ['WORK'])
        with self.lock:
            infos = [m.info for _, m in self.statuses]
        self.assertIn('TRANSITION: START --open--> WORK', infos)
        self.assertIn('START', infos)  # the nested machine's start
        self.wait_for(lambda: decode_userdata(self.latest('/SM_ROOT/WORK').local_data)['count']
                      == 2, 5.0, 'the userdata of WORK updated by B (heartbeat)')

    def test_3_heartbeat_repeats_structure_and_status(self):
        t0 = time.monotonic()
        self.wait_for(lambda: sum(1 for t, m in list(self.statuses)
                                  if t > t0 and m.info == 'HEARTBEAT'
                                  and m.path == '/SM_ROOT') >= 2, 7.0, 'two heartbeats')

    def test_4_smach_graph_draws_the_live_machine(self):
        self.wait_for(lambda: self.latest('/SM_ROOT/WORK') is not None
                      and list(self.latest('/SM_ROOT/WORK').active_states) == ['B'], 10.0,
                      'WORK/B active')
        proc = subprocess.run(['rosrun', 'smach_ros', 'smach_graph', SERVER, '--dot'],
                              capture_output=True, text=True, timeout=60, env=dict(os.environ))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        dot = proc.stdout
        self.assertIn('subgraph "cluster_/SM_ROOT/WORK" {', dot)
        self.assertIn('"/SM_ROOT/WORK/B" [label="B", shape=box, style="rounded,filled", '
                      'fillcolor="#7ed67e"];', dot)  # the active state, highlighted
        self.assertIn('"/SM_ROOT/START" -> "/SM_ROOT/WORK#entry" [label="open"];', dot)
        with tempfile.TemporaryDirectory() as tmp:
            png = os.path.join(tmp, 'sm.png')
            proc = subprocess.run(['rosrun', 'smach_ros', 'smach_graph', '--out', png],
                                  capture_output=True, text=True, timeout=60)
            self.assertEqual(proc.returncode, 0, proc.stderr)  # the only server: found
            with open(png, 'rb') as f:
                self.assertEqual(f.read(8), b'\x89PNG\r\n\x1a\n')
        proc = subprocess.run(['rosrun', 'smach_ros', 'smach_graph', '/nobody', '--timeout',
                               '1'], capture_output=True, text=True, timeout=60)
        self.assertEqual(proc.returncode, 1)
        self.assertIn('no introspection messages from /nobody', proc.stderr)

    def test_5_init_command_sets_initial_state_and_userdata(self):
        self.assertEqual(smach_ros.IntrospectionClient().get_servers(), [SERVER])
        ud = smach.UserData()
        ud.count = 40
        ok = smach_ros.IntrospectionClient().set_initial_state(
            SERVER, '/SM_ROOT/WORK', ['B'], ud, timeout=rospy.Duration(5.0))
        self.assertTrue(ok)
        self.assertEqual(self.sm['WORK'].userdata.count, 40)
        self.gates['B'].set()
        self.thread.join(5.0)
        self.assertEqual(self.result.get('o'), 'done')
        self.wait_for(lambda: list(self.latest('/SM_ROOT').active_states) == ['None'], 5.0,
                      'the root not running')
        with self.lock:
            infos = [m.info for _, m in self.statuses if m.path == '/SM_ROOT']
        self.assertIn('TERMINATED: WORK --finished--> done', infos)


if __name__ == '__main__':
    rostest.rosrun('omni_tests', 'smach_introspection', TestIntrospection)
