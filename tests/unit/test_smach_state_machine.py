"""smach (dropins/smach), StateMachine: the Getting Started tutorial, transitions and outcomes,
add_auto and Sequence, nested machines and container callbacks: against smach's documented
behaviour (the wiki tutorials and the API documentation of executive_smach); where that and smach
2.5.2's code disagree, against the code, each test's docstring saying which. No ROS: smach is
pure Python."""
from __future__ import annotations

import pytest
import smach
from smach_test_states import Bar, Foo, Recorder

pytestmark = pytest.mark.usefixtures('no_shutdown')


# ---- the Getting Started tutorial ----------------------------------------------------------

def test_tutorial_idiom_static_add_inside_with():
    sm = smach.StateMachine(outcomes=['outcome4', 'outcome5'])
    with sm:
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'BAR',
                                                          'outcome2': 'outcome4'})
        smach.StateMachine.add('BAR', Bar(), transitions={'outcome2': 'FOO'})
    visited = []
    sm.register_transition_cb(lambda ud, active: visited.extend(active))
    assert sm.execute() == 'outcome4'
    assert visited == ['BAR', 'FOO'] * 3  # FOO: outcome1 three times, then outcome2
    assert sm.get_initial_states() == ['FOO']
    assert sm.get_active_states() == ['None']  # as smach, when not running
    assert not sm.is_running()


def test_add_returns_the_state_and_the_first_state_added_is_initial():
    sm = smach.StateMachine(outcomes=['done'])
    bar = Bar()
    with sm:
        assert smach.StateMachine.add('BAR', bar, transitions={'outcome2': 'done'}) is bar
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'BAR', 'outcome2': 'done'})
    assert sm.get_initial_states() == ['BAR'] and sm['BAR'] is bar
    assert set(sm.get_children()) == {'BAR', 'FOO'}
    with pytest.raises(KeyError):
        sm['NOPE']


# ---- transitions and outcomes --------------------------------------------------------------

def test_unmapped_or_none_outcome_falls_through_to_the_container_outcome_of_that_name():
    for transitions in ({}, {'done': None}, {'done': ''}):
        sm = smach.StateMachine(outcomes=['done'])
        with sm:
            smach.StateMachine.add('A', Recorder('A', ['done'], []), transitions=transitions)
        assert sm.execute() == 'done'
    sm = smach.StateMachine(outcomes=['done'])
    with sm:
        smach.StateMachine.add('A', Recorder('A', ['done'], []))
    assert sm.get_internal_edges() == [('done', 'A', None)]


def test_internal_edges_list_every_transition():
    sm = smach.StateMachine(outcomes=['finished'])
    with sm:
        smach.StateMachine.add('A', Recorder('A', ['go', 'stop'], []),
                               transitions={'go': 'B', 'stop': 'finished'})
        smach.StateMachine.add('B', Recorder('B', ['back'], []), transitions={'back': 'A'})
    assert sorted(sm.get_internal_edges()) == [('back', 'B', 'A'), ('go', 'A', 'B'),
                                               ('stop', 'A', 'finished')]


def test_add_outside_a_with_block_is_an_invalid_state_error():
    with pytest.raises(smach.InvalidStateError, match='no container is opened'):
        smach.StateMachine.add('FOO', Foo())
    conc = smach.Concurrence(outcomes=['done'], default_outcome='done')
    with conc:
        with pytest.raises(smach.InvalidStateError, match='without having opened a '
                                                          'StateMachine'):
            smach.StateMachine.add('FOO', Foo())


def test_construction_errors_have_smachs_exception_types():
    sm = smach.StateMachine(outcomes=['done'])
    with pytest.raises(smach.InvalidTransitionError, match="outcome 'nope' on state 'FOO'"):
        with sm:
            smach.StateMachine.add('FOO', Foo(), transitions={'nope': 'done'})
    with pytest.raises(smach.InvalidStateError, match="label 'FOO'.*already being used"):
        with sm:
            smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'done',
                                                              'outcome2': 'done'})
            smach.StateMachine.add('FOO', Bar())
    with pytest.raises(smach.InvalidStateError, match='does not implement the smach.State'):
        with sm:
            smach.StateMachine.add('X', object())
    assert not smach.Container._any_containers_opened()  # a failed block closes the container


