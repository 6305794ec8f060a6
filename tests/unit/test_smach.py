"""smach (dropins/smach) against smach's documented behaviour: the wiki tutorials (Getting
Started, User Data, hierarchical machines, Concurrence, Iterator, CBState, preemption) and the
API documentation of executive_smach; where that and smach 2.5.2's code disagree (logging,
Concurrence callbacks), against the code, each test's docstring saying which. No ROS: smach is
pure Python."""
from __future__ import annotations

import ast
import copy
import pickle
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import smach
from smach import log as smach_log
from smach import util as smach_util

pytestmark = pytest.mark.usefixtures('no_shutdown')
SMACH_SRC = Path(__file__).resolve().parents[2] / 'dropins' / 'smach' / 'src' / 'smach'


class Recorder(smach.State):
    """Returns the outcomes of ``script`` in turn (the last one for ever); logs each visit."""

    def __init__(self, name, script, visits, outcomes=None, **keys):
        super().__init__(outcomes=outcomes or sorted(set(script)), **keys)
        self.name, self.script, self.visits = name, list(script), visits

    def execute(self, ud):
        self.visits.append(self.name)
        return self.script.pop(0) if len(self.script) > 1 else self.script[0]


# ---- the Getting Started tutorial ----------------------------------------------------------

class Foo(smach.State):
    def __init__(self):
        smach.State.__init__(self, outcomes=['outcome1', 'outcome2'])
        self.counter = 0

    def execute(self, userdata):
        if self.counter < 3:
            self.counter += 1
            return 'outcome1'
        return 'outcome2'


class Bar(smach.State):
    def __init__(self):
        smach.State.__init__(self, outcomes=['outcome2'])

    def execute(self, userdata):
        return 'outcome2'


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


# ---- preemption -----------------------------------------------------------------------------

class Waiter(smach.State):
    """Polls preempt_requested until preempted (services it) or ``limit`` seconds pass."""

    def __init__(self, started: threading.Event, service=True, limit=5.0):
        super().__init__(outcomes=['timeout', 'preempted'])
        self.started, self.service, self.limit = started, service, limit

    def execute(self, ud):
        self.started.set()
        t0 = time.monotonic()
        while time.monotonic() - t0 < self.limit:
            if self.preempt_requested():
                if self.service:
                    self.service_preempt()
                return 'preempted'
            time.sleep(0.001)
        return 'timeout'


class PreemptProbe(smach.State):
    """Records whether a preempt was requested when it started."""

    def __init__(self):
        super().__init__(outcomes=['done'])
        self.saw_preempt = None

    def execute(self, ud):
        self.saw_preempt = self.preempt_requested()
        if self.saw_preempt:
            self.service_preempt()
        return 'done'


def run_in_thread(container):
    result = {}
    thread = threading.Thread(target=lambda: result.setdefault('outcome', container.execute()))
    thread.start()
    return thread, result


@pytest.mark.parametrize('service', [True, False])
def test_a_preempt_goes_to_the_running_state_and_if_unserviced_to_the_next(service):
    """WAIT is preempted while it runs. If it services the preempt, the machine's request is
    complete and AFTER runs unpreempted; if not, AFTER is preempted before it runs (and WAIT's
    request is recalled)."""
    started = threading.Event()
    probe = PreemptProbe()
    sm = smach.StateMachine(outcomes=['timeout', 'done'])
    with sm:
        smach.StateMachine.add('WAIT', Waiter(started, service=service),
                               transitions={'preempted': 'AFTER'})
        smach.StateMachine.add('AFTER', probe)
    thread, result = run_in_thread(sm)
    assert started.wait(2.0)
    sm.request_preempt()
    thread.join(2.0)
    assert result['outcome'] == 'done' and probe.saw_preempt is (not service)
    assert not sm.preempt_requested() and not sm['WAIT'].preempt_requested()


def test_a_preempt_before_execute_preempts_the_initial_state():
    probe = PreemptProbe()
    sm = smach.StateMachine(outcomes=['done'])
    with sm:
        smach.StateMachine.add('PROBE', probe)
    sm.request_preempt()
    assert sm.execute() == 'done' and probe.saw_preempt is True
    assert not sm.preempt_requested()  # PROBE serviced it, so the machine did


def test_the_shutdown_check_stops_the_machine_between_states(logs):
    visits = []
    flag = {'down': False}

    @smach.cb_interface(outcomes=['next'])
    def first(ud):
        visits.append('A')
        flag['down'] = True
        return 'next'

    sm = smach.StateMachine(outcomes=['done'])
    with sm:
        smach.StateMachine.add('A', smach.CBState(first), transitions={'next': 'B'})
        smach.StateMachine.add('B', Recorder('B', ['done'], visits))
    saved = smach_util._ShutdownCheck.check
    smach.set_shutdown_check(lambda: flag['down'])
    try:
        assert smach.is_shutdown() is False
        assert sm.execute() is None  # as smach: no outcome on shutdown
    finally:
        smach_util._ShutdownCheck.check = saved
    assert visits == ['A'] and not smach.is_shutdown()
    assert any('shutdown requested' in m for m in logs['warn'])


