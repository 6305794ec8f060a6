"""The waypoint mission of the report (chapter 5.3.5), without ROS: IDLE <-> WAYPOINT_LOOP.

The report's ``navigation_sm.py`` drove the robot through eight waypoints with SMACH: IDLE waits
for "waypoint" on /state_control, WAYPOINT_LOOP sends the waypoints one after the other to
move_base and goes back to IDLE (goal cancelled, index kept) on "idle". This module keeps that
behaviour and adds what the report listed as future work: an ABORTED / REJECTED / LOST goal is
retried up to ``max_retries`` times and then skipped with its reason logged, and ``loop=False``
stops in IDLE after the last waypoint instead of patrolling for ever.

Pieces (the ROS node ``navigation_sm_node`` wires them to topics and to ``GoalAction``):

- ``Waypoint`` and ``load_waypoints(path)``: the YAML waypoint files (x [m], y [m], yaw_deg [deg],
  map frame) of ``worlds/``.
- ``parse_command`` and ``ModeSwitch``: the /state_control words and the mode they request.
- ``WaypointLoop``: the loop logic over a goal client with the report's GoalAction API
  (``moveToGoal``, ``getStatus``, ``getStatusText``, ``cancel``); pure and unit-tested.
- ``IdleState``, ``WaypointLoopState`` and ``build_navigation_sm``: the two states and the
  machine of the report, on ``omni_navigation.state_machine``.
"""
from __future__ import annotations

import enum
import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import yaml

from omni_common.params import Params, param
from omni_navigation.state_machine import Loggers, State, StateMachine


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


class GoalActionError(RuntimeError):
    """The goal could not be sent (e.g. the move_base action server is not available)."""


class GoalClient(Protocol):
    """What WaypointLoop needs of a goal client: the report's GoalAction API."""

    def moveToGoal(self, x: float, y: float, th_deg: float, feedbackCallback=None) -> None: ...

    def getStatus(self) -> int: ...

    def getStatusText(self) -> str: ...

    def cancel(self) -> None: ...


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


class ModeSwitch:
    """The requested mode, written by the /state_control callback, read by the states."""

    def __init__(self, initial: Mode = Mode.IDLE):
        self._lock = threading.Lock()
        self._mode = initial

    def get(self) -> Mode:
        with self._lock:
            return self._mode

    def request(self, mode: Mode) -> bool:
        """Set the mode; True if it changed."""
        with self._lock:
            changed = mode != self._mode
            self._mode = mode
            return changed


# ---- the waypoint loop --------------------------------------------------------------------

@dataclass(frozen=True)
class LoopParams(Params):
    """Waypoint loop settings: loop for ever or stop after the last waypoint; retries."""

    loop: bool = True
    # [attempts] extra attempts after a failed one, then skip
    max_retries: int = param(2, ge=0, le=100)


