"""Unit tests of the waypoint mission (omni_navigation.navigation_sm) with a fake GoalAction,
the set_goal_action argument parsing, and the waypoint files of worlds/ checked against the
walls of the SDF worlds. No ROS master."""
from __future__ import annotations

import math
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from omni_navigation.navigation_sm import (
    GoalActionError,
    GoalStatusCode,
    LoopParams,
    Mode,
    ModeSwitch,
    Timing,
    Waypoint,
    WaypointFileError,
    WaypointLoop,
    build_navigation_sm,
    load_waypoints,
    parse_command,
    status_name,
)
from omni_navigation.state_machine import Loggers

REPO = Path(__file__).resolve().parents[2]
S = GoalStatusCode


class FakeGoals:
    """A GoalAction stand-in. ``rule(x, y, attempt) -> final status`` decides each goal; a goal
    stays ACTIVE for ``active_polls`` getStatus calls, then reports its final status."""

    def __init__(self, rule=None, active_polls=2, text='no path to the goal'):
        self.rule = rule or (lambda x, y, attempt: S.SUCCEEDED)
        self.active_polls, self.text = active_polls, text
        self.sent, self.cancels = [], 0
        self.unavailable = False
        self._lock = threading.Lock()
        self._polls, self._final = 0, S.LOST

    def moveToGoal(self, x, y, th_deg, feedbackCallback=None):
        if self.unavailable:
            raise GoalActionError("action server 'move_base' not available after 1 s")
        with self._lock:
            attempt = sum(1 for g in self.sent if g[:2] == (x, y)) + 1
            self.sent.append((x, y, th_deg))
            self._polls, self._final = 0, self.rule(x, y, attempt)

    def getStatus(self):
        with self._lock:
            self._polls += 1
            if self._final == S.PREEMPTED:  # someone else cancels it at once
                return S.PREEMPTED
            return S.ACTIVE if self._polls <= self.active_polls else self._final

    def getStatusText(self):
        return self.text if self._final != S.SUCCEEDED else 'goal reached'

    def cancel(self):
        with self._lock:
            self.cancels += 1
            self._final = S.PREEMPTED


WPS = [Waypoint(float(i), 0.0, 0.0, name=f'w{i}') for i in range(4)]


def collecting_loggers():
    log = {'debug': [], 'info': [], 'warn': [], 'error': []}
    return log, Loggers(*(log[k].append for k in ('debug', 'info', 'warn', 'error')))


def run_until_stop(loop, max_steps=500):
    result = loop.start()
    for _ in range(max_steps):
        if result is not None:
            return result
        result = loop.step()
    raise AssertionError('loop did not stop')


# ---- WaypointLoop ----------

def test_loop_false_visits_each_waypoint_once_then_finishes():
    goals = FakeGoals()
    loop = WaypointLoop(WPS, goals, LoopParams(loop=False))
    assert run_until_stop(loop) == 'finished'
    assert [g[0] for g in goals.sent] == [0.0, 1.0, 2.0, 3.0]
    p = loop.progress()
    assert (p.reached, p.skipped, p.lap, p.index, p.event) == (4, 0, 1, 0, 'finished')
    assert p.reached_by_index == [1, 1, 1, 1]


def test_loop_true_patrols_for_ever_wrapping_the_index():
    goals = FakeGoals()
    loop = WaypointLoop(WPS, goals, LoopParams(loop=True))
    loop.start()
    for _ in range(200):
        assert loop.step() is None
    p = loop.progress()
    # each goal takes 2 ACTIVE polls + 1 final poll = 3 steps; 200 steps -> 66 reached
    assert p.reached == 66 and p.lap == 16 and p.index == 66 % 4
    assert [g[0] for g in goals.sent[:9]] == [0, 1, 2, 3, 0, 1, 2, 3, 0]


@pytest.mark.parametrize('failure', [S.ABORTED, S.REJECTED, S.LOST])
def test_failed_waypoint_is_retried_then_skipped_with_its_reason(failure):
    goals = FakeGoals(rule=lambda x, y, a: failure if x == 2.0 else S.SUCCEEDED)
    log, loggers = collecting_loggers()
    loop = WaypointLoop(WPS, goals, LoopParams(loop=False, max_retries=2), loggers)
    assert run_until_stop(loop) == 'finished'
    assert [g[0] for g in goals.sent] == [0, 1, 2, 2, 2, 3]  # 1 + max_retries attempts
    p = loop.progress()
    assert (p.reached, p.skipped) == (3, 1) and p.skipped_by_index == [0, 0, 1, 0]
    skipped = [m for m in log['warn'] if 'skipped' in m]
    assert len(skipped) == 1
    assert "waypoint 2 'w2'" in skipped[0] and 'after 3 attempts' in skipped[0]
    assert f'{failure.name}: no path to the goal' in skipped[0]
    assert sum('retry' in m for m in log['warn']) == 2


