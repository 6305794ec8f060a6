"""smach (dropins/smach), userdata and remapping (the User Data tutorial): against smach's
documented behaviour (the wiki tutorials and the API documentation of executive_smach); where
that and smach 2.5.2's code disagree, against the code, each test's docstring saying which. No
ROS: smach is pure Python."""
from __future__ import annotations

import pytest
import smach

pytestmark = pytest.mark.usefixtures('no_shutdown')


# ---- userdata and remapping (the User Data tutorial) --------------------------------------

class CountFoo(smach.State):
    def __init__(self):
        smach.State.__init__(self, outcomes=['outcome1', 'outcome2'],
                             input_keys=['foo_counter_in'], output_keys=['foo_counter_out'])

    def execute(self, userdata):
        if userdata.foo_counter_in < 3:
            userdata.foo_counter_out = userdata.foo_counter_in + 1
            return 'outcome1'
        return 'outcome2'


class CountBar(smach.State):
    def __init__(self, seen):
        smach.State.__init__(self, outcomes=['outcome1'], input_keys=['bar_counter_in'])
        self.seen = seen

    def execute(self, userdata):
        self.seen.append(userdata.bar_counter_in)
        return 'outcome1'


def test_remapping_connects_state_keys_to_the_machines_keys():
    seen = []
    sm = smach.StateMachine(outcomes=['outcome4'])
    sm.userdata.sm_counter = 0
    with sm:
        smach.StateMachine.add('FOO', CountFoo(),
                               transitions={'outcome1': 'BAR', 'outcome2': 'outcome4'},
                               remapping={'foo_counter_in': 'sm_counter',
                                          'foo_counter_out': 'sm_counter'})
        smach.StateMachine.add('BAR', CountBar(seen), transitions={'outcome1': 'FOO'},
                               remapping={'bar_counter_in': 'sm_counter'})
    assert sm.execute() == 'outcome4'
    assert seen == [1, 2, 3] and sm.userdata.sm_counter == 3
    assert 'foo_counter_out' not in sm.userdata  # written through the remapping only


def test_a_state_reads_only_its_input_keys_and_writes_only_its_output_keys(logs):
    container = smach.UserData(a=1, b=2)
    ud = smach.Remapper(container, input_keys=['a'], output_keys=['c'], remapping={'c': 'b'})
    assert ud.a == 1 and ud['a'] == 1 and 'a' in ud and 'b' not in ud
    with pytest.raises(smach.InvalidUserCodeError, match="Reading from SMACH userdata key 'b'"):
        _ = ud.b
    ud.c = 5  # output key 'c' is the container's 'b'
    assert container.b == 5
    ud.a = 7  # not an output key: an error is logged and the write dropped (as smach)
    assert container.a == 1
    assert any("Writing to SMACH userdata key 'a'" in m for m in logs['error'])


def test_input_only_objects_are_read_only_io_keys_are_mutable():
    class Point:
        def __init__(self):
            self.x = 1.0

    container = smach.UserData(p=Point(), q=Point())
    ud = smach.Remapper(container, input_keys=['p', 'q'], output_keys=['q'])
    assert ud.p.x == 1.0
    with pytest.raises(TypeError, match='read-only'):
        ud.p.x = 2.0
    ud.q.x = 3.0  # io key: the object itself
    assert container.p.x == 1.0 and container.q.x == 3.0


def test_missing_userdata_key_is_a_key_error_and_attribute_error(logs):
    ud = smach.UserData()
    with pytest.raises(KeyError):
        ud['x']
    assert getattr(ud, 'x', 'default') == 'default'
    ud.x = 1
    ud['y'] = 2
    assert sorted(ud.keys()) == ['x', 'y'] and ud.y == 2
    other = smach.UserData(z=3)
    ud.update(other)
    assert ud.z == 3


def test_nested_machine_copies_its_input_keys_in_and_output_keys_out():
    @smach.cb_interface(input_keys=['n'], output_keys=['n', 'scratch'], outcomes=['done'])
    def double(ud):
        ud.n = ud.n * 2
        ud.scratch = 'local'
        return 'done'

    sub = smach.StateMachine(outcomes=['done'], input_keys=['n'], output_keys=['n'])
    with sub:
        smach.StateMachine.add('DOUBLE', smach.CBState(double))
    top = smach.StateMachine(outcomes=['done'])
    top.userdata.n = 21
    with top:
        smach.StateMachine.add('SUB', sub)
    assert top.execute() == 'done'
    assert top.userdata.n == 42
    assert 'scratch' not in top.userdata and sub.userdata.scratch == 'local'
