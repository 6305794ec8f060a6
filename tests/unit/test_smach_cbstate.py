"""smach (dropins/smach), CBState and cb_interface: against smach's documented behaviour (the wiki
tutorials and the API documentation of executive_smach); where that and smach 2.5.2's code
disagree, against the code, each test's docstring saying which. No ROS: smach is pure Python."""
from __future__ import annotations

import pytest
import smach

pytestmark = pytest.mark.usefixtures('no_shutdown')


# ---- CBState and cb_interface ---------------------------------------------------------------

def test_cbstate_calls_the_function_with_userdata_and_its_arguments():
    seen = []

    @smach.cb_interface(input_keys=['x'], output_keys=['y'], outcomes=['ok', 'big'])
    def compute(ud, factor, offset=0):
        seen.append((factor, offset))
        y = ud.x * factor + offset
        ud.y = y  # an output key: written, not read
        return 'big' if y > 10 else 'ok'

    state = smach.CBState(compute, cb_args=[3], cb_kwargs={'offset': 1})
    assert set(state.get_registered_outcomes()) == {'ok', 'big'}
    assert state.get_registered_input_keys() == ('x',)
    assert state.get_registered_output_keys() == ('y',)
    sm = smach.StateMachine(outcomes=['ok', 'big'])
    sm.userdata.x = 5
    with sm:
        smach.StateMachine.add('COMPUTE', state)
    assert sm.execute() == 'big' and sm.userdata.y == 16 and seen == [(3, 1)]


def test_cbstate_without_interface_takes_outcomes_and_keys_as_arguments():
    state = smach.CBState(lambda ud: 'done', outcomes=['done'], io_keys=['k'])
    assert state.get_registered_outcomes() == ('done',)
    assert state.get_registered_input_keys() == ('k',) == state.get_registered_output_keys()


def test_cb_interface_io_keys_and_methods():
    class Robot:
        def __init__(self):
            self.calls = 0

        @smach.cb_interface(io_keys=['count'], outcomes=['done'])
        def step(self, ud):
            self.calls += 1
            ud.count += 1
            return 'done'

    robot = Robot()
    state = smach.CBState(robot.step)
    assert state.get_registered_input_keys() == ('count',)
    assert state.get_registered_output_keys() == ('count',)
    sm = smach.StateMachine(outcomes=['done'])
    sm.userdata.count = 1
    with sm:
        smach.StateMachine.add('STEP', state)
    assert sm.execute() == 'done' and sm.userdata.count == 2 and robot.calls == 1


def test_state_register_methods_extend_the_interface():
    state = smach.State(outcomes=['a'], input_keys=['i'], output_keys=['o'], io_keys=['io'])
    state.register_outcomes(['b', 'a'])
    state.register_input_keys(['j'])
    state.register_output_keys(['p'])
    state.register_io_keys(['q'])
    assert state.get_registered_outcomes() == ('a', 'b')
    assert set(state.get_registered_input_keys()) == {'i', 'io', 'j', 'q'}
    assert set(state.get_registered_output_keys()) == {'o', 'io', 'p', 'q'}
    with pytest.raises(NotImplementedError):
        state.execute(smach.UserData())
