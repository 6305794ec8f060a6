"""actionlib servers that keep publishing their status across a jump back of sim time.

actionlib's ActionServer publishes ``status`` from a ``rospy.Timer`` made without ``reset``:
when the clock goes back (a simulator reset) that timer's thread dies with
ROSTimeMovedBackwardsException and a traceback on stderr, and the status stops, so clients see
goals only at their transitions. :func:`keep_status_across_time_jumps` replaces that timer with
one that restarts on a jump back.
"""
from __future__ import annotations

import rospy


def keep_status_across_time_jumps(server) -> None:
    """Give a started (Simple)ActionServer a status timer that survives a jump back of time."""
    inner = getattr(server, 'action_server', server)
    timer = getattr(inner, 'status_timer', None)
    if timer is None:           # status_frequency 0: actionlib publishes no periodic status
        return
    timer.shutdown()
    period = rospy.Duration(1.0 / inner.status_frequency)
    inner.status_timer = rospy.Timer(period, inner.publish_status_async, reset=True)