def test_on_shutdown_nested_containers_return_none_all_the_way_up(logs):
    flag = {'down': False}

    @smach.cb_interface(outcomes=['next'])
    def shut_down(ud):
        flag['down'] = True
        return 'next'

    inner = smach.StateMachine(outcomes=['done'])
    with inner:
        smach.StateMachine.add('DOWN', smach.CBState(shut_down), transitions={'next': 'NEVER'})
        smach.StateMachine.add('NEVER', Recorder('NEVER', ['done'], []))
    conc = smach.Concurrence(outcomes=['done'], default_outcome='done')
    with conc:
        smach.Concurrence.add('INNER', inner)
    outer = smach.StateMachine(outcomes=['done'])
    with outer:
        smach.StateMachine.add('CONC', conc)
    smach.set_shutdown_check(lambda: flag['down'])
    assert outer.execute() is None  # no InvalidStateError / InvalidTransitionError on the way
    assert any('no outcome on shutdown' in m for m in logs['warn'])


# ---- logging ------------------------------------------------------------------------------

@pytest.fixture
def loggers():
    """smach's default loggers for the test (smach_ros, imported by another test module, points
    them at rospy); the loggers in use before are given back afterwards."""
    saved = (smach.loginfo, smach.logwarn, smach.logdebug, smach.logerr)
    smach.set_loggers(smach_log.loginfo, smach_log.logwarn, smach_log.logdebug, smach_log.logerr)
    yield
    smach.set_loggers(*saved)


def two_state_machine():
    sm = smach.StateMachine(outcomes=['outcome4'])
    with sm:
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'BAR',
                                                          'outcome2': 'outcome4'})
        smach.StateMachine.add('BAR', Bar(), transitions={'outcome2': 'FOO'})
    return sm


def test_default_loggers_print_on_stdout_with_smachs_prefixes(loggers, capsys):
    """smach's log.py: without smach_ros, loginfo / logwarn / logdebug / logerr print the
    message on stdout after '[  INFO ] : ', '[  WARN ] : ', '[ DEBUG ] : ', '[ ERROR ] : ', so
    a plain-Python tutorial shows its transitions."""
    sm = two_state_machine()
    assert sm.execute() == 'outcome4'
    smach.logwarn('w')
    smach.logerr('e')
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert "[  INFO ] : State machine transitioning 'FOO':'outcome1'-->'BAR'" in lines
    assert "[  INFO ] : State machine terminating 'FOO':'outcome2':'outcome4'" in lines
    assert lines.count("[  INFO ] : State machine transitioning 'BAR':'outcome2'-->'FOO'") == 3
    assert "[ DEBUG ] : Adding state 'FOO' to the state machine with transitions " \
        "{'outcome1': 'BAR', 'outcome2': 'outcome4'}" in lines
    assert lines[-2:] == ['[  WARN ] : w', '[ ERROR ] : e'] and err == ''
    fresh = subprocess.run([sys.executable, '-c', 'import smach; smach.loginfo(1); '
                            'smach.logdebug(2)'], capture_output=True, text=True, check=True)
    assert fresh.stdout.splitlines() == ['[  INFO ] : 1', '[ DEBUG ] : 2']


def test_smach_logs_through_the_package_attributes_looked_up_at_each_message(loggers):
    """smach's log.py: set_loggers(info, warn, debug, error) assigns smach.loginfo, logwarn,
    logdebug and logerr, and smach's code calls those attributes; assigning one directly
    (``smach.loginfo = f``) redirects it the same way."""
    got = []
    smach.set_loggers(*(lambda m, k=k: got.append((k, m)) for k in ('i', 'w', 'd', 'e')))
    smach.loginfo('a')
    smach.logwarn('b')
    smach.logdebug('c')
    smach.logerr('d')
    assert got == [('i', 'a'), ('w', 'b'), ('d', 'c'), ('e', 'd')]
    infos = []

    def record(msg):
        infos.append(msg)

    smach.loginfo = record
    two_state_machine().execute()
    assert "State machine transitioning 'FOO':'outcome1'-->'BAR'" in infos
    assert smach_log._Loggers.info is record  # what the logs fixture saves


def test_set_loggers_with_smachs_own_loggers_does_not_recurse(loggers, capsys):
    """Two idioms of public smach code: set_loggers(smach.loginfo, smach.logwarn,
    smach.logdebug, smach.logerr) keeps the loggers as they are, and set_loggers(no_log, no_log,
    smach.logwarn, smach.logerr) silences info and prints debug messages as warnings; smach
    stores what it is given, so neither calls itself."""
    smach.set_loggers(smach.loginfo, smach.logwarn, smach.logdebug, smach.logerr)
    assert smach.loginfo is smach_log.loginfo and smach.logdebug is smach_log.logdebug

    def no_log(msg):
        pass

    smach.set_loggers(no_log, no_log, smach.logwarn, smach.logerr)
    assert two_state_machine().execute() == 'outcome4'
    out = capsys.readouterr().out
    assert '[  INFO ]' not in out and '[ DEBUG ]' not in out
    assert "[  WARN ] : Adding state 'FOO' to the state machine" in out


