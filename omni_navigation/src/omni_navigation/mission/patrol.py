"""The patrol's bookkeeping: which waypoint is next, attempts, retries and skips, and the
``Progress`` it publishes (logged through smach's injected loggers)."""
from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field

import smach

from omni_common.params import Params, param
from omni_common.waypoints import Waypoint

from .goal_status import CANCELLED, status_name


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
