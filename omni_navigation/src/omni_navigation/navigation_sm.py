"""The waypoint mission of the report (chapter 5.3.5) as a smach machine: IDLE <-> WAYPOINT_LOOP.

The report's ``navigation_sm.py`` drove the robot through eight waypoints with SMACH: IDLE waits
for "waypoint" on /state_control, WAYPOINT_LOOP sends the waypoints one after the other to
move_base and goes back to IDLE (goal cancelled, index kept) on "idle". This module keeps that
behaviour and adds what the report listed as future work: an ABORTED / REJECTED / LOST goal is
retried up to ``max_retries`` times and then skipped with its reason logged, and ``loop=False``
stops in IDLE after the last waypoint instead of patrolling for ever.

The machine (``build_navigation_sm``, on the ``smach`` package; userdata ``progress``)::

    SM_ROOT                                     outcomes: preempted
    |- IDLE (StateMachine)                      to_waypoint_loop -> WAYPOINT_LOOP, preempted
    |  '- WAIT_FOR_COMMAND (monitor)            invalid ("waypoint") -> to_waypoint_loop
    '- WAYPOINT_LOOP (Concurrence)              to_idle -> IDLE, preempted
       |- PATROL (StateMachine)                 finished | stopped | paused
       |  |- MOVE_BASE (action state)           succeeded -> REACHED, aborted -> FAILED,
       |  |                                     preempted -> PAUSED
       |  |- REACHED                            next -> MOVE_BASE, finished
       |  |- FAILED                             retry | next -> MOVE_BASE, finished, stopped
       |  '- PAUSED                             paused
       '- STATE_CONTROL (monitor)               invalid ("idle")

Whichever child of WAYPOINT_LOOP ends first preempts the other: "idle" preempts PATROL (the goal
is cancelled, PAUSED keeps the index); the end of the patrol (loop false), a goal cancelled by
another client or an unavailable server stop the monitor. The ROS states (MOVE_BASE: a
smach_ros SimpleActionState on move_base; the monitors: MonitorStates on /state_control) come
from factories, so the machine is built and tested here without ROS; ``navigation_sm_node``
gives the real ones.

Pieces: ``Waypoint`` / ``load_waypoints`` (the YAML files of ``worlds/``), ``parse_command`` and
``CommandFilter`` (the /state_control words, each command acted on once), ``Patrol`` (which
waypoint, attempts, retries and skips; publishes ``Progress``), ``build_navigation_sm``.
"""
from __future__ import annotations

import enum
import math
import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import smach
import yaml

from omni_common.params import Params, param


class GoalStatusCode(enum.IntEnum):
    """The values of actionlib_msgs/GoalStatus (kept here so this module needs no ROS)."""

    PENDING = 0
    ACTIVE = 1
    PREEMPTED = 2
    SUCCEEDED = 3
    ABORTED = 4
    REJECTED = 5
    PREEMPTING = 6
    RECALLING = 7
    RECALLED = 8
    LOST = 9


IN_PROGRESS = frozenset({GoalStatusCode.PENDING, GoalStatusCode.ACTIVE,
                         GoalStatusCode.PREEMPTING, GoalStatusCode.RECALLING})
FAILED = frozenset({GoalStatusCode.ABORTED, GoalStatusCode.REJECTED, GoalStatusCode.LOST})
CANCELLED = frozenset({GoalStatusCode.PREEMPTED, GoalStatusCode.RECALLED})


def status_name(code: int) -> str:
    """'SUCCEEDED' for 3, etc.; 'UNKNOWN(<code>)' for a value outside GoalStatus."""
    try:
        return GoalStatusCode(code).name
    except ValueError:
        return f'UNKNOWN({code})'


# ---- waypoint files ---------------------------------------------------------------------

class WaypointFileError(ValueError):
    """A waypoint file cannot be read or is malformed (the message names file and entry)."""


@dataclass(frozen=True)
class Waypoint:
    """A goal pose in the map frame: x [m], y [m], yaw_deg [deg]; ``name`` only for logs."""

    x: float
    y: float
    yaw_deg: float
    name: str = ''

    def describe(self, index: int) -> str:
        label = f" '{self.name}'" if self.name else ''
        return f'waypoint {index}{label} ({self.x:.2f}, {self.y:.2f}, {self.yaw_deg:g} deg)'

    def as_dict(self) -> dict:
        return {'x': self.x, 'y': self.y, 'yaw_deg': self.yaw_deg, 'name': self.name}


