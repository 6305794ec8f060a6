"""actionlib_msgs/GoalStatus values and their groups, kept here so that the mission needs no ROS."""
from __future__ import annotations

import enum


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
