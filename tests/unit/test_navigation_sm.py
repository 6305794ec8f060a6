"""Unit tests of the waypoint mission (omni_navigation.navigation_sm): the smach machine with
stand-ins for its two ROS states (the move_base action state and the /state_control monitor)
and the patrol's parameters. The commands and the entry points are in
test_navigation_sm_commands.py, the waypoint files in test_navigation_waypoint_files.py. No ROS
master."""
from __future__ import annotations

import threading
import time

import pytest
import smach

from omni_common.waypoints import Waypoint
from omni_navigation.mission.commands import Mode
from omni_navigation.mission.goal_status import GoalStatusCode
from omni_navigation.mission.patrol import LoopParams, Patrol
from omni_navigation.navigation_sm import build_navigation_sm

pytestmark = pytest.mark.usefixtures('no_shutdown')
S = GoalStatusCode
WPS = [Waypoint(float(i), 0.0, 0.0, name=f'w{i}') for i in range(4)]


class Commands:
    """The /state_control commands for the fake monitors: each is seen once, by the monitor
    running when it is sent (or by the next one), as the node's CommandFilter makes it."""

    def __init__(self, initial: Mode | None = None):
        self.cond = threading.Condition()
        self.pending = [initial] if initial is not None else []

    def send(self, mode: Mode) -> None:
        with self.cond:
            self.pending.append(mode)
            self.cond.notify_all()


class FakeMonitor(smach.State):
    """The MonitorState's contract: 'invalid' when the command ``stop_on`` arrives (other
    commands are ignored), 'preempted' on a preempt."""

    def __init__(self, commands: Commands, stop_on: Mode):
        super().__init__(outcomes=['valid', 'invalid', 'preempted'])
        self.commands, self.stop_on = commands, stop_on

    def execute(self, ud):
        with self.commands.cond:
            while True:
                if self.preempt_requested():
                    self.service_preempt()
                    return 'preempted'
                if self.commands.pending and self.commands.pending.pop(0) is self.stop_on:
                    return 'invalid'
                self.commands.cond.wait(0.002)


class FakeMoveBase(smach.State):
    """The SimpleActionState's contract with the patrol's callbacks: ``rule(x, y, attempt)``
    gives each goal's final status, reached after ``active_polls`` polls of 0.5 ms; a preempt
    cancels the goal ('preempted'); ``unavailable``: no server, 'aborted' without a goal."""

    def __init__(self, patrol: Patrol, rule=None, active_polls=2, text='no path to the goal'):
        super().__init__(outcomes=['succeeded', 'aborted', 'preempted'])
        self.patrol, self.rule = patrol, rule or (lambda x, y, attempt: S.SUCCEEDED)
        self.active_polls, self.text = active_polls, text
        self.sent, self.cancels, self.unavailable = [], 0, False

    def execute(self, ud):
        if self.preempt_requested():
            self.service_preempt()
            return 'preempted'
        if self.unavailable:
            return 'aborted'
        wp = self.patrol.goal_sent()
        attempt = sum(1 for g in self.sent if g[:2] == (wp.x, wp.y)) + 1
        self.sent.append((wp.x, wp.y, wp.yaw_deg))
        final = self.rule(wp.x, wp.y, attempt)
        for _ in range(self.active_polls):
            if self.preempt_requested():
                self.cancels += 1
                self.patrol.goal_done(S.PREEMPTED, 'cancelled')
                self.service_preempt()
                return 'preempted'
            time.sleep(0.0005)
        self.patrol.goal_done(final, 'goal reached' if final == S.SUCCEEDED else self.text)
        return 'succeeded' if final == S.SUCCEEDED else 'aborted'


class MachineRun:
    """build_navigation_sm with the fakes, running in a thread."""

    def __init__(self, params: LoopParams, rule=None, initial: Mode | None = None,
                 autostart=False, active_polls=2, waypoints=WPS):
        self.events = []
        self.patrol = Patrol(waypoints, params, on_progress=lambda p: self.events.append(
            (p.event, p.index, p.reason)))
        self.commands = Commands(initial)
        self.move_base = None

        def make_goal_state():
            self.move_base = FakeMoveBase(self.patrol, rule, active_polls)
            return self.move_base

        self.sm = build_navigation_sm(self.patrol, make_goal_state,
                                      lambda mode: FakeMonitor(self.commands, mode),
                                      autostart=autostart)
        self.root_states = []
        self.sm.register_start_cb(lambda ud, states: self.root_states.append(states[0]))
        self.sm.register_transition_cb(lambda ud, states: self.root_states.append(states[0]))
        self.result = {}
        self.thread = threading.Thread(
            target=lambda: self.result.setdefault('outcome', self.sm.execute()), daemon=True)
        self.thread.start()

    def wait(self, predicate, timeout=5.0):
        t0 = time.monotonic()
        while not predicate():
            assert time.monotonic() - t0 < timeout, 'condition not met in time'
            time.sleep(0.001)

    def in_idle(self):
        return self.sm.get_active_states() == ['IDLE'] and \
            self.sm['IDLE'].get_active_states() == ['WAIT_FOR_COMMAND']

    def stop(self):
        """Preempt (the node's shutdown) once the machine waits in IDLE or for a goal."""
        self.wait(lambda: self.in_idle() or self.patrol.progress().goal_active)
        self.sm.request_preempt()
        self.thread.join(5.0)
        assert not self.thread.is_alive()
        return self.result['outcome']

    def sent_x(self):
        return [g[0] for g in self.move_base.sent]