def test_set_loggers_accepts_none_and_logging_then_raises_where_smach_logs(loggers):
    """smach's set_loggers checks nothing: set_loggers(None, None, None, None) is accepted, and
    the next message calls None, a TypeError at the place that logs (here the machine's start
    message, so execute raises)."""
    smach.set_loggers(None, None, None, None)
    assert smach.loginfo is None and smach.logerr is None
    sm = smach.StateMachine(outcomes=['done'])
    with pytest.raises(TypeError, match="'NoneType' object is not callable"):
        with sm:
            smach.StateMachine.add('A', Recorder('A', ['done'], []))
    smach.set_loggers(smach_log.loginfo, None, smach_log.logdebug, smach_log.logerr)
    sm = two_state_machine()
    smach.set_loggers(None, None, None, None)
    with pytest.raises(TypeError, match="'NoneType' object is not callable"):
        sm.execute()


# ---- Concurrence ---------------------------------------------------------------------------

CHILD_OUTCOMES = ['a', 'b', 'done', 'finished', 'outcome1', 'other']


def quick(name, outcome):
    """A child that returns ``outcome`` at once (it declares every outcome of these tests)."""
    return Recorder(name, [outcome], [], outcomes=CHILD_OUTCOMES)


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


# ---- construction in threads; no ROS inside --------------------------------------------------

# ---- copying --------------------------------------------------------------------------------

def copyable_machine():
    """SM (userdata x=1): FOO, BAR as in the tutorial, then CONC (A, B) -> 'done'."""
    conc = smach.Concurrence(outcomes=['done'], default_outcome='done',
                             outcome_map={'done': {'A': 'a', 'B': 'b'}})
    with conc:
        smach.Concurrence.add('A', quick('A', 'a'))
        smach.Concurrence.add('B', quick('B', 'b'))
    sm = smach.StateMachine(outcomes=['done'])
    sm.userdata.x = 1
    with sm:
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'BAR',
                                                          'outcome2': 'CONC'})
        smach.StateMachine.add('BAR', Bar(), transitions={'outcome2': 'FOO'})
        smach.StateMachine.add('CONC', conc)
    return sm


@pytest.mark.parametrize('how', ['pickle', 'deepcopy'])
def test_machines_and_concurrences_can_be_pickled_and_deep_copied(how):
    """smach 2.5.1 ('Fix: state machines cannot be pickled'): pickle.dumps of a StateMachine
    works, its lock left out and made anew in the copy. Here the same holds for a Concurrence
    (its condition) and the userdata (its lock), and for copy.deepcopy; the copy is a machine of
    its own that runs like the original, before and after the original has run."""
    def clone(obj):
        return pickle.loads(pickle.dumps(obj)) if how == 'pickle' else copy.deepcopy(obj)

    sm = copyable_machine()
    for original in (sm, sm['CONC']):
        twin = clone(original)
        assert type(twin) is type(original) and sorted(twin.get_children()) == \
            sorted(original.get_children())
        assert twin.get_children()['CONC' if original is sm else 'A'] is not \
            original.get_children()['CONC' if original is sm else 'A']
    twin = clone(sm)
    assert twin._lock is not sm._lock and twin['CONC']._cond is not sm['CONC']._cond
    assert twin.userdata.x == 1 and twin.userdata._lock is not sm.userdata._lock
    assert twin.execute() == 'done' and twin['FOO'].counter == 3 and sm['FOO'].counter == 0
    assert sm.execute() == 'done'
    again = clone(sm)
    again['FOO'].counter = 0
    assert again.execute() == 'done' and again.get_active_states() == ['None']


def test_each_thread_builds_its_own_containers():
    barrier = threading.Barrier(2)
    built = {}

    def build(name):
        sm = smach.StateMachine(outcomes=['done'])
        with sm:
            barrier.wait()
            smach.StateMachine.add(name, Recorder(name, ['done'], []))
            barrier.wait()
        built[name] = sorted(sm.get_children())

    threads = [threading.Thread(target=build, args=(n,)) for n in ('A', 'B')]
    for t in threads:
        t.start()
    for t in threads:
        t.join(2.0)
    assert built == {'A': ['A'], 'B': ['B']}


def test_smach_imports_nothing_of_ros():
    allowed = set(sys.stdlib_module_names) | {'smach'}
    for path in sorted(SMACH_SRC.glob('*.py')):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ''] if isinstance(node, ast.ImportFrom) else []
            for name in names:
                assert name.split('.')[0] in allowed, f'{path.name} imports {name}'
    out = subprocess.run([sys.executable, '-c', 'import sys, smach; print(sorted(m for m in '
                          "sys.modules if m.split('.')[0] in ('rospy', 'genpy', 'roslib')))"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '[]'
