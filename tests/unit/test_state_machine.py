"""Unit tests of omni_navigation.state_machine (SMACH-style states and container), no ROS."""
from __future__ import annotations

import threading
import time

import pytest

from omni_navigation.state_machine import (
    InvalidStateError,
    InvalidTransitionError,
    InvalidUserCodeError,
    Loggers,
    Remapper,
    State,
    StateMachine,
    UserData,
)


class Scripted(State):
    """Returns the outcomes of ``script`` in turn and records each visit in ``trace``."""

    def __init__(self, name, script, trace, outcomes=None, **keys):
        super().__init__(outcomes=outcomes or sorted(set(script)), **keys)
        self.name, self.script, self.trace, self.calls = name, list(script), trace, 0

    def execute(self, userdata):
        outcome = self.script[min(self.calls, len(self.script) - 1)]
        self.calls += 1
        self.trace.append(self.name)
        return outcome


class Counter(State):
    """Adds one to ud.n (io key), returns 'again' below ``limit`` and 'done' at it."""

    def __init__(self, limit):
        super().__init__(outcomes=('again', 'done'), io_keys=('n',))
        self.limit = limit

    def execute(self, userdata):
        userdata.n = userdata.n + 1
        return 'done' if userdata.n >= self.limit else 'again'


class WaitForPreempt(State):
    """Runs until preempted (polling), or returns 'timeout' after ``timeout`` s."""

    def __init__(self, timeout=5.0, honour=True):
        super().__init__(outcomes=('preempted', 'timeout'))
        self.timeout, self.honour = timeout, honour
        self.started = threading.Event()

    def execute(self, userdata):
        self.started.set()
        t0 = time.monotonic()
        while time.monotonic() - t0 < self.timeout:
            if self.honour and self.preempt_requested():
                self.service_preempt()
                return 'preempted'
            time.sleep(0.002)
        return 'timeout'


def collecting_loggers():
    log = {'debug': [], 'info': [], 'warn': [], 'error': []}
    return log, Loggers(*(log[k].append for k in ('debug', 'info', 'warn', 'error')))


def three_state_machine(trace):
    sm = StateMachine(outcomes=('succeeded', 'failed'))
    with sm:
        sm.add('A', Scripted('A', ['ok'], trace), transitions={'ok': 'B'})
        sm.add('B', Scripted('B', ['retry', 'retry', 'ok'], trace),
               transitions={'retry': 'A', 'ok': 'C'})
        sm.add('C', Scripted('C', ['succeeded'], trace, outcomes=('succeeded', 'failed')))
    return sm


# ---- outcomes and transitions ---------------------------------------------------------------

def test_transitions_follow_outcomes_in_order():
    trace = []
    sm = three_state_machine(trace)
    assert sm.execute() == 'succeeded'
    # B returns retry, retry, ok: A B A B A B C
    assert trace == ['A', 'B', 'A', 'B', 'A', 'B', 'C']
    assert not sm.is_running() and sm.get_active_states() == []


def test_outcome_without_transition_ends_with_same_named_container_outcome():
    trace = []
    sm = three_state_machine(trace)
    sm.get_children()['C'].script = ['failed']
    assert sm.execute() == 'failed'


def test_initial_state_can_be_set():
    trace = []
    sm = three_state_machine(trace)
    sm.set_initial_state('C')
    with pytest.raises(InvalidStateError, match=r"\['A', 'B'\] cannot be reached"):
        sm.execute()


def test_userdata_io_keys_and_container_keys_flow_to_parent():
    sm = StateMachine(outcomes=('done',), input_keys=('n',), output_keys=('n',))
    with sm:
        sm.add('COUNT', Counter(limit=5), transitions={'again': 'COUNT'})
    parent = UserData(n=2)
    assert sm.execute(parent) == 'done'
    assert parent.n == 5 and sm.userdata.n == 5


def test_nested_machine_is_a_state():
    trace = []
    inner = StateMachine(outcomes=('inner_done',))
    with inner:
        inner.add('X', Scripted('X', ['go'], trace), transitions={'go': 'Y'})
        inner.add('Y', Scripted('Y', ['inner_done'], trace))
    outer = StateMachine(outcomes=('done',))
    with outer:
        outer.add('FIRST', Scripted('FIRST', ['next'], trace), transitions={'next': 'INNER'})
        outer.add('INNER', inner, transitions={'inner_done': 'done'})
    assert outer.execute() == 'done'
    assert trace == ['FIRST', 'X', 'Y']


# ---- consistency ------------------------------------------------------------------------------

def one_state(outcomes=('ok',)):
    return Scripted('S', ['ok'], [], outcomes=outcomes)


