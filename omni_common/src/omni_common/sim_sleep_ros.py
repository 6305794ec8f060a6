"""rospy's sleep on simulated time, each sleeping thread woken at its own deadline (a ROS adapter).

:func:`install` replaces ``rospy.sleep`` and the sleep under ``rospy.Rate`` and ``rospy.Timer``
with :func:`sleep`, and hooks the /clock callback so that each new time wakes only the threads
whose deadline it has reached (:class:`omni_common.deadlines.Deadlines`); rospy wakes every
sleeping thread of the node on every /clock message. Everything else is rospy's: on wall time,
and until the first /clock message, rospy's own sleep runs; a sleep returns once the time has
reached its end, raises ``ROSTimeMovedBackwardsException`` when the time went back before its
start and ``ROSInterruptException`` at shut-down, and re-checks at least every 0.5 s of wall
time, as rospy's does. Measured in ``bench/sim_sleep.py`` (docs/speed.md, finding 9).
"""
from __future__ import annotations

import genpy
import rospy
import rospy.impl.simtime
import rospy.rostime
import rospy.timer

from omni_common.deadlines import Deadlines

RECHECK = 0.5  # [s] wall: a sleeper looks at the time and the shut-down at least this often

_deadlines = Deadlines()
_original: dict = {}


def sleep(duration) -> None:
    """``rospy.sleep(duration)`` (seconds or ``rospy.Duration``), woken at its deadline."""
    if rospy.rostime.is_wallclock():
        return _original['sleep'](duration)
    initial = rospy.rostime.get_rostime()
    if initial == genpy.Time(0):  # no /clock yet: rospy's own wait for the first one
        return _original['sleep'](duration)
    if not isinstance(duration, genpy.Duration):
        duration = genpy.Duration.from_sec(duration)
    end = initial + duration
    event = None
    while True:
        now = rospy.rostime.get_rostime()
        if now >= end or now < initial or rospy.core.is_shutdown():
            break
        if event is None or event.is_set():  # first pass, or woken by a jump that kept us
            event = _deadlines.add(end.to_nsec())
            if event is None:  # the end was reached since ``now`` was read
                if rospy.rostime.get_rostime() < end:  # the time was set some other way
                    cond = rospy.rostime.get_rostime_cond()
                    with cond:
                        cond.wait(RECHECK)
                continue
        event.wait(RECHECK)
    now = rospy.rostime.get_rostime()
    if now < initial:
        raise rospy.exceptions.ROSTimeMovedBackwardsException((initial - now).to_sec())
    if rospy.core.is_shutdown():
        raise rospy.exceptions.ROSInterruptException('ROS shutdown request')
    return None


def _set_rostime(t) -> None:
    _original['set_rostime'](t)  # raises for anything but a time
    _deadlines.advance(t.to_nsec())


def install() -> None:
    """Put :func:`sleep` under ``rospy.sleep``, ``rospy.Rate`` and ``rospy.Timer`` (once, after
    ``rospy.init_node``); threads already sleeping finish rospy's sleep."""
    if _original:
        return
    _original['sleep'] = rospy.timer.sleep
    _original['set_rostime'] = rospy.impl.simtime._set_rostime
    rospy.impl.simtime._set_rostime = _set_rostime  # what the /clock callback calls
    rospy.timer.sleep = sleep                        # what Rate.sleep and Timer.run call
    rospy.sleep = sleep
    # rospy's own shut-down hooks run once is_shutdown() is true (on_shutdown's run before)
    rospy.core.add_shutdown_hook(lambda _reason: _deadlines.wake_all())


def uninstall() -> None:
    """rospy's own sleep again (benches compare the two in one process)."""
    if not _original:
        return
    rospy.impl.simtime._set_rostime = _original['set_rostime']
    rospy.timer.sleep = _original['sleep']
    rospy.sleep = _original['sleep']
    _original.clear()
    _deadlines.wake_all()