def _waypoint_from_entry(entry, where: str) -> Waypoint:
    if not isinstance(entry, dict):
        raise WaypointFileError(f'{where}: expected a mapping with x, y, yaw_deg, got {entry!r}')
    values = []
    for key in ('x', 'y', 'yaw_deg'):
        value = entry.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise WaypointFileError(f"{where}: '{key}' must be a finite number, got {value!r}")
        values.append(float(value))
    unknown = set(entry) - {'x', 'y', 'yaw_deg', 'name'}
    if unknown:
        raise WaypointFileError(f'{where}: unknown keys {sorted(unknown)} (accepted: x, y, '
                                'yaw_deg, name)')
    return Waypoint(*values, name=str(entry.get('name', '')))


def load_waypoints(path: str | Path) -> list[Waypoint]:
    """Read a waypoint YAML file: ``frame_id: map`` (optional) and ``waypoints:`` a non-empty
    list of ``{x, y, yaw_deg, name?}``. Raises WaypointFileError naming the file and entry."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise WaypointFileError(f'{path}: cannot read waypoints: {exc}') from exc
    if not isinstance(doc, dict) or not isinstance(doc.get('waypoints'), list) \
            or not doc['waypoints']:
        raise WaypointFileError(f"{path}: expected a mapping with a non-empty list 'waypoints'")
    frame = doc.get('frame_id', 'map')
    if frame != 'map':
        raise WaypointFileError(f"{path}: frame_id must be 'map' (goals are sent in the map "
                                f'frame), got {frame!r}')
    return [_waypoint_from_entry(e, f'{path}: waypoints[{i}]')
            for i, e in enumerate(doc['waypoints'])]


# ---- /state_control ---------------------------------------------------------------------

class Mode(str, enum.Enum):
    """The words of /state_control and the mode each requests."""

    IDLE = 'idle'
    WAYPOINT = 'waypoint'


ACCEPTED_WORDS = tuple(m.value for m in Mode)


def parse_command(text: str) -> Mode:
    """'waypoint' or 'idle' (case and surrounding blanks ignored); ValueError otherwise, naming
    the accepted words."""
    word = str(text).strip().lower()
    for mode in Mode:
        if word == mode.value:
            return mode
    raise ValueError(f"unknown /state_control command {text!r}: accepted words are "
                     + ', '.join(f"'{w}'" for w in ACCEPTED_WORDS))


class CommandFilter:
    """Turns /state_control messages into commands, each message acted on once.

    The monitors subscribe anew each time IDLE or WAYPOINT_LOOP starts, and a latched publisher
    (``rostopic pub``, the tests, the demo) then delivers its last message again. That copy is
    the first message of a new connection from a latching publisher, and repeats what this
    publisher sent last: it is not a new command, so ``command`` returns None for it (else a
    patrol that ended would start again on the "waypoint" that started it).
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._last: dict[str, str] = {}  # publisher -> the data of its last message handled
        self._connections: deque = deque(maxlen=64)  # connections that delivered a message

    def command(self, data: str, sender: str, connection, latched: bool) -> Mode | None:
        """The Mode requested, or None for a latched copy already handled; ValueError (naming
        the accepted words) for an unknown word."""
        with self._lock:
            first = not any(c is connection for c in self._connections)
            if first:
                self._connections.append(connection)
            if first and latched and self._last.get(sender) == data:
                return None
            self._last[sender] = data
        return parse_command(data)


# ---- the patrol -----------------------------------------------------------------------------

@dataclass(frozen=True)
class LoopParams(Params):
    """Waypoint loop settings: loop for ever or stop after the last waypoint; retries."""

    loop: bool = True
    # [attempts] extra attempts after a failed one, then skip
    max_retries: int = param(2, ge=0, le=100)


@dataclass
class Progress:
    """The patrol's state, as published on ~current_waypoint (``as_dict``).

    index: waypoint now (or next) targeted, 0-based; attempt: goals sent for it since it became
    current (1 = first try); reached / skipped: totals since start; lap: completed passes;
    reached_by_index / skipped_by_index: per-waypoint totals; event: the last thing that
    happened (start, sent, reached, retry, skipped, paused, finished, preempted_externally,
    server_unavailable); reason: why for retry / skipped / preempted_externally /
    server_unavailable.
    """

    total: int
    index: int = 0
    attempt: int = 0
    reached: int = 0
    skipped: int = 0
    lap: int = 0
    goal_active: bool = False
    event: str = 'start'
    reason: str = ''
    reached_by_index: list[int] = field(default_factory=list)
    skipped_by_index: list[int] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, list) else v) for k, v in self.__dict__.items()}


