"""smach (dropins/smach), Iterator: against smach's documented behaviour (the wiki tutorials and the
API documentation of executive_smach); where that and smach 2.5.2's code disagree, against the
code, each test's docstring saying which. No ROS: smach is pure Python."""
from __future__ import annotations

import threading

import pytest
import smach
from smach_test_states import Waiter, run_in_thread

pytestmark = pytest.mark.usefixtures('no_shutdown')


# ---- Iterator ------------------------------------------------------------------------------

def make_iterator(items, state, **kwargs):
    it = smach.Iterator(outcomes=['succeeded', 'aborted'], input_keys=[], output_keys=['seen'],
                        it=items, it_label='index', exhausted_outcome='succeeded')
    it.userdata.seen = []
    with it:
        smach.Iterator.set_contained_state('BODY', state, **kwargs)
    return it


@smach.cb_interface(io_keys=['seen', 'index'], outcomes=['continue', 'stop', 'aborted'])
def collect(ud):
    ud.seen.append(ud.index)
    return 'stop' if ud.index == 3 else 'continue'


def test_iterator_runs_the_state_once_per_item_then_is_exhausted():
    it = make_iterator(range(3), smach.CBState(collect), loop_outcomes=['continue'])
    assert it.execute() == 'succeeded' and it.userdata.seen == [0, 1, 2]
    assert ('continue', 'BODY', 'BODY') in it.get_internal_edges()


def test_iterator_breaks_on_a_break_outcome_and_maps_the_final_outcome():
    it = make_iterator(lambda: range(10), smach.CBState(collect), break_outcomes=['stop'],
                       final_outcome_map={'stop': 'succeeded'})
    assert it.execute() == 'succeeded' and it.userdata.seen == [0, 1, 2, 3]
    assert ('stop', 'BODY', 'succeeded') in it.get_internal_edges()
    # with loop_outcomes only, any other outcome breaks (and falls through by its name)
    it = make_iterator(range(10), smach.CBState(collect), loop_outcomes=['continue'],
                       final_outcome_map={'stop': 'aborted'})
    assert it.execute() == 'aborted' and it.userdata.seen == [0, 1, 2, 3]


def test_iterator_preempt_ends_the_iteration():
    started = threading.Event()
    it = smach.Iterator(outcomes=['preempted', 'timeout'], input_keys=[], output_keys=[],
                        it=range(100), exhausted_outcome='done')
    with it:
        smach.Iterator.set_contained_state('WAIT', Waiter(started), loop_outcomes=['timeout'])
    thread, result = run_in_thread(it)
    assert started.wait(2.0) and it.get_active_states() == ['WAIT']
    it.request_preempt()
    thread.join(2.0)
    assert result['outcome'] == 'preempted' and it.get_active_states() == []
    assert 'done' in it.get_registered_outcomes()  # the exhausted outcome is added


def test_iterator_callbacks_and_errors():
    calls = []
    it = make_iterator(range(2), smach.CBState(collect), loop_outcomes=['continue'])
    it.register_start_cb(lambda ud, initial: calls.append(('start', initial)))
    it.register_transition_cb(lambda ud, active: calls.append(('transition', active)))
    it.register_termination_cb(lambda ud, terminal, outcome: calls.append(('end', terminal,
                                                                             outcome)))
    it.execute()
    assert calls == [('start', ['BODY']), ('transition', ['BODY']), ('transition', ['BODY']),
                     ('end', ['BODY'], 'succeeded')]
    empty = smach.Iterator(outcomes=['done'], input_keys=[], output_keys=[])
    with pytest.raises(smach.InvalidStateError, match='no contained state'):
        empty.execute()
    with pytest.raises(smach.InvalidTransitionError, match="no outcomes \\['nope'\\]"):
        with empty:
            smach.Iterator.set_contained_state('X', smach.CBState(collect),
                                               loop_outcomes=['nope'])
