"""smach (dropins/smach), preemption and the shutdown check: against smach's documented behaviour
(the wiki tutorials and the API documentation of executive_smach); where that and smach 2.5.2's
code disagree, against the code, each test's docstring saying which. No ROS: smach is pure
Python."""
from __future__ import annotations

import threading

import pytest
import smach
from smach import util as smach_util
from smach_test_states import Recorder, Waiter, run_in_thread

pytestmark = pytest.mark.usefixtures('no_shutdown')


# ---- preemption -----------------------------------------------------------------------------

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
