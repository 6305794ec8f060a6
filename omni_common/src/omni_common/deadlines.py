"""Threads waiting for a clock to reach their deadlines, each woken when its own has passed.

rospy's sleep on simulated time waits on one condition that every /clock message notifies, so
each sleeping thread of a node (every ``rospy.Timer``, every ``Rate.sleep``) wakes on every tick
to compare the time with its deadline and sleep again: docs/speed.md (finding 9) has what that
costs. :class:`Deadlines` keeps the waiters in a heap by deadline; :meth:`Deadlines.advance`
wakes only those whose deadline the new time has reached, and every one of them when the time
went back (a simulator reset), so that the waiter can see it.

Pure Python, no ROS: :mod:`omni_common.sim_sleep_ros` puts it under rospy's sleep.
"""
from __future__ import annotations

import heapq
import itertools
import threading


class Deadlines:
    """Waiters by deadline on one clock [integer ns]; thread-safe."""

    def __init__(self):
        self._lock = threading.Lock()
        self._heap: list = []  # (deadline_ns, sequence, threading.Event)
        self._sequence = itertools.count()
        self._now: int | None = None  # the last time advance() was given

    def add(self, deadline_ns: int) -> threading.Event | None:
        """An event that is set once the clock has reached ``deadline_ns`` (or went back), or
        None when it already has."""
        with self._lock:
            if self._now is not None and self._now >= deadline_ns:
                return None
            event = threading.Event()
            heapq.heappush(self._heap, (deadline_ns, next(self._sequence), event))
            return event

    def advance(self, now_ns: int) -> int:
        """The clock is now ``now_ns``: wake the waiters it has reached, or all of them when
        it is earlier than the time given before. Returns how many were woken."""
        with self._lock:
            back = self._now is not None and now_ns < self._now
            self._now = now_ns
            if back:
                due, self._heap = self._heap, []
            else:
                due = []
                while self._heap and self._heap[0][0] <= now_ns:
                    due.append(heapq.heappop(self._heap))
        for _deadline, _sequence, event in due:
            event.set()
        return len(due)

    def wake_all(self) -> int:
        """Wake every waiter (shut-down); returns how many."""
        with self._lock:
            due, self._heap = self._heap, []
        for _deadline, _sequence, event in due:
            event.set()
        return len(due)

    def __len__(self) -> int:
        with self._lock:
            return len(self._heap)