class Patrol:
    """Which waypoint is next and what to do with each goal's result.

    The machine's states call it: ``begin`` (WAYPOINT_LOOP starts: fresh attempts),
    ``goal_sent`` (MOVE_BASE sends the current waypoint), ``goal_done(status, text)`` (its
    result), then one of ``after_success`` -> 'next' | 'finished', ``after_failure`` ->
    'retry' | 'next' | 'finished' | 'stopped' (a goal cancelled by someone else, e.g. a goal
    from rviz, or no result at all: the server is unavailable) and ``pause`` ("idle": the index
    is kept, the retries start afresh on resume). ``on_progress(Progress)`` is called on every
    event. Logs through smach's injected loggers.
    """

    def __init__(self, waypoints: list[Waypoint], params: LoopParams | None = None,
                 on_progress: Callable[[Progress], None] | None = None,
                 unavailable_reason: str = 'the action server is not available'):
        if not waypoints:
            raise ValueError('Patrol needs at least one waypoint')
        params = params or LoopParams()
        params.validate()
        self._wps = list(waypoints)
        self._params = params
        self._on_progress = on_progress
        self._unavailable = unavailable_reason
        self._lock = threading.RLock()  # the machine's thread writes, publishers read
        self._result: tuple[int, str] | None = None
        n = len(self._wps)
        self._p = Progress(total=n, reached_by_index=[0] * n, skipped_by_index=[0] * n)

    @property
    def waypoints(self) -> list[Waypoint]:
        return list(self._wps)

    def progress(self) -> Progress:
        with self._lock:
            p = self._p
            return Progress(**{**p.__dict__, 'reached_by_index': list(p.reached_by_index),
                               'skipped_by_index': list(p.skipped_by_index)})

    def current(self) -> Waypoint:
        return self._wps[self._p.index]

    def begin(self) -> None:
        """WAYPOINT_LOOP starts (first start or resume): the current waypoint, fresh tries."""
        with self._lock:
            self._p.attempt = 0

    def goal_sent(self) -> Waypoint:
        """The waypoint MOVE_BASE sends now (its attempt counted)."""
        with self._lock:
            p = self._p
            p.attempt += 1
            p.goal_active = True
            self._result = None
            smach.loginfo(f'goal sent: {self.current().describe(p.index)}, attempt {p.attempt} of '
                          f'{self._params.max_retries + 1}')
            self._emit('sent')
            return self.current()

    def goal_done(self, status: int, text: str) -> None:
        """The goal's final GoalStatus and the server's text."""
        with self._lock:
            self._p.goal_active = False
            self._result = (int(status), str(text or ''))

    def after_success(self) -> str:
        with self._lock:
            p = self._p
            self._result = None
            p.reached += 1
            p.reached_by_index[p.index] += 1
            smach.loginfo(f'{self.current().describe(p.index)} reached (reached {p.reached}, '
                          f'skipped {p.skipped})')
            self._emit('reached')
            return self._advance()

    def after_failure(self) -> str:
        with self._lock:
            p = self._p
            result, self._result = self._result, None
            p.goal_active = False
            wp = self.current().describe(p.index)
            if result is None:
                smach.logerr(f'cannot send {wp}: {self._unavailable}')
                self._emit('server_unavailable', self._unavailable)
                return 'stopped'
            status, text = result
            if status in CANCELLED:
                reason = f'{status_name(status)}: {text or "cancelled"}'
                smach.logwarn(f'goal of {wp} was cancelled by another client ({reason}); going '
                              'idle, index kept')
                p.attempt = 0
                self._emit('preempted_externally', reason)
                return 'stopped'
            reason = f'{status_name(status)}: {text or "no reason given"}'
            if p.attempt <= self._params.max_retries:
                smach.logwarn(f'{wp} failed ({reason}); retry {p.attempt} of '
                              f'{self._params.max_retries}')
                self._emit('retry', reason)
                return 'retry'
            p.skipped += 1
            p.skipped_by_index[p.index] += 1
            smach.logwarn(f'{wp} skipped after {p.attempt} attempts: {reason}')
            self._emit('skipped', reason)
            return self._advance()

    def pause(self) -> str:
        """The "idle" command (or a preempt) stopped MOVE_BASE: keep the index."""
        with self._lock:
            p = self._p
            cancelled = p.goal_active or (self._result is not None
                                          and self._result[0] in CANCELLED)
            self._result = None
            what = 'goal cancelled' if cancelled else 'no goal in flight'
            p.goal_active = False
            p.attempt = 0
            smach.loginfo(f'paused at {self.current().describe(p.index)}: {what}')
            self._emit('paused')
            return 'paused'

    def _advance(self) -> str:
        p = self._p
        p.index += 1
        p.attempt = 0
        if p.index == len(self._wps):
            p.index = 0
            p.lap += 1
            if not self._params.loop:
                smach.loginfo(f'last waypoint done (reached {p.reached}, skipped '
                              f'{p.skipped}); loop is false: stopping')
                self._emit('finished')
                return 'finished'
        return 'next'

    def _emit(self, event: str, reason: str = '') -> None:
        with self._lock:
            self._p.event = event
            self._p.reason = reason
        if self._on_progress is not None:
            self._on_progress(self.progress())


