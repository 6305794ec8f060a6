"""smach (dropins/smach), Concurrence: against smach's documented behaviour (the wiki tutorials and
the API documentation of executive_smach); where that and smach 2.5.2's code disagree, against
the code, each test's docstring saying which. No ROS: smach is pure Python."""
from __future__ import annotations

import threading
import time

import pytest
import smach
from smach_test_states import Waiter, quick, run_in_thread

pytestmark = pytest.mark.usefixtures('no_shutdown')


# ---- Concurrence ---------------------------------------------------------------------------

def test_concurrence_outcome_map_needs_every_listed_child_outcome():
    def make():
        return smach.Concurrence(outcomes=['succeeded', 'aborted'], default_outcome='aborted',
                                 outcome_map={'succeeded': {'FOO': 'done', 'BAR': 'outcome1'}})
    conc = make()
    with conc:
        smach.Concurrence.add('FOO', quick('FOO', 'done'))
        smach.Concurrence.add('BAR', quick('BAR', 'outcome1'))
    assert conc.execute() == 'succeeded'
    conc = make()
    with conc:
        smach.Concurrence.add('FOO', quick('FOO', 'done'))
        smach.Concurrence.add('BAR', quick('BAR', 'other'))
    assert conc.execute() == 'aborted'  # the map is not satisfied: the default outcome
    assert sorted(conc.get_internal_edges()) == [('done', 'FOO', 'succeeded'),
                                                 ('outcome1', 'BAR', 'succeeded')]


def test_concurrence_prefers_the_satisfied_map_entry_with_more_criteria():
    conc = smach.Concurrence(outcomes=['one', 'both', 'none'], default_outcome='none',
                             outcome_map={'one': {'A': 'a'}, 'both': {'A': 'a', 'B': 'b'}})
    with conc:
        smach.Concurrence.add('A', quick('A', 'a'))
        smach.Concurrence.add('B', quick('B', 'b'))
    assert conc.execute() == 'both'
    conc = smach.Concurrence(outcomes=['first', 'second', 'none'], default_outcome='none',
                             outcome_map={'first': {'A': 'a'}, 'second': {'B': 'b'}})
    with conc:
        smach.Concurrence.add('A', quick('A', 'a'))
        smach.Concurrence.add('B', quick('B', 'b'))
    assert conc.execute() == 'first'  # smach 2.5.2: only strictly more criteria replace one


def test_concurrence_outcome_cb_comes_first_and_gets_the_child_outcomes():
    seen = []

    def outcome_cb(outcomes):
        seen.append(dict(outcomes))
        return 'custom' if outcomes['A'] == 'a' else None

    conc = smach.Concurrence(outcomes=['custom', 'mapped'], default_outcome='mapped',
                             outcome_map={'mapped': {'A': 'a'}}, outcome_cb=outcome_cb)
    with conc:
        smach.Concurrence.add('A', quick('A', 'a'))
        smach.Concurrence.add('B', quick('B', 'b'))
    assert conc.execute() == 'custom' and seen == [{'A': 'a', 'B': 'b'}]


def test_child_termination_cb_true_preempts_the_running_children():
    started = threading.Event()
    calls = []

    def child_termination_cb(outcomes):
        calls.append(dict(outcomes))
        return True

    conc = smach.Concurrence(outcomes=['done'], default_outcome='done',
                             child_termination_cb=child_termination_cb)
    with conc:
        smach.Concurrence.add('QUICK', quick('QUICK', 'finished'))
        smach.Concurrence.add('SLOW', Waiter(started, limit=5.0))
    t0 = time.monotonic()
    assert conc.execute() == 'done'
    assert time.monotonic() - t0 < 2.0  # SLOW (5 s) was preempted
    assert calls[0] == {'QUICK': 'finished', 'SLOW': None}
    assert calls[-1] == {'QUICK': 'finished', 'SLOW': 'preempted'}
    assert not conc['SLOW'].preempt_requested()


@pytest.mark.parametrize('answer, preempts', [
    (True, True), (['SLOW1'], True), ('SLOW1', True), (1, True),
    (False, False), (None, False), ([], False)])
