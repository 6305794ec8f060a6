"""Helpers of smach_ros: ``set_preempt_handler`` and the conversions of timeouts."""
from __future__ import annotations

import rospy


def set_preempt_handler(sc) -> None:
    """Preempt the container ``sc`` when ROS shuts down (Ctrl-C, rosnode kill)."""
    rospy.on_shutdown(sc.request_preempt)


def seconds(value, name: str) -> float | None:
    """A timeout given as rospy.Duration or a number, in seconds (None stays None)."""
    if value is None:
        return None
    secs = value.to_sec() if hasattr(value, 'to_sec') else float(value)
    if secs < 0.0:
        raise ValueError(f'{name} must be >= 0 s, got {secs:g} s')
    return secs
