"""Unit tests of the waypoint mission (omni_navigation.navigation_sm): the smach machine with
stand-ins for its two ROS states (the move_base action state and the /state_control monitor),
the command filter, the set_goal_action argument parsing, and the waypoint files of worlds/
checked against the walls of the SDF worlds. No ROS master."""
from __future__ import annotations

import math
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import smach
from scipy import ndimage

from omni_navigation.mission.commands import CommandFilter, Mode, parse_command
from omni_navigation.mission.goal_status import GoalStatusCode, status_name
from omni_navigation.mission.patrol import LoopParams, Patrol
from omni_navigation.mission.waypoints import Waypoint, WaypointFileError, load_waypoints
from omni_navigation.navigation_sm import build_navigation_sm

pytestmark = pytest.mark.usefixtures('no_shutdown')
REPO = Path(__file__).resolve().parents[2]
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


# ---- commands and status names ----------

def test_parse_command_accepts_the_two_words_only():
    assert parse_command('waypoint') is Mode.WAYPOINT
    assert parse_command('  IDLE\n') is Mode.IDLE
    for bad in ('go', '', 'waypoints'):
        with pytest.raises(ValueError, match="accepted words are 'idle', 'waypoint'"):
            parse_command(bad)


def test_command_filter_drops_only_a_latched_repeat_of_the_last_command():
    f = CommandFilter()
    first, second, third = {}, {}, {}  # three connections (a header dict each)
    assert f.command('waypoint', '/pub', first, latched=True) is Mode.WAYPOINT
    # the same latched publisher, on the subscription of the next state: its last message again
    assert f.command('waypoint', '/pub', second, latched=True) is None
    assert f.command('idle', '/pub', second, latched=True) is Mode.IDLE   # then a new one
    assert f.command('idle', '/pub', second, latched=True) is Mode.IDLE   # sent again: new
    assert f.command('waypoint', '/other', third, latched=True) is Mode.WAYPOINT  # a new sender
    assert f.command('idle', '/pub', {}, latched=False) is Mode.IDLE  # not latched: always new
    with pytest.raises(ValueError, match="unknown /state_control command 'patrol'"):
        f.command('patrol', '/pub', {}, latched=True)
    assert f.command('patrol', '/pub', {}, latched=True) is None  # its latched repeat: silent


def test_status_codes_match_actionlib():
    from actionlib_msgs.msg import GoalStatus
    for code in S:
        assert getattr(GoalStatus, code.name) == int(code)
    assert status_name(4) == 'ABORTED' and status_name(42) == 'UNKNOWN(42)'


# ---- waypoint files ----------

def test_load_waypoints_reads_the_repo_files():
    for name in ('maze', 'kitchen1', 'report'):
        wps = load_waypoints(REPO / 'worlds' / f'{name}.waypoints.yaml')
        assert len(wps) == 8 and all(isinstance(w, Waypoint) for w in wps)


def test_report_waypoints_are_verbatim():
    wps = load_waypoints(REPO / 'worlds' / 'report.waypoints.yaml')
    assert [(w.x, w.y, w.yaw_deg) for w in wps] == [
        (2, 3, 0), (5, 0, 90), (7, 3, -30), (5, 3, 150), (5, 3, 45), (7.5, -3, 90),
        (5.5, -2.5, -90), (0, -2.5, 90)]