def test_child_termination_cb_result_is_taken_as_true_or_false(answer, preempts):
    """smach's concurrence.py (_state_runner): whatever child_termination_cb returns that is
    true (True, a list of labels, any truthy value) makes the concurrence preempt every child
    still running; false (False, None, []) keeps it waiting. smach's docstring says a list
    preempts only the listed children; its code preempts them all, and this follows the code."""
    events = [threading.Event() for _ in range(2)]
    calls = []

    def child_termination_cb(outcomes):
        calls.append(dict(outcomes))
        return answer if outcomes['QUICK'] else False

    conc = smach.Concurrence(outcomes=['done', 'preempted'], default_outcome='done',
                             child_termination_cb=child_termination_cb)
    with conc:
        smach.Concurrence.add('QUICK', quick('QUICK', 'finished'))
        smach.Concurrence.add('SLOW1', Waiter(events[0], limit=0.3))
        smach.Concurrence.add('SLOW2', Waiter(events[1], limit=0.3))
    assert conc.execute() == 'done'  # a preempt of its own children is not a preempt of it
    slow = 'preempted' if preempts else 'timeout'
    assert calls[0] == {'QUICK': 'finished', 'SLOW1': None, 'SLOW2': None}
    assert calls[-1] == {'QUICK': 'finished', 'SLOW1': slow, 'SLOW2': slow}
    assert not conc['SLOW1'].preempt_requested() and not conc.preempt_requested()


def test_outcome_cb_result_is_used_as_smach_uses_it(logs):
    """smach's concurrence.py (execute): a non-empty string from outcome_cb is the outcome, even
    one the concurrence did not register (its parent StateMachine then raises
    InvalidTransitionError for it); a non-string logs an error and None (or '') a warning, and
    the outcome map's outcome, or the default outcome, stays."""
    def make(answer):
        conc = smach.Concurrence(outcomes=['mapped', 'custom', 'fallback'],
                                 default_outcome='fallback', outcome_map={'mapped': {'A': 'a'}},
                                 outcome_cb=lambda outcomes: answer)
        with conc:
            smach.Concurrence.add('A', quick('A', 'a'))
        return conc

    assert make('custom').execute() == 'custom'
    assert make(None).execute() == 'mapped'
    assert logs['warn'][-1] == "Outcome callback returned None, using outcome 'mapped'"
    assert make('').execute() == 'mapped'
    assert make(42).execute() == 'mapped'
    assert logs['error'][-1] == "Outcome callback returned a non-string '42', using outcome " \
        "'mapped'"
    assert make('bogus').execute() == 'bogus'
    sm = smach.StateMachine(outcomes=['mapped', 'custom', 'fallback'])
    with sm:
        smach.StateMachine.add('CONC', make('bogus'))
    with pytest.raises(smach.InvalidTransitionError, match="outcome 'bogus' from state 'CONC'"):
        sm.execute()


def test_an_empty_concurrence_raises_on_execute():
    """smach 2.5.2 (its fix of 'Executing an empty Concurrence container hangs forever'): a
    Concurrence with no children raises InvalidStateError when executed, before its start
    callbacks."""
    started = []
    conc = smach.Concurrence(outcomes=['done'], default_outcome='done')
    conc.register_start_cb(lambda ud, initial: started.append(initial))
    with conc:
        pass
    t0 = time.monotonic()
    with pytest.raises(smach.InvalidStateError, match='no child states'):
        conc.execute()
    assert time.monotonic() - t0 < 0.5 and started == []


@pytest.mark.parametrize('outcomes, expected', [(['done', 'preempted'], 'preempted'),
                                                (['done', 'stopped'], 'done')])
def test_a_serviced_preempt_ends_the_concurrence_preempted_and_its_parent_too(outcomes,
                                                                              expected):
    """A running Concurrence whose children all service its preempt services it and ends
    'preempted' when that is one of its outcomes, whatever its outcome map and default outcome
    say (the intent of smach issue #98; smach 2.5.2 took the default outcome here). The parent
    StateMachine, whose preempt went to the concurrence, then ends 'preempted' through the
    concurrence's outcome. Without a 'preempted' outcome the default outcome stays."""
    events = [threading.Event() for _ in range(2)]
    conc = smach.Concurrence(outcomes=outcomes, default_outcome='done',
                             outcome_map={'done': {'A': 'preempted'}})
    with conc:
        smach.Concurrence.add('A', Waiter(events[0]))
        smach.Concurrence.add('B', Waiter(events[1]))
    sm = smach.StateMachine(outcomes=outcomes)
    with sm:
        smach.StateMachine.add('CONC', conc)
    thread, result = run_in_thread(sm)
    assert events[0].wait(2.0) and events[1].wait(2.0)
    sm.request_preempt()
    thread.join(2.0)
    assert result['outcome'] == expected
    assert not conc.preempt_requested() and not sm.preempt_requested()