# ---- the machine ------------------------------------------------------------------------------

GoalStateFactory = Callable[[], smach.State]   # outcomes succeeded, aborted, preempted
MonitorFactory = Callable[[Mode], smach.State]  # outcomes valid, invalid (on that command),
#                                                  preempted


def _step(patrol: Patrol, decide: Callable[[], str]) -> Callable:
    """A CBState callback: the patrol's decision, with the progress copied into userdata."""
    def cb(ud):
        outcome = decide()
        ud.progress = patrol.progress().as_dict()
        return outcome
    return cb


def _idle(patrol: Patrol, make_monitor: MonitorFactory) -> smach.StateMachine:
    idle = smach.StateMachine(outcomes=['to_waypoint_loop', 'preempted'],
                              input_keys=['progress'])
    idle.register_start_cb(lambda ud, initial: smach.loginfo(
        "IDLE: waiting for 'waypoint' on /state_control (next waypoint "
        f'{patrol.progress().index})'))
    with idle:
        smach.StateMachine.add('WAIT_FOR_COMMAND', make_monitor(Mode.WAYPOINT),
                               transitions={'invalid': 'to_waypoint_loop',
                                            'valid': 'WAIT_FOR_COMMAND',
                                            'preempted': 'preempted'})
    return idle


def _patrol(patrol: Patrol, make_goal_state: GoalStateFactory) -> smach.StateMachine:
    sm = smach.StateMachine(outcomes=['finished', 'stopped', 'paused'], input_keys=['progress'],
                            output_keys=['progress'])
    sm.register_start_cb(lambda ud, initial: patrol.begin())
    with sm:
        smach.StateMachine.add('MOVE_BASE', make_goal_state(),
                               transitions={'succeeded': 'REACHED', 'aborted': 'FAILED',
                                            'preempted': 'PAUSED'})
        smach.StateMachine.add('REACHED', smach.CBState(
            _step(patrol, patrol.after_success), outcomes=['next', 'finished'],
            output_keys=['progress']), transitions={'next': 'MOVE_BASE'})
        smach.StateMachine.add('FAILED', smach.CBState(
            _step(patrol, patrol.after_failure), outcomes=['retry', 'next', 'finished', 'stopped'],
            output_keys=['progress']), transitions={'retry': 'MOVE_BASE', 'next': 'MOVE_BASE'})
        smach.StateMachine.add('PAUSED', smach.CBState(
            _step(patrol, patrol.pause), outcomes=['paused'], output_keys=['progress']))
    return sm


def _waypoint_loop(patrol: Patrol, make_goal_state: GoalStateFactory,
                   make_monitor: MonitorFactory) -> smach.Concurrence:
    loop = smach.Concurrence(outcomes=['to_idle', 'preempted'], default_outcome='to_idle',
                             input_keys=['progress'], output_keys=['progress'],
                             outcome_map={'preempted': {'PATROL': 'paused',
                                                        'STATE_CONTROL': 'preempted'}},
                             child_termination_cb=lambda outcomes: True)
    with loop:
        smach.Concurrence.add('PATROL', _patrol(patrol, make_goal_state))
        smach.Concurrence.add('STATE_CONTROL', make_monitor(Mode.IDLE))
    return loop


def build_navigation_sm(patrol: Patrol, make_goal_state: GoalStateFactory,
                        make_monitor: MonitorFactory,
                        autostart: bool = False) -> smach.StateMachine:
    """SM_ROOT (see the module docstring); starts in IDLE, or WAYPOINT_LOOP if autostart.

    Its only outcome, 'preempted', comes from a preempt (the node's shutdown). A preempt that
    reaches WAYPOINT_LOOP ends it 'preempted' once its children have serviced it (the
    Concurrence's rule, see smach.concurrence), and SM_ROOT ends with it; the node also stops on
    the shutdown check, between states and in the monitors."""
    root = smach.StateMachine(outcomes=['preempted'])
    root.userdata.progress = patrol.progress().as_dict()
    with root:
        smach.StateMachine.add('IDLE', _idle(patrol, make_monitor),
                               transitions={'to_waypoint_loop': 'WAYPOINT_LOOP'})
        smach.StateMachine.add('WAYPOINT_LOOP', _waypoint_loop(patrol, make_goal_state,
                                                               make_monitor),
                               transitions={'to_idle': 'IDLE'})
    if autostart:
        root.set_initial_state(['WAYPOINT_LOOP'])
    return root