@pytest.mark.parametrize('text, pattern', [
    ('waypoints: []', 'non-empty list'),
    ('[1, 2]', 'non-empty list'),
    ('frame_id: odom\nwaypoints: [{x: 1, y: 2, yaw_deg: 0}]', "frame_id must be 'map'"),
    ('waypoints: [{x: 1, y: 2}]', r"waypoints\[0\]: 'yaw_deg' must be a finite number"),
    ('waypoints: [{x: 1, y: .nan, yaw_deg: 0}]', "'y' must be a finite number"),
    ('waypoints: [{x: 1, y: 2, yaw_deg: 0}, {x: a, y: 2, yaw_deg: 0}]', r'waypoints\[1\]'),
    ('waypoints: [{x: 1, y: 2, yaw: 0}]', "'yaw_deg' must be"),
    ('waypoints: [{x: 1, y: 2, yaw_deg: 0, z: 1}]', r"unknown keys \['z'\]"),
    ('waypoints: [{x: 1', 'cannot read'),
])
def test_bad_waypoint_files_are_rejected_with_file_and_entry(tmp_path, text, pattern):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(WaypointFileError, match=pattern):
        load_waypoints(path)
    with pytest.raises(WaypointFileError, match='cannot read'):
        load_waypoints(tmp_path / 'missing.yaml')


def wall_boxes(world: Path):
    """(cx, cy, yaw, length, thickness) of every box collision in a flattened SDF world,
    parsed here independently of omni_sim."""
    boxes = []
    for link in ET.parse(world).getroot().iter('link'):
        size = link.find('collision/geometry/box/size')
        if size is None:
            continue
        sx, sy, _ = (float(v) for v in size.text.split())
        pose = [float(v) for v in link.find('pose').text.split()]
        boxes.append((pose[0], pose[1], pose[5], sx, sy))
    return boxes