def test_machine_structure_is_the_documented_one():
    run = MachineRun(LoopParams(loop=False))
    sm = run.sm
    assert sorted(sm.get_internal_edges()) == [
        ('preempted', 'IDLE', None), ('preempted', 'WAYPOINT_LOOP', None),
        ('to_idle', 'WAYPOINT_LOOP', 'IDLE'), ('to_waypoint_loop', 'IDLE', 'WAYPOINT_LOOP')]
    loop = sm['WAYPOINT_LOOP']
    assert set(loop.get_children()) == {'PATROL', 'STATE_CONTROL'}
    patrol = loop['PATROL']
    assert sorted((o, f, t) for o, f, t in patrol.get_internal_edges() if t is not None) == [
        ('aborted', 'MOVE_BASE', 'FAILED'), ('next', 'FAILED', 'MOVE_BASE'),
        ('next', 'REACHED', 'MOVE_BASE'), ('preempted', 'MOVE_BASE', 'PAUSED'),
        ('retry', 'FAILED', 'MOVE_BASE'), ('succeeded', 'MOVE_BASE', 'REACHED')]
    assert set(patrol.get_registered_outcomes()) == {'finished', 'stopped', 'paused'}
    for container in (sm, sm['IDLE'], patrol):
        container.check_consistency()
    assert run.stop() == 'preempted'


def test_loop_false_visits_each_waypoint_once_then_goes_idle():
    run = MachineRun(LoopParams(loop=False), autostart=True)
    run.wait(lambda: run.patrol.progress().event == 'finished')
    run.wait(run.in_idle)
    assert run.sent_x() == [0.0, 1.0, 2.0, 3.0]
    p = run.patrol.progress()
    assert (p.reached, p.skipped, p.lap, p.index) == (4, 0, 1, 0)
    assert p.reached_by_index == [1, 1, 1, 1]
    assert run.sm.userdata.progress['reached'] == 4  # copied out of WAYPOINT_LOOP
    assert run.root_states == ['WAYPOINT_LOOP', 'IDLE']
    assert run.stop() == 'preempted'


def test_loop_true_patrols_for_ever_wrapping_the_index():
    run = MachineRun(LoopParams(loop=True), initial=Mode.WAYPOINT)
    run.wait(lambda: run.patrol.progress().reached >= 10)
    run.commands.send(Mode.IDLE)
    run.wait(run.in_idle)
    p = run.patrol.progress()
    assert p.lap == p.reached // 4 and p.index == p.reached % 4
    assert run.sent_x()[:9] == [0, 1, 2, 3, 0, 1, 2, 3, 0]
    assert run.stop() == 'preempted'


@pytest.mark.parametrize('failure', [S.ABORTED, S.REJECTED, S.LOST])
def test_failed_waypoint_is_retried_then_skipped_with_its_reason(logs, failure):
    run = MachineRun(LoopParams(loop=False, max_retries=2),
                     rule=lambda x, y, a: failure if x == 2.0 else S.SUCCEEDED, autostart=True)
    run.wait(lambda: run.patrol.progress().event == 'finished')
    assert run.sent_x() == [0, 1, 2, 2, 2, 3]  # 1 + max_retries attempts
    p = run.patrol.progress()
    assert (p.reached, p.skipped) == (3, 1) and p.skipped_by_index == [0, 0, 1, 0]
    skipped = [m for m in logs['warn'] if 'skipped' in m]
    assert len(skipped) == 1
    assert "waypoint 2 'w2'" in skipped[0] and 'after 3 attempts' in skipped[0]
    assert f'{failure.name}: no path to the goal' in skipped[0]
    assert sum('retry' in m for m in logs['warn']) == 2
    run.stop()


def test_retry_that_succeeds_counts_as_reached():
    run = MachineRun(LoopParams(loop=False, max_retries=2), autostart=True,
                     rule=lambda x, y, a: S.ABORTED if (x == 1.0 and a == 1) else S.SUCCEEDED)
    run.wait(lambda: run.patrol.progress().event == 'finished')
    assert run.sent_x() == [0, 1, 1, 2, 3]
    assert (run.patrol.progress().reached, run.patrol.progress().skipped) == (4, 0)
    run.stop()