def test_preempting_a_concurrence_preempts_its_children_and_is_serviced():
    events = [threading.Event() for _ in range(2)]
    conc = smach.Concurrence(outcomes=['preempted', 'done'], default_outcome='done',
                             outcome_map={'preempted': {'A': 'preempted', 'B': 'preempted'}})
    with conc:
        smach.Concurrence.add('A', Waiter(events[0]))
        smach.Concurrence.add('B', Waiter(events[1]))
    thread, result = run_in_thread(conc)
    assert events[0].wait(2.0) and events[1].wait(2.0)
    assert sorted(conc.get_active_states()) == ['A', 'B']
    conc.request_preempt()
    thread.join(2.0)
    assert result['outcome'] == 'preempted' and not conc.preempt_requested()
    assert conc.get_active_states() == []


def test_a_child_that_does_not_service_the_preempt_leaves_the_concurrence_unserviced(logs):
    events = [threading.Event() for _ in range(2)]
    conc = smach.Concurrence(outcomes=['done'], default_outcome='done')
    with conc:
        smach.Concurrence.add('GOOD', Waiter(events[0]))
        smach.Concurrence.add('DEAF', Waiter(events[1], service=False))
    thread, result = run_in_thread(conc)
    assert events[0].wait(2.0) and events[1].wait(2.0)
    conc.request_preempt()
    thread.join(2.0)
    assert result['outcome'] == 'done' and conc.preempt_requested()
    assert not conc['DEAF'].preempt_requested()  # recalled
    assert any("'DEAF' in concurrence did not service preempt" in m for m in logs['warn'])


def test_concurrence_errors_have_smachs_exception_types():
    with pytest.raises(smach.InvalidStateError, match='requires an outcome policy'):
        smach.Concurrence(outcomes=['done'], default_outcome=None)
    with pytest.raises(smach.InvalidStateError, match="Default outcome 'x' is unregistered"):
        smach.Concurrence(outcomes=['done'], default_outcome='x')
    with pytest.raises(smach.InvalidStateError, match="Unregistered outcome 'nope'"):
        smach.Concurrence(outcomes=['done'], default_outcome='done',
                          outcome_map={'nope': {'A': 'a'}})
    conc = smach.Concurrence(outcomes=['done', 'other'], default_outcome='done',
                             outcome_map={'other': {'A': 'zzz'}})
    with conc:
        smach.Concurrence.add('A', quick('A', 'a'))
    with pytest.raises(smach.InvalidTransitionError, match="state outcome: 'zzz'"):
        conc.check_consistency()

    class Crasher(smach.State):
        def __init__(self):
            super().__init__(outcomes=['ok'])

        def execute(self, ud):
            raise RuntimeError('child bug')

    started = threading.Event()
    conc = smach.Concurrence(outcomes=['done'], default_outcome='done')
    with conc:
        smach.Concurrence.add('CRASH', Crasher())
        smach.Concurrence.add('SLOW', Waiter(started))
    t0 = time.monotonic()
    with pytest.raises(smach.InvalidStateError, match="(?s)child state 'CRASH'.*child bug"):
        conc.execute()
    assert time.monotonic() - t0 < 2.0  # the other child was preempted first


def test_concurrence_children_share_its_userdata_through_their_remapping():
    @smach.cb_interface(input_keys=['src'], output_keys=['dst'], outcomes=['done'])
    def copy_cb(ud):
        ud.dst = ud.src + 1
        return 'done'

    conc = smach.Concurrence(outcomes=['done'], default_outcome='done',
                             input_keys=['a', 'b'], output_keys=['a2', 'b2'])
    with conc:
        smach.Concurrence.add('A', smach.CBState(copy_cb), remapping={'src': 'a', 'dst': 'a2'})
        smach.Concurrence.add('B', smach.CBState(copy_cb), remapping={'src': 'b', 'dst': 'b2'})
    sm = smach.StateMachine(outcomes=['done'])
    sm.userdata.a, sm.userdata.b = 1, 10
    with sm:
        smach.StateMachine.add('CONC', conc)
    assert sm.execute() == 'done'
    assert (sm.userdata.a2, sm.userdata.b2) == (2, 11)