def test_retry_that_succeeds_counts_as_reached():
    goals = FakeGoals(rule=lambda x, y, a: S.ABORTED if (x == 1.0 and a == 1) else S.SUCCEEDED)
    loop = WaypointLoop(WPS, goals, LoopParams(loop=False, max_retries=2))
    run_until_stop(loop)
    assert [g[0] for g in goals.sent] == [0, 1, 1, 2, 3]
    assert (loop.progress().reached, loop.progress().skipped) == (4, 0)


def test_max_retries_zero_skips_at_the_first_failure():
    goals = FakeGoals(rule=lambda x, y, a: S.ABORTED if x == 0.0 else S.SUCCEEDED)
    loop = WaypointLoop(WPS, goals, LoopParams(loop=False, max_retries=0))
    run_until_stop(loop)
    assert [g[0] for g in goals.sent] == [0, 1, 2, 3]
    assert loop.progress().skipped_by_index == [1, 0, 0, 0]


def test_pause_cancels_and_start_resumes_the_same_waypoint_with_fresh_retries():
    goals = FakeGoals(rule=lambda x, y, a: S.ABORTED if x == 1.0 and a < 3 else S.SUCCEEDED,
                      active_polls=5)
    loop = WaypointLoop(WPS, goals, LoopParams(loop=False, max_retries=1))
    loop.start()
    while loop.progress().index != 1 or loop.progress().attempt != 2:
        loop.step()  # waypoint 1 failed once, its retry is in flight
    loop.pause()
    assert goals.cancels == 1 and loop.progress().event == 'paused'
    assert loop.progress().index == 1 and not loop.progress().goal_active
    assert loop.start() is None
    assert goals.sent[-1][0] == 1.0 and loop.progress().attempt == 1
    assert run_until_stop(loop) == 'finished'
    # attempt 3 of waypoint 1 (first after the resume) succeeds: not skipped
    assert loop.progress().skipped == 0


def test_goal_cancelled_by_another_client_stops_the_loop():
    goals = FakeGoals(rule=lambda x, y, a: S.PREEMPTED if x == 1.0 else S.SUCCEEDED)
    loop = WaypointLoop(WPS, goals, LoopParams(loop=True))
    assert run_until_stop(loop) == 'preempted_externally'
    assert loop.progress().index == 1 and loop.progress().reached == 1


def test_unavailable_server_stops_the_loop_without_using_retries():
    goals = FakeGoals()
    goals.unavailable = True
    log, loggers = collecting_loggers()
    loop = WaypointLoop(WPS, goals, LoopParams(), loggers)
    assert loop.start() == 'server_unavailable'
    assert loop.progress().attempt == 0 and loop.progress().skipped == 0
    assert 'not available' in log['error'][0]


def test_progress_callback_reports_every_event():
    events = []
    goals = FakeGoals(rule=lambda x, y, a: S.ABORTED if x == 3.0 else S.SUCCEEDED)
    loop = WaypointLoop(WPS, goals, LoopParams(loop=False, max_retries=1),
                        on_progress=lambda p: events.append((p.event, p.index, p.reason)))
    run_until_stop(loop)
    assert [e[0] for e in events] == ['sent', 'reached'] * 3 + [
        'sent', 'retry', 'sent', 'skipped', 'finished']
    assert events[-2] == ('skipped', 3, 'ABORTED: no path to the goal')


def test_loop_params_are_validated():
    for bad in (-1, 1.5, True, 101):
        with pytest.raises(ValueError, match='max_retries'):
            LoopParams(max_retries=bad).validate()
    with pytest.raises(ValueError, match='loop'):
        LoopParams(loop='yes').validate()
    with pytest.raises(ValueError, match='at least one waypoint'):
        WaypointLoop([], FakeGoals())


# ---- commands and status names ----------