def clearance(points, boxes):
    """Exact 2-D distance [m] from each point to the nearest wall box."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    best = np.full(len(pts), np.inf)
    for cx, cy, yaw, sx, sy in boxes:
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = pts[:, 0] - cx, pts[:, 1] - cy
        ex = np.maximum(np.abs(c * dx + s * dy) - sx / 2, 0.0)
        ey = np.maximum(np.abs(-s * dx + c * dy) - sy / 2, 0.0)
        best = np.minimum(best, np.hypot(ex, ey))
    return best


def reachable_labels(boxes, points, radius, res=0.05):
    """4-connected component of each point (and of the spawn 0, 0) among the raster cells whose
    centre keeps at least ``radius`` from every wall."""
    axis = np.arange(-12.0, 12.0, res)
    gx, gy = np.meshgrid(axis, axis, indexing='ij')
    free = clearance(np.c_[gx.ravel(), gy.ravel()], boxes).reshape(gx.shape) >= radius
    labels, _ = ndimage.label(free)

    def cell(x, y):
        return labels[int(round((x + 12.0) / res)), int(round((y + 12.0) / res))]
    return cell(0.0, 0.0), [cell(x, y) for x, y in points]


@pytest.mark.parametrize('world, min_clearance, route_radius', [
    ('maze', 0.4, 0.6),       # every route between maze waypoints is >= 1.2 m wide
    ('kitchen1', 0.4, 0.5),   # ... and >= 1.0 m in kitchen1 (its 0.98 m corridor avoided)
])
def test_world_waypoints_have_clearance_and_are_reachable(world, min_clearance, route_radius):
    boxes = wall_boxes(REPO / 'worlds' / f'{world}.world')
    wps = load_waypoints(REPO / 'worlds' / f'{world}.waypoints.yaml')
    pts = [(w.x, w.y) for w in wps]
    cl = clearance(pts, boxes)
    assert cl.min() >= min_clearance, dict(zip([w.name for w in wps], cl.round(3), strict=True))
    spawn, labels = reachable_labels(boxes, pts, radius=0.2)  # 0.4 m-wide robot
    assert spawn != 0 and labels == [spawn] * len(pts)
    # wide routes: reachable while keeping route_radius (except the waypoints' own cells)
    spawn, labels = reachable_labels(boxes, pts, radius=min(route_radius, cl.min() - 0.01))
    assert labels == [spawn] * len(pts)


@pytest.mark.parametrize('world, reachable', [
    ('maze', [0, 1, 3, 4]),      # the report's 1, 2, 4, 5; 3, 6, 7, 8 are outside the walls
    ('kitchen1', [1, 6, 7]),     # the report's 2, 7, 8; the others hug a wall
])
def test_report_waypoints_reachability_matches_the_file_comment(world, reachable):
    boxes = wall_boxes(REPO / 'worlds' / f'{world}.world')
    wps = load_waypoints(REPO / 'worlds' / 'report.waypoints.yaml')
    pts = [(w.x, w.y) for w in wps]
    ok = clearance(pts, boxes) >= 0.3
    spawn, labels = reachable_labels(boxes, pts, radius=0.2)
    found = [i for i, (c, lab) in enumerate(zip(ok, labels, strict=True))
             if c and lab == spawn]
    assert found == reachable


# ---- set_goal_action arguments ----------

def test_set_goal_action_arguments():
    from omni_navigation.set_goal_action_node import parse_args
    args = parse_args(['7', '-3', '-30', '--timeout', '60'])
    assert (args.x, args.y, args.th_deg, args.timeout) == (7.0, -3.0, -30.0, 60.0)
    assert args.action == 'move_base' and args.frame == 'map'


@pytest.mark.parametrize('argv', [[], ['1', '2'], ['1', 'two', '3'], ['1', '2', 'nan'],
                                  ['1', '2', '3', '4'], ['1', '2', '3', '--timeout', '-1']])
def test_set_goal_action_usage_errors_exit_2(argv, capsys):
    from omni_navigation.set_goal_action_node import parse_args
    with pytest.raises(SystemExit) as exc:
        parse_args(argv)
    assert exc.value.code == 2
    assert 'usage: set_goal_action' in capsys.readouterr().err


def test_goal_action_builds_the_report_goal():
    import rospy

    from omni_navigation.goal_action import GoalAction
    rospy.rostime.set_rostime_initialized(True)  # rospy time without a node (wall clock)

    class NoClient:
        pass

    goal = GoalAction(client=NoClient()).createGoalAction(2.0, 3.0, 150.0)
    pose = goal.target_pose
    assert pose.header.frame_id == 'map'
    assert (pose.pose.position.x, pose.pose.position.y) == (2.0, 3.0)
    q = pose.pose.orientation
    assert math.isclose(math.degrees(2 * math.atan2(q.z, q.w)), 150.0, abs_tol=1e-9)
    assert math.isclose(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0)
    assert GoalAction(client=NoClient()).getStatus() == S.LOST  # no goal sent yet


def test_patrol_test_waypoints_are_the_maze_ones_plus_one_outside():
    maze = load_waypoints(REPO / 'worlds' / 'maze.waypoints.yaml')
    patrol = load_waypoints(REPO / 'tests' / 'integration' / 'patrol.waypoints.yaml')
    assert patrol[:3] + patrol[4:] == maze
    boxes = wall_boxes(REPO / 'worlds' / 'maze.world')
    spawn, labels = reachable_labels(boxes, [(patrol[3].x, patrol[3].y)], radius=0.2)
    assert labels[0] != spawn  # outside the maze: unreachable


def test_node_parameters_defaults_and_validation():
    from omni_navigation.navigation_sm_node import NavigationSmParams
    params = NavigationSmParams()
    params.validate()
    assert Path(params.waypoints) == REPO / 'worlds' / 'maze.waypoints.yaml'
    assert (params.loop, params.max_retries, params.autostart) == (True, 2, False)
    for field_name, bad, pattern in (('max_retries', -1, 'max_retries'),
                                     ('loop', 'sometimes', 'loop'),
                                     ('autostart', 1, 'autostart'),
                                     ('server_timeout', 0.0, r'server_timeout .*\[0.1, 3600'),
                                     ('server_timeout', math.nan, 'server_timeout'),
                                     ('waypoints', '', 'waypoints'),
                                     ('action_name', '', 'action_name')):
        with pytest.raises(ValueError, match=pattern):
            NavigationSmParams(**{field_name: bad}).validate()