def test_max_retries_zero_skips_at_the_first_failure():
    run = MachineRun(LoopParams(loop=False, max_retries=0), autostart=True,
                     rule=lambda x, y, a: S.ABORTED if x == 0.0 else S.SUCCEEDED)
    run.wait(lambda: run.patrol.progress().event == 'finished')
    assert run.sent_x() == [0, 1, 2, 3]
    assert run.patrol.progress().skipped_by_index == [1, 0, 0, 0]
    run.stop()


def test_idle_cancels_and_waypoint_resumes_the_same_waypoint_with_fresh_retries():
    run = MachineRun(LoopParams(loop=False, max_retries=1), active_polls=200,
                     rule=lambda x, y, a: S.ABORTED if x == 1.0 and a < 3 else S.SUCCEEDED)
    run.wait(run.in_idle)
    assert run.move_base.sent == []  # IDLE first, as the report: nothing sent before "waypoint"
    run.commands.send(Mode.WAYPOINT)
    run.wait(lambda: run.patrol.progress().index == 1 and run.patrol.progress().attempt == 2)
    run.commands.send(Mode.IDLE)  # waypoint 1 failed once, its retry is in flight
    run.wait(run.in_idle)
    p = run.patrol.progress()
    assert run.move_base.cancels == 1 and p.event == 'paused'
    assert p.index == 1 and not p.goal_active and p.attempt == 0
    n_sent = len(run.move_base.sent)
    run.commands.send(Mode.WAYPOINT)
    run.wait(lambda: len(run.move_base.sent) > n_sent)
    assert run.move_base.sent[n_sent][0] == 1.0  # resumed at the same waypoint, attempt 1
    run.wait(lambda: run.patrol.progress().event == 'finished')
    assert run.patrol.progress().skipped == 0  # attempt 3 (1st after the resume) succeeded
    run.wait(run.in_idle)
    assert run.root_states == ['IDLE', 'WAYPOINT_LOOP', 'IDLE', 'WAYPOINT_LOOP', 'IDLE']
    assert run.stop() == 'preempted'


def test_a_preempt_cancels_the_goal_in_flight_and_ends_the_machine():
    run = MachineRun(LoopParams(loop=True), initial=Mode.WAYPOINT, active_polls=100000)
    run.wait(lambda: run.patrol.progress().goal_active)
    assert run.stop() == 'preempted'
    assert run.move_base.cancels == 1 and run.patrol.progress().event == 'paused'
    assert not run.sm.preempt_requested()  # every state serviced it


def test_goal_cancelled_by_another_client_stops_the_patrol(logs):
    run = MachineRun(LoopParams(loop=True), initial=Mode.WAYPOINT,
                     rule=lambda x, y, a: S.PREEMPTED if x == 1.0 else S.SUCCEEDED)
    run.wait(lambda: run.patrol.progress().event == 'preempted_externally')
    run.wait(lambda: run.sm.get_active_states() == ['IDLE'])
    p = run.patrol.progress()
    assert p.index == 1 and p.reached == 1 and p.skipped == 0
    assert any('cancelled by another client' in m for m in logs['warn'])
    run.stop()


def test_unavailable_server_stops_the_patrol_without_using_retries(logs):
    run = MachineRun(LoopParams(), initial=None, waypoints=WPS)
    run.wait(run.in_idle)
    run.move_base.unavailable = True
    run.commands.send(Mode.WAYPOINT)
    run.wait(lambda: run.patrol.progress().event == 'server_unavailable')
    run.wait(lambda: run.sm.get_active_states() == ['IDLE'])
    p = run.patrol.progress()
    assert p.attempt == 0 and p.skipped == 0 and p.reason == 'the action server is not available'
    assert any('cannot send waypoint 0' in m for m in logs['error'])
    run.stop()


def test_progress_callback_reports_every_event():
    run = MachineRun(LoopParams(loop=False, max_retries=1), autostart=True,
                     rule=lambda x, y, a: S.ABORTED if x == 3.0 else S.SUCCEEDED)
    run.wait(lambda: run.patrol.progress().event == 'finished')
    assert [e[0] for e in run.events] == ['sent', 'reached'] * 3 + [
        'sent', 'retry', 'sent', 'skipped', 'finished']
    assert run.events[-2] == ('skipped', 3, 'ABORTED: no path to the goal')
    run.stop()


def test_loop_params_are_validated():
    for bad in (-1, 1.5, True, 101):
        with pytest.raises(ValueError, match='max_retries'):
            LoopParams(max_retries=bad).validate()
    with pytest.raises(ValueError, match='loop'):
        LoopParams(loop='yes').validate()
    with pytest.raises(ValueError, match='at least one waypoint'):
        Patrol([])