@pytest.mark.parametrize('build, error, pattern', [
    # a transition from an outcome the state does not declare
    (lambda sm: sm.add('S', one_state(), {'ok': 'done', 'oops': 'done'}),
     InvalidTransitionError, "unknown outcome 'oops'"),
    # a transition to a label that is neither a state nor a container outcome
    (lambda sm: sm.add('S', one_state(), {'ok': 'NOWHERE'}),
     InvalidTransitionError, "unknown target 'NOWHERE'"),
    # an outcome with no transition and no container outcome of that name
    (lambda sm: sm.add('S', one_state(('ok', 'other')), {'ok': 'done'}),
     InvalidTransitionError, "outcome 'other' has no transition"),
    # a container outcome no transition reaches
    (lambda sm: sm.add('S', one_state(), {'ok': 'done'}),
     InvalidTransitionError, r"container outcomes \['never'\] are never reached"),
    # a state that cannot be reached from the initial one
    (lambda sm: (sm.add('S', one_state(), {'ok': 'done'}),
                 sm.add('LOST', one_state(('never',)))),
     InvalidStateError, r"states \['LOST'\] cannot be reached"),
    # an input key nobody provides
    (lambda sm: (sm.add('S', Scripted('S', ['ok'], [], input_keys=('goal',)),
                        {'ok': 'done'}), sm.add('T', one_state(('never',)))),
     InvalidStateError, "input key 'goal'"),
])
def test_consistency_errors_are_raised_when_built(build, error, pattern):
    sm = StateMachine(outcomes=('done', 'never'))
    with pytest.raises(error, match=pattern):
        with sm:
            build(sm)


def test_construction_errors():
    sm = StateMachine(outcomes=('done',))
    with pytest.raises(InvalidStateError, match='not a State'):
        sm.add('S', object(), {})
    sm.add('S', one_state(), {'ok': 'done'})
    with pytest.raises(InvalidStateError, match='already used'):
        sm.add('S', one_state(), {'ok': 'done'})
    with pytest.raises(InvalidStateError, match='also an outcome'):
        sm.add('done', one_state(), {'ok': 'done'})
    with pytest.raises(InvalidStateError, match='no states'):
        StateMachine(outcomes=('x',)).check_consistency()
    with pytest.raises(InvalidStateError, match='at least one container outcome'):
        StateMachine(outcomes=())


def test_execute_checks_consistency_without_with_block():
    sm = StateMachine(outcomes=('done',))
    sm.add('S', one_state(), {'ok': 'NOWHERE'})
    with pytest.raises(InvalidTransitionError, match='NOWHERE'):
        sm.execute()


def test_remapped_input_key_satisfied_by_remapped_output_key():
    trace = []
    sm = StateMachine(outcomes=('done',))
    with sm:  # no error: PRODUCER's 'out' and CONSUMER's 'in' are both 'shared'
        sm.add('PRODUCER', Scripted('P', ['ok'], trace, output_keys=('out',)),
               {'ok': 'CONSUMER'}, remapping={'out': 'shared'})
        sm.add('CONSUMER', Scripted('C', ['done'], trace, input_keys=('in',)),
               remapping={'in': 'shared'})


# ---- user code errors, userdata and remapping --------------------------------------------------

def test_undeclared_outcome_is_a_user_code_error():
    sm = StateMachine(outcomes=('done',))
    state = one_state()
    state.script = ['surprise']
    with sm:
        sm.add('S', state, {'ok': 'done'})
    with pytest.raises(InvalidUserCodeError, match="returned outcome 'surprise'"):
        sm.execute()


def test_remapper_renames_and_restricts_keys():
    ud = UserData(target=3, other=1)
    view = Remapper(ud, input_keys=('goal',), output_keys=('result',),
                    remapping={'goal': 'target', 'result': 'answer'}, owner='SM/S')
    assert view.goal == 3 and view['goal'] == 3
    view.result = 42
    assert ud.answer == 42 and 'answer' in ud
    assert view.keys() == ['goal']
    with pytest.raises(InvalidUserCodeError, match="reads userdata key 'other'"):
        _ = view.other
    with pytest.raises(InvalidUserCodeError, match="writes userdata key 'goal'"):
        view.goal = 5
    with pytest.raises(KeyError, match="no key 'missing'"):
        _ = UserData()['missing']


def test_remapping_in_a_running_machine():
    class Write(State):
        def __init__(self):
            super().__init__(outcomes=('ok',), output_keys=('out',))

        def execute(self, ud):
            ud.out = 'hello'
            return 'ok'

    class Read(State):
        def __init__(self):
            super().__init__(outcomes=('done',), input_keys=('inp',))
            self.seen = None

        def execute(self, ud):
            self.seen = ud.inp
            return 'done'

    reader = Read()
    sm = StateMachine(outcomes=('done',))
    with sm:
        sm.add('W', Write(), {'ok': 'R'}, remapping={'out': 'message'})
        sm.add('R', reader, remapping={'inp': 'message'})
    sm.execute()
    assert reader.seen == 'hello' and sm.userdata.keys() == ['message']


# ---- preemption -------------------------------------------------------------------------------

def run_in_thread(sm):
    result = {}
    thread = threading.Thread(target=lambda: result.setdefault('outcome', sm.execute()))
    thread.start()
    return thread, result