def test_consistency_errors_are_logged_at_the_end_of_with_and_raised_by_check_and_execute(logs):
    sm = smach.StateMachine(outcomes=['done'])
    with sm:  # smach logs here, it does not raise: a later with block may add 'MISSING'
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'MISSING',
                                                          'outcome2': 'elsewhere'})
    assert any("references unknown states: ['MISSING', 'elsewhere']" in m for m in logs['error'])
    with pytest.raises(smach.InvalidTransitionError, match='unknown states'):
        sm.check_consistency()
    with pytest.raises(smach.InvalidTransitionError):
        sm.execute()
    with sm:
        smach.StateMachine.add('MISSING', Bar(), transitions={'outcome2': 'done'})
    with pytest.raises(smach.InvalidTransitionError, match="'elsewhere'"):
        sm.check_consistency()


def test_an_unconnected_outcome_that_is_not_a_container_outcome_is_inconsistent():
    sm = smach.StateMachine(outcomes=['done'])
    with sm:
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'done'})
    with pytest.raises(smach.InvalidTransitionError, match=r"unregistered outcomes: \['outcome2'"):
        sm.check_consistency()
    empty = smach.StateMachine(outcomes=['done'])
    with pytest.raises(smach.InvalidTransitionError, match='No initial state set'):
        empty.check_consistency()


def test_runtime_errors_have_smachs_exception_types():
    class Liar(smach.State):
        def __init__(self):
            super().__init__(outcomes=['ok'])

        def execute(self, ud):
            return 'surprise'

    class Crasher(smach.State):
        def __init__(self):
            super().__init__(outcomes=['ok'])

        def execute(self, ud):
            raise RuntimeError('boom')

    for state, error, pattern in ((Liar(), smach.InvalidTransitionError,
                                   "outcome 'surprise' from state 'S'"),
                                  (Crasher(), smach.InvalidUserCodeError,
                                   "(?s)Could not execute state 'S'.*boom")):
        sm = smach.StateMachine(outcomes=['ok'])
        with sm:
            smach.StateMachine.add('S', state)
        with pytest.raises(error, match=pattern):
            sm.execute()


def test_set_initial_state_takes_the_first_label_and_merges_userdata(logs):
    visits = []
    sm = smach.StateMachine(outcomes=['done'])
    with sm:
        smach.StateMachine.add('A', Recorder('A', ['next'], visits), transitions={'next': 'B'})
        smach.StateMachine.add('B', Recorder('B', ['done'], visits, input_keys=['x']))
    ud = smach.UserData()
    ud.x = 42
    sm.set_initial_state(['B', 'A'], ud)
    assert any('only have one initial state' in m for m in logs['warn'])
    assert sm.execute() == 'done' and visits == ['B']
    assert sm.userdata.x == 42
    sm.set_initial_state(['NOPE'])
    assert any("'NOPE', but it does not exist" in m for m in logs['warn'])
    with pytest.raises(smach.InvalidTransitionError, match="Initial state label: 'NOPE'"):
        sm.execute()


# ---- add_auto and Sequence -----------------------------------------------------------------

def test_add_auto_connects_the_connector_outcomes_to_the_next_state():
    visits = []
    sm = smach.StateMachine(outcomes=['done', 'failed'])
    with sm:
        smach.StateMachine.add_auto('A', Recorder('A', ['ok'], visits, outcomes=['ok', 'bad']),
                                    ['ok'], transitions={'bad': 'failed'})
        smach.StateMachine.add_auto('B', Recorder('B', ['ok'], visits), ['ok'])
        smach.StateMachine.add('C', Recorder('C', ['done'], visits))
    assert sm.execute() == 'done' and visits == ['A', 'B', 'C']
    assert ('ok', 'A', 'B') in sm.get_internal_edges()
    with pytest.raises(smach.InvalidStateError, match='auto-connect'):
        with sm:
            smach.StateMachine.add_auto('D', Recorder('D', ['x'], visits), ['y'])


