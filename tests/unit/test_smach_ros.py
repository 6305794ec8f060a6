"""smach_ros without a master: the introspection messages a container gives (structure, status,
userdata encoding as smach_viewer decodes it), the safe decoding of init commands, and the DOT
drawing of smach_graph (parsed by graphviz when it is installed)."""
from __future__ import annotations

import ast
import base64
import os
import pickle
import re
import shutil
import subprocess
import sys

import pytest
import rospy
import smach
from geometry_msgs.msg import Pose
from smach_ros.graph import ContainerView, to_dot
from smach_ros.graph_node import parse_args
from smach_ros.introspection import ContainerProxy, decode_userdata, encode_userdata


class Step(smach.State):
    def __init__(self, outcomes):
        super().__init__(outcomes=outcomes)

    def execute(self, ud):
        return self.get_registered_outcomes()[0]


def nested_machine():
    """/SM_ROOT: IDLE --go--> WORK (a machine: A --next--> B --done--> finished) --finished-->
    IDLE; IDLE --quit--> stopped."""
    root = smach.StateMachine(outcomes=['stopped'])
    with root:
        smach.StateMachine.add('IDLE', Step(['go', 'quit']), transitions={'go': 'WORK',
                                                                          'quit': 'stopped'})
        work = smach.StateMachine(outcomes=['finished'])
        with work:
            smach.StateMachine.add('A', Step(['next']), transitions={'next': 'B'})
            smach.StateMachine.add('B', Step(['done']), transitions={'done': 'finished'})
        smach.StateMachine.add('WORK', work, transitions={'finished': 'IDLE'})
    return root, work


class FakePublishers:
    """Stands in for the server's three topics: keeps what is published."""

    class Topic:
        def __init__(self):
            self.sent = []

        def publish(self, msg):
            self.sent.append(msg)

    def __init__(self):
        self.structure, self.status = self.Topic(), self.Topic()


@pytest.fixture
def ros_time():
    rospy.rostime.set_rostime_initialized(True)  # rospy.Time.now() without a node (wall clock)
    yield


def test_structure_message_lists_children_edges_and_outcomes(ros_time):
    import threading
    root, work = nested_machine()
    active = threading.Event()
    active.set()
    proxy = ContainerProxy(FakePublishers(), root, '/SM_ROOT', active)
    msg = proxy.structure_msg()
    assert msg.path == '/SM_ROOT' and list(msg.children) == ['IDLE', 'WORK']
    edges = sorted(zip(msg.internal_outcomes, msg.outcomes_from, msg.outcomes_to, strict=True))
    assert edges == [('finished', 'WORK', 'IDLE'), ('go', 'IDLE', 'WORK'),
                     ('quit', 'IDLE', 'stopped')]
    assert list(msg.container_outcomes) == ['stopped']
    sub = ContainerProxy(FakePublishers(), work, '/SM_ROOT/WORK', active).structure_msg()
    assert sorted(zip(sub.internal_outcomes, sub.outcomes_from, sub.outcomes_to,
                      strict=True)) == [('done', 'B', 'finished'), ('next', 'A', 'B')]


def test_status_messages_follow_the_machine_with_decodable_userdata(ros_time):
    import threading
    root, _ = nested_machine()
    root.userdata.count = 3
    root.userdata.pose = Pose()
    active = threading.Event()
    active.set()
    pubs = FakePublishers()
    ContainerProxy(pubs, root, '/SM_ROOT', active)
    root['IDLE'].script = None
    steps = iter(['go', 'quit'])
    root['IDLE'].execute = lambda ud: next(steps)  # IDLE: go, then quit
    assert root.execute() == 'stopped'
    infos = [m.info for m in pubs.status.sent]
    assert infos == ['START', 'TRANSITION: IDLE --go--> WORK',
                     'TRANSITION: WORK --finished--> IDLE',
                     'TERMINATED: IDLE --quit--> stopped']
    assert [list(m.active_states) for m in pubs.status.sent] == [['IDLE'], ['WORK'], ['IDLE'],
                                                                 ['None']]
    assert all(list(m.initial_states) == ['IDLE'] for m in pubs.status.sent)
    # smach_viewer (Noetic) reads local_data as pickle.loads(base64.b64decode(...))
    data = pickle.loads(base64.b64decode(pubs.status.sent[0].local_data))
    assert data['count'] == 3 and isinstance(data['pose'], Pose)


def test_unpicklable_userdata_is_sent_as_its_repr():
    import threading
    lock = threading.Lock()
    data = decode_userdata(encode_userdata({'n': 1, 'lock': lock}))
    assert data['n'] == 1 and data['lock'] == repr(lock)


def test_init_command_userdata_cannot_run_code(tmp_path):
    marker = tmp_path / 'pwned'

    class Evil:
        def __reduce__(self):
            return (os.system, (f'touch {marker}',))

    payload = base64.b64encode(pickle.dumps({'x': Evil()}, 2)).decode()
    with pytest.raises(pickle.UnpicklingError, match='plain values and ROS messages'):
        decode_userdata(payload)
    assert not marker.exists()
    good = {'a': [1, 2.5, 'x', b'raw', {3, 4}], 'p': Pose(), 't': rospy.Time(5, 6)}
    assert decode_userdata(encode_userdata(good)) == good
    assert decode_userdata(pickle.dumps({'old': 1}, 2).decode('latin-1')) == {'old': 1}


