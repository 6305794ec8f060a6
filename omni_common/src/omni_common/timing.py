"""Cheap timing of a node's named steps: count, mean, max and the recent mean (no rospy).

``Timings.measure(name)`` (a context manager) records the wall time (``time.perf_counter``) and
the calling thread's CPU time (``time.thread_time``) of a block; ``record(name, wall_s, cpu_s)``
adds a measurement made by hand with :func:`clock` and :func:`elapsed` (a step kept only when it
did something, or spread over two callbacks). ``summary()`` gives, per
name, ``n``, ``last_ms``, ``mean_ms``, ``max_ms``, ``recent_ms`` (the mean of the last ``window``)
and ``cpu_mean_ms``; ``on_record(summary)`` is called after each measurement (outside the lock),
e.g. to publish it. Thread-safe: timers, subscribers and a planner thread may share one.
"""
from __future__ import annotations

import contextlib
import threading
import time
from collections import deque


def clock() -> tuple[float, float]:
    """(wall, this thread's CPU) now [s]."""
    return time.perf_counter(), time.thread_time()


def elapsed(start: tuple[float, float]) -> tuple[float, float]:
    """(wall, CPU) [s] since ``start`` (from :func:`clock`, in the same thread)."""
    wall, cpu = clock()
    return wall - start[0], cpu - start[1]


class _Stat:
    def __init__(self, window: int):
        self.n = 0
        self.total = self.cpu_total = self.max = self.last = 0.0  # [s]
        self.recent = deque(maxlen=window)

    def add(self, wall: float, cpu: float) -> None:
        self.n += 1
        self.total += wall
        self.cpu_total += cpu
        self.max = max(self.max, wall)
        self.last = wall
        self.recent.append(wall)

    def figures(self) -> dict:
        ms = 1e3
        return {"n": self.n, "last_ms": self.last * ms, "mean_ms": self.total / self.n * ms,
                "max_ms": self.max * ms, "recent_ms": sum(self.recent) / len(self.recent) * ms,
                "cpu_mean_ms": self.cpu_total / self.n * ms}


class Timings:
    def __init__(self, window: int = 20, on_record=None):
        self.window = window
        self.on_record = on_record
        self.lock = threading.Lock()
        self.stats: dict[str, _Stat] = {}

    @contextlib.contextmanager
    def measure(self, name: str):
        start = clock()
        try:
            yield
        finally:
            self.record(name, *elapsed(start))

    def record(self, name: str, wall_s: float, cpu_s: float) -> None:
        with self.lock:
            self.stats.setdefault(name, _Stat(self.window)).add(wall_s, cpu_s)
        if self.on_record is not None:
            self.on_record(self.summary())

    def summary(self) -> dict:
        with self.lock:
            return {name: s.figures() for name, s in sorted(self.stats.items())}
