"""A node's :class:`omni_common.timing.Timings` on a latched topic.

Published: ``~timing`` (std_msgs/String, latched): JSON ``{step: {n, last_ms, mean_ms, max_ms,
recent_ms, cpu_mean_ms}}`` after each measurement (what ``bench/world_scale.py`` reads).
"""
from __future__ import annotations

import json

import rospy
from std_msgs.msg import String

from .timing import Timings


def published_timings(topic: str = "~timing", window: int = 20) -> Timings:
    pub = rospy.Publisher(topic, String, queue_size=1, latch=True)
    return Timings(window, on_record=lambda summary: pub.publish(String(json.dumps(summary))))