def test_sequence_runs_states_in_the_order_added_along_the_connector_outcome():
    visits = []
    seq = smach.Sequence(outcomes=['succeeded', 'aborted'], connector_outcome='succeeded')
    with seq:
        smach.Sequence.add('ONE', Recorder('ONE', ['succeeded'], visits,
                                           outcomes=['succeeded', 'aborted']))
        smach.Sequence.add('TWO', Recorder('TWO', ['succeeded'], visits,
                                           outcomes=['succeeded', 'aborted']))
        smach.Sequence.add('THREE', Recorder('THREE', ['succeeded'], visits,
                                             outcomes=['succeeded', 'aborted']))
    assert seq.execute() == 'succeeded' and visits == ['ONE', 'TWO', 'THREE']
    # an explicit transition of the connector outcome overrides the automatic one
    visits.clear()
    seq = smach.Sequence(outcomes=['succeeded'], connector_outcome='succeeded')
    with seq:
        smach.Sequence.add('ONE', Recorder('ONE', ['succeeded'], visits),
                           transitions={'succeeded': 'THREE'})
        smach.Sequence.add('TWO', Recorder('TWO', ['succeeded'], visits))
        smach.Sequence.add('THREE', Recorder('THREE', ['succeeded'], visits))
    assert seq.execute() == 'succeeded' and visits == ['ONE', 'THREE']


# ---- nesting (the hierarchical state machine tutorial) -----------------------------------

def test_hierarchical_machine_outcomes_propagate():
    visits = []
    sm_top = smach.StateMachine(outcomes=['outcome5'])
    with sm_top:
        smach.StateMachine.add('BAS', Recorder('BAS', ['outcome3'], visits),
                               transitions={'outcome3': 'SUB'})
        sm_sub = smach.StateMachine(outcomes=['outcome4'])
        with sm_sub:
            smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'BAR',
                                                              'outcome2': 'outcome4'})
            smach.StateMachine.add('BAR', Bar(), transitions={'outcome2': 'FOO'})
        smach.StateMachine.add('SUB', sm_sub, transitions={'outcome4': 'outcome5'})
    assert sm_top.execute() == 'outcome5'
    assert visits == ['BAS']
    assert sm_sub['FOO'].counter == 3


# ---- callbacks ------------------------------------------------------------------------------

def test_container_callbacks_have_smachs_signatures():
    calls = []
    sm = smach.StateMachine(outcomes=['done'])
    with sm:
        smach.StateMachine.add('A', Recorder('A', ['next'], []), transitions={'next': 'B'})
        smach.StateMachine.add('B', Recorder('B', ['done'], []))
    sm.register_start_cb(lambda ud, initial, tag: calls.append(('start', initial, tag)),
                         ['s'])
    sm.register_transition_cb(lambda ud, active, tag: calls.append(('transition', active, tag)),
                              ['t'])
    sm.register_termination_cb(
        lambda ud, terminal, outcome, tag: calls.append(('termination', terminal, outcome, tag)),
        ['e'])
    sm.register_transition_cb(lambda ud, active: calls.append(('ud', ud is sm.userdata)))
    assert sm.execute() == 'done'
    assert calls == [('start', ['A'], 's'), ('transition', ['B'], 't'), ('ud', True),
                     ('termination', ['B'], 'done', 'e')]


def test_a_failing_callback_is_logged_and_the_machine_goes_on(logs):
    sm = smach.StateMachine(outcomes=['done'])
    with sm:
        smach.StateMachine.add('A', Recorder('A', ['done'], []))

    def bad(*args):
        raise ValueError('callback bug')
    sm.register_start_cb(bad)
    assert sm.execute() == 'done'
    assert any('start callback' in m and 'callback bug' in m for m in logs['error'])