def test_parse_command_accepts_the_two_words_only():
    assert parse_command('waypoint') is Mode.WAYPOINT
    assert parse_command('  IDLE\n') is Mode.IDLE
    for bad in ('go', '', 'waypoints'):
        with pytest.raises(ValueError, match="accepted words are 'idle', 'waypoint'"):
            parse_command(bad)


def test_mode_switch_reports_changes():
    mode = ModeSwitch()
    assert mode.get() is Mode.IDLE
    assert mode.request(Mode.WAYPOINT) and not mode.request(Mode.WAYPOINT)


def test_status_codes_match_actionlib():
    from actionlib_msgs.msg import GoalStatus
    for code in S:
        assert getattr(GoalStatus, code.name) == int(code)
    assert status_name(4) == 'ABORTED' and status_name(42) == 'UNKNOWN(42)'


# ---- the machine IDLE <-> WAYPOINT_LOOP ----------

class MachineRun:
    """Runs build_navigation_sm in a thread with a fast fake sleep."""

    def __init__(self, goals, params, initial=Mode.IDLE):
        self.goals, self.mode, self.events = goals, ModeSwitch(initial), []
        self.loop = WaypointLoop(WPS, goals, params)
        timing = Timing(sleep=lambda s: time.sleep(0.0005))
        self.sm = build_navigation_sm(self.loop, self.mode, timing)
        self.sm.register_transition_cb(self.events.append)
        self.result = {}
        self.thread = threading.Thread(
            target=lambda: self.result.setdefault('outcome', self.sm.execute()))
        self.thread.start()

    def wait(self, predicate, timeout=5.0):
        t0 = time.monotonic()
        while not predicate():
            assert time.monotonic() - t0 < timeout, 'condition not met in time'
            time.sleep(0.001)

    def stop(self):
        self.sm.request_preempt()
        self.thread.join(5.0)
        assert not self.thread.is_alive()
        return self.result['outcome']


def test_machine_idle_cancels_and_waypoint_resumes_at_the_same_index():
    goals = FakeGoals(active_polls=20)
    run = MachineRun(goals, LoopParams(loop=True))
    run.wait(lambda: run.sm.get_active_states() == ['IDLE'])
    assert goals.sent == []  # IDLE first, as the report: nothing sent before "waypoint"
    run.mode.request(Mode.WAYPOINT)
    run.wait(lambda: run.loop.progress().reached >= 2 and run.loop.progress().goal_active)
    run.mode.request(Mode.IDLE)
    run.wait(lambda: run.sm.get_active_states() == ['IDLE'])
    index, n_sent = run.loop.progress().index, len(goals.sent)
    assert goals.cancels == 1 and goals.sent[-1][0] == WPS[index].x
    run.mode.request(Mode.WAYPOINT)
    run.wait(lambda: len(goals.sent) > n_sent)
    assert goals.sent[n_sent][0] == WPS[index].x  # resumed at the same waypoint
    assert run.stop() == 'preempted'
    assert goals.cancels == 2  # the preempt (node shutdown) cancels the goal in flight
    taken = [(e.previous_state, e.outcome, e.target)
             for e in run.events if e.kind == 'transition']
    assert taken[:3] == [('IDLE', 'to_waypoint_loop', 'WAYPOINT_LOOP'),
                         ('WAYPOINT_LOOP', 'to_idle', 'IDLE'),
                         ('IDLE', 'to_waypoint_loop', 'WAYPOINT_LOOP')]
    assert all(e.userdata_keys == ('progress',) for e in run.events)


def test_machine_with_loop_false_returns_to_idle_after_the_last_waypoint():
    goals = FakeGoals(rule=lambda x, y, a: S.ABORTED if x == 1.0 else S.SUCCEEDED)
    run = MachineRun(goals, LoopParams(loop=False, max_retries=2), initial=Mode.WAYPOINT)
    run.wait(lambda: run.loop.progress().event == 'finished')
    run.wait(lambda: run.sm.get_active_states() == ['IDLE'])
    p = run.loop.progress()
    assert (p.reached, p.skipped, p.index) == (3, 1, 0) and run.mode.get() is Mode.IDLE
    assert len(goals.sent) == 6
    assert run.sm.userdata.progress['skipped'] == 1
    assert run.stop() == 'preempted'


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
                                     ('loop_period', math.nan, 'loop_period'),
                                     ('waypoints', '', 'waypoints'),
                                     ('action_name', '', 'action_name')):
        with pytest.raises(ValueError, match=pattern):
            NavigationSmParams(**{field_name: bad}).validate()