def test_preempt_propagates_to_the_active_state():
    waiter = WaitForPreempt(timeout=5.0)
    sm = StateMachine(outcomes=('preempted', 'timeout'))
    with sm:
        sm.add('WAIT', waiter)
    thread, result = run_in_thread(sm)
    assert waiter.started.wait(2.0)
    assert sm.get_active_states() == ['WAIT']
    t0 = time.monotonic()
    sm.request_preempt()
    thread.join(2.0)
    assert result['outcome'] == 'preempted'
    assert time.monotonic() - t0 < 1.0
    assert not sm.preempt_requested() and not waiter.preempt_requested()


def test_preempt_reaches_the_next_state_when_the_active_one_ignores_it():
    deaf = WaitForPreempt(timeout=0.2, honour=False)
    listener = WaitForPreempt(timeout=5.0)
    sm = StateMachine(outcomes=('preempted', 'timeout'))
    with sm:
        sm.add('DEAF', deaf, {'timeout': 'LISTENER', 'preempted': 'preempted'})
        sm.add('LISTENER', listener)
    thread, result = run_in_thread(sm)
    assert deaf.started.wait(2.0)
    sm.request_preempt()
    thread.join(3.0)
    assert result['outcome'] == 'preempted' and listener.started.is_set()
    # stale requests are recalled: the machine runs normally again
    sm.get_children()['LISTENER'].timeout = 0.05
    assert sm.execute() == 'timeout'


def test_preempt_propagates_into_nested_machines():
    waiter = WaitForPreempt(timeout=5.0)
    inner = StateMachine(outcomes=('preempted', 'timeout'))
    with inner:
        inner.add('WAIT', waiter)
    outer = StateMachine(outcomes=('preempted', 'timeout'))
    with outer:
        outer.add('INNER', inner)
    thread, result = run_in_thread(outer)
    assert waiter.started.wait(2.0)
    outer.request_preempt()
    thread.join(2.0)
    assert result['outcome'] == 'preempted'


def test_shutdown_check_stops_between_states_and_preempts_the_next():
    trace = []
    flag = {'down': False}
    log, loggers = collecting_loggers()

    class Stopper(State):
        def __init__(self):
            super().__init__(outcomes=('ok',))

        def execute(self, ud):
            trace.append('STOPPER')
            flag['down'] = True
            return 'ok'

    sm = StateMachine(outcomes=('preempted', 'timeout'), loggers=loggers,
                      shutdown_check=lambda: flag['down'])
    with sm:
        sm.add('STOPPER', Stopper(), {'ok': 'WAIT'})
        sm.add('WAIT', WaitForPreempt(timeout=5.0))
    t0 = time.monotonic()
    assert sm.execute() == 'preempted'
    assert trace == ['STOPPER'] and time.monotonic() - t0 < 1.0
    assert any('shutdown' in m for m in log['warn'])


# ---- introspection and logging -------------------------------------------------------------------

def test_transition_callback_sees_every_transition_with_userdata_keys():
    trace, events = [], []
    sm = three_state_machine(trace)
    sm.userdata.goal = (1, 2)
    sm.register_transition_cb(events.append)
    sm.execute()
    kinds = [e.kind for e in events]
    assert kinds == ['start'] + ['transition'] * 6 + ['terminate']
    assert events[0].active_state == 'A' and events[0].path == 'SM_ROOT'
    taken = [(e.previous_state, e.outcome, e.target) for e in events[1:-1]]
    assert taken == [('A', 'ok', 'B'), ('B', 'retry', 'A'), ('A', 'ok', 'B'),
                     ('B', 'retry', 'A'), ('A', 'ok', 'B'), ('B', 'ok', 'C')]
    assert [e.active_state for e in events[1:-1]] == ['B', 'A', 'B', 'A', 'B', 'C']
    last = events[-1]
    assert (last.active_state, last.previous_state, last.outcome, last.container_outcome) == \
        (None, 'C', 'succeeded', 'succeeded')
    assert all(e.userdata_keys == ('goal',) for e in events)
    assert events[0].as_dict()['states'] == ['A', 'B', 'C']


def test_nested_events_bubble_up_with_their_path():
    trace, events = [], []
    inner = StateMachine(outcomes=('inner_done',))
    with inner:
        inner.add('X', Scripted('X', ['inner_done'], trace))
    outer = StateMachine(outcomes=('done',))
    with outer:
        outer.add('INNER', inner, transitions={'inner_done': 'done'})
    outer.register_transition_cb(events.append)
    outer.execute()
    assert [(e.path, e.kind) for e in events] == [
        ('SM_ROOT', 'start'), ('SM_ROOT/INNER', 'start'), ('SM_ROOT/INNER', 'terminate'),
        ('SM_ROOT', 'terminate')]


def test_failing_callback_is_logged_not_raised():
    trace = []
    log, loggers = collecting_loggers()
    sm = StateMachine(outcomes=('done',), loggers=loggers)
    with sm:
        sm.add('S', Scripted('S', ['done'], trace))

    def broken(event):
        raise RuntimeError('observer bug')

    sm.register_transition_cb(broken)
    assert sm.execute() == 'done'
    assert any('observer bug' in m for m in log['error'])
    assert any("machine ends with 'done'" in m for m in log['info'])