@dataclass
class Progress:
    """The loop's state, as published on ~current_waypoint (``as_dict``).

    index: waypoint now (or next) targeted, 0-based; attempt: goals sent for it since it became
    current (1 = first try); reached / skipped: totals since start; lap: completed passes;
    reached_by_index / skipped_by_index: per-waypoint totals; event: the last thing that
    happened (start, sent, reached, retry, skipped, paused, finished, preempted_externally,
    server_unavailable); reason: why for retry / skipped / server_unavailable.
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


class WaypointLoop:
    """Sends waypoints one by one through a goal client and reacts to the goal status.

    ``start()`` sends the current waypoint; ``step()`` polls the status and returns None while
    the loop goes on, or why it stopped: 'finished' (loop=False, last waypoint done),
    'server_unavailable' (moveToGoal raised GoalActionError) or 'preempted_externally' (the goal
    was cancelled by someone else, e.g. a goal from rviz). ``pause()`` cancels the goal and keeps
    the index, so ``start()`` resumes at the same waypoint (with fresh retries).
    """

    def __init__(self, waypoints: list[Waypoint], goals: GoalClient,
                 params: LoopParams | None = None, loggers: Loggers | None = None,
                 on_progress: Callable[[Progress], None] | None = None):
        if not waypoints:
            raise ValueError('WaypointLoop needs at least one waypoint')
        params = params or LoopParams()
        params.validate()
        self._wps = list(waypoints)
        self._goals = goals
        self._params = params
        self._log = loggers or Loggers()
        self._on_progress = on_progress
        n = len(self._wps)
        self._p = Progress(total=n, reached_by_index=[0] * n, skipped_by_index=[0] * n)

    @property
    def waypoints(self) -> list[Waypoint]:
        return list(self._wps)

    def progress(self) -> Progress:
        p = self._p
        return Progress(**{**p.__dict__, 'reached_by_index': list(p.reached_by_index),
                           'skipped_by_index': list(p.skipped_by_index)})

    def current(self) -> Waypoint:
        return self._wps[self._p.index]

    def start(self) -> str | None:
        """Send the current waypoint (first start, or resume after pause)."""
        self._p.attempt = 0
        return self._send()

    def step(self) -> str | None:
        if not self._p.goal_active:
            return self._send()
        status = self._goals.getStatus()
        if status in IN_PROGRESS:
            return None
        if status == GoalStatusCode.SUCCEEDED:
            return self._reached()
        if status in CANCELLED:
            return self._cancelled_by_other(status)
        return self._failed(status)

    def pause(self) -> None:
        """Cancel the goal in flight, keep the index."""
        if self._p.goal_active:
            self._goals.cancel()
            self._p.goal_active = False
        self._p.attempt = 0
        self._log.info(f'paused at {self.current().describe(self._p.index)}: goal cancelled')
        self._emit('paused')

    # -- steps --
    def _send(self) -> str | None:
        wp = self.current()
        try:
            self._goals.moveToGoal(wp.x, wp.y, wp.yaw_deg)
        except GoalActionError as exc:
            self._p.goal_active = False
            self._log.error(f'cannot send {wp.describe(self._p.index)}: {exc}')
            self._emit('server_unavailable', str(exc))
            return 'server_unavailable'
        self._p.attempt += 1
        self._p.goal_active = True
        self._log.info(f'goal sent: {wp.describe(self._p.index)}, attempt {self._p.attempt} '
                       f'of {self._params.max_retries + 1}')
        self._emit('sent')
        return None

    def _reached(self) -> str | None:
        p = self._p
        p.goal_active = False
        p.reached += 1
        p.reached_by_index[p.index] += 1
        self._log.info(f'{self.current().describe(p.index)} reached (reached {p.reached}, '
                       f'skipped {p.skipped})')
        self._emit('reached')
        return self._advance()

    def _failed(self, status: int) -> str | None:
        p = self._p
        p.goal_active = False
        text = self._goals.getStatusText() or 'no reason given'
        reason = f'{status_name(status)}: {text}'
        wp = self.current().describe(p.index)
        if p.attempt <= self._params.max_retries:
            self._log.warn(f'{wp} failed ({reason}); retry {p.attempt} of '
                           f'{self._params.max_retries}')
            self._emit('retry', reason)
            return self._send()
        p.skipped += 1
        p.skipped_by_index[p.index] += 1
        self._log.warn(f'{wp} skipped after {p.attempt} attempts: {reason}')
        self._emit('skipped', reason)
        return self._advance()

    def _cancelled_by_other(self, status: int) -> str:
        self._p.goal_active = False
        reason = f'{status_name(status)}: {self._goals.getStatusText() or "cancelled"}'
        self._log.warn(f'goal of {self.current().describe(self._p.index)} was cancelled by '
                       f'another client ({reason}); going idle, index kept')
        self._p.attempt = 0
        self._emit('preempted_externally', reason)
        return 'preempted_externally'

    def _advance(self) -> str | None:
        p = self._p
        p.index += 1
        p.attempt = 0
        if p.index == len(self._wps):
            p.index = 0
            p.lap += 1
            if not self._params.loop:
                self._log.info(f'last waypoint done (reached {p.reached}, skipped '
                               f'{p.skipped}); loop is false: stopping')
                self._emit('finished')
                return 'finished'
        return self._send()

    def _emit(self, event: str, reason: str = '') -> None:
        self._p.event = event
        self._p.reason = reason
        if self._on_progress is not None:
            self._on_progress(self.progress())


# ---- the two states of the report -----------------------------------------------------------

@dataclass(frozen=True)
class Timing:
    """Polling periods of the states [s], and the injected sleep (sim time in the node)."""

    sleep: Callable[[float], None]
    idle_period: float = 0.1  # [s] IDLE polls the requested mode (the report: 1 s)
    loop_period: float = 0.1  # [s] WAYPOINT_LOOP polls the goal status (the report: 10 Hz)


class IdleState(State):
    """IDLE: wait until 'waypoint' is requested (or the machine is preempted)."""

    def __init__(self, mode: ModeSwitch, timing: Timing, loggers: Loggers | None = None):
        super().__init__(outcomes=('to_waypoint_loop', 'preempted'), input_keys=('progress',))
        self._mode, self._timing, self._log = mode, timing, loggers or Loggers()

    def execute(self, userdata) -> str:
        self._log.info(f"IDLE: waiting for 'waypoint' on /state_control (next waypoint "
                       f"{userdata.progress['index']})")
        while True:
            if self.preempt_requested():
                self.service_preempt()
                return 'preempted'
            if self._mode.get() == Mode.WAYPOINT:
                return 'to_waypoint_loop'
            self._timing.sleep(self._timing.idle_period)


class WaypointLoopState(State):
    """WAYPOINT_LOOP: run the WaypointLoop until 'idle', the end (loop false) or a preempt."""

    _STOPS = frozenset({'finished', 'server_unavailable', 'preempted_externally'})

    def __init__(self, loop: WaypointLoop, mode: ModeSwitch, timing: Timing):
        super().__init__(outcomes=('to_idle', 'preempted'), output_keys=('progress',))
        self._loop, self._mode, self._timing = loop, mode, timing

    def execute(self, userdata) -> str:
        result = self._loop.start()
        while True:
            userdata.progress = self._loop.progress().as_dict()
            if result in self._STOPS:
                self._mode.request(Mode.IDLE)
                return 'to_idle'
            if self.preempt_requested():
                self._loop.pause()
                self.service_preempt()
                userdata.progress = self._loop.progress().as_dict()
                return 'preempted'
            if self._mode.get() == Mode.IDLE:
                self._loop.pause()
                userdata.progress = self._loop.progress().as_dict()
                return 'to_idle'
            self._timing.sleep(self._timing.loop_period)
            result = self._loop.step()


def build_navigation_sm(loop: WaypointLoop, mode: ModeSwitch, timing: Timing,
                        loggers: Loggers | None = None,
                        shutdown_check: Callable[[], bool] | None = None) -> StateMachine:
    """SM_ROOT with IDLE (initial) and WAYPOINT_LOOP; ends 'preempted' only on preempt."""
    kwargs = {'shutdown_check': shutdown_check} if shutdown_check is not None else {}
    sm = StateMachine(outcomes=('preempted',), name='SM_ROOT', loggers=loggers, **kwargs)
    sm.userdata.progress = loop.progress().as_dict()
    with sm:
        sm.add('IDLE', IdleState(mode, timing, loggers),
               transitions={'to_waypoint_loop': 'WAYPOINT_LOOP', 'preempted': 'preempted'})
        sm.add('WAYPOINT_LOOP', WaypointLoopState(loop, mode, timing),
               transitions={'to_idle': 'IDLE', 'preempted': 'preempted'})
    return sm