def views_of(root_active=('WORK',), work_active=('B',)):
    return {
        '/SM_ROOT': ContainerView('/SM_ROOT', ('IDLE', 'WORK'),
                                  (('go', 'IDLE', 'WORK'), ('quit', 'IDLE', 'stopped'),
                                   ('finished', 'WORK', 'IDLE')), ('stopped',), ('IDLE',),
                                  root_active),
        '/SM_ROOT/WORK': ContainerView('/SM_ROOT/WORK', ('A', 'B'),
                                       (('next', 'A', 'B'), ('done', 'B', 'None')),
                                       ('done', 'finished'), ('A',), work_active),
    }


def test_dot_nests_containers_and_labels_edges():
    dot = to_dot(views_of(), name='/srv')
    assert dot.startswith('digraph "/srv" {')
    assert 'subgraph "cluster_/SM_ROOT" {' in dot and 'subgraph "cluster_/SM_ROOT/WORK" {' in dot
    assert dot.index('cluster_/SM_ROOT/WORK') > dot.index('cluster_/SM_ROOT"')  # nested
    edges = set(re.findall(r'^  ("[^"]+") -> ("[^"]+")(?: \[label="([^"]*)"\])?;$', dot, re.M))
    assert ('"/SM_ROOT#entry"', '"/SM_ROOT/IDLE"', '') in edges          # initial state
    assert ('"/SM_ROOT/IDLE"', '"/SM_ROOT/WORK#entry"', 'go') in edges   # into a container
    assert ('"/SM_ROOT/WORK#entry"', '"/SM_ROOT/WORK/A"', '') in edges
    assert ('"/SM_ROOT/WORK#outcome:finished"', '"/SM_ROOT/IDLE"', 'finished') in edges
    assert ('"/SM_ROOT/WORK/B"', '"/SM_ROOT/WORK#outcome:done"', 'done') in edges  # fall-through
    assert ('"/SM_ROOT/IDLE"', '"/SM_ROOT#outcome:stopped"', 'quit') in edges
    assert len(edges) == 7


def test_dot_highlights_the_active_states_only():
    dot = to_dot(views_of())
    fills = dict(re.findall(r'"(/SM_ROOT[^"#]*)" \[label="[^"]+", shape=box, '
                            r'style="rounded,filled", fillcolor="([^"]+)"\]', dot))
    assert fills == {'/SM_ROOT/IDLE': 'white', '/SM_ROOT/WORK/A': 'white',
                     '/SM_ROOT/WORK/B': '#7ed67e'}
    idle = to_dot(views_of(root_active=('None',), work_active=('None',)))
    assert '#7ed67e' not in idle and '#eaf7ea' not in idle


@pytest.mark.skipif(shutil.which('dot') is None, reason='graphviz not installed')
def test_graphviz_parses_the_dot_text(tmp_path):
    out = subprocess.run(['dot', '-Tplain'], input=to_dot(views_of()), text=True,
                         capture_output=True, check=True).stdout
    nodes = {line.split()[1].strip('"') for line in out.splitlines()
             if line.startswith('node ')}
    assert {'/SM_ROOT/IDLE', '/SM_ROOT/WORK/A', '/SM_ROOT/WORK/B'} <= nodes
    assert sum(line.startswith('edge ') for line in out.splitlines()) == 7


def test_smach_graph_arguments():
    args = parse_args(['/navigation_sm', '--out', 'sm.png', '--timeout', '3'])
    assert (args.server, str(args.out), args.timeout, args.dot) == ('/navigation_sm', 'sm.png',
                                                                     3.0, False)
    for bad in (['x', '--out', 'sm.txt'], ['x', '--timeout', '0']):
        with pytest.raises(SystemExit) as exc:
            parse_args(bad)
        assert exc.value.code == 2


ROUTING_SCRIPT = '''
import logging
import rospy
import smach
import smach_ros

records = []


class Keep(logging.Handler):
    def emit(self, record):
        records.append((record.levelname, record.getMessage()))


rosout = logging.getLogger('rosout')
rosout.addHandler(Keep())
rosout.setLevel(logging.DEBUG)
assert (smach.loginfo, smach.logwarn, smach.logdebug, smach.logerr) == (
    rospy.loginfo, rospy.logwarn, rospy.logdebug, rospy.logerr)
assert smach.util._ShutdownCheck.check is rospy.is_shutdown
sm = smach.StateMachine(outcomes=['done'])
with sm:
    smach.StateMachine.add('A', smach.CBState(lambda ud: 'done', outcomes=['done']))
sm.execute()
smach.logwarn('w')
smach.logerr('e')
print(repr(records))
'''


def test_importing_smach_ros_routes_smachs_logging_to_rospy():
    """smach_ros's __init__: importing smach_ros calls smach.set_loggers(rospy.loginfo,
    rospy.logwarn, rospy.logdebug, rospy.logerr) (and points the shutdown check at
    rospy.is_shutdown), so a machine's messages reach rospy's 'rosout' logger at their level,
    not stdout. Run in a fresh interpreter, where nothing else set the loggers."""
    out = subprocess.run([sys.executable, '-c', ROUTING_SCRIPT], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert len(out) == 1 and '[  INFO ]' not in out[0]
    assert ast.literal_eval(out[0]) == [
        ('DEBUG', "Adding state 'A' to the state machine with transitions {'done': None}"),
        ('INFO', "State machine starting in initial state 'A' with userdata: \n\t[]"),
        ('INFO', "State machine terminating 'A':'done':'done'"),
        ('WARNING', 'w'), ('ERROR', 'e')]
