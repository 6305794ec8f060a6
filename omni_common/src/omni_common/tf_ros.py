"""tf2_ros's Buffer and TransformListener, safe when sim time jumps back (a ROS adapter).

A lookup with a timeout polls with ``rospy.sleep``, which raises ROSTimeMovedBackwardsException
when the clock jumps back while it waits: in a subscriber callback rospy logs that as a "bad
callback" with its traceback and drops the message. :class:`Buffer` ends the wait there instead
and answers from what the buffer holds (tf2 has just cleared it: the usual "no transform" error).

tf2_ros clears its buffer when its clock goes back, but a transform stamped before the jump that
arrives after the clear (rospy delivers each publisher's messages on a thread of its own, so one
can come late) is then the newest in its frame, and tf2 refuses every new transform older than
it by more than the cache time: lookups fail for that long (13 s after a simulator reset from
22 s, measured in faults.test). This listener drops transforms stamped more than
:data:`FUTURE_LIMIT` after the receiving node's clock: from before a jump back they are, and
nothing legitimate is (amcl post-dates map -> odom by transform_tolerance, 0.1 to 0.5 s).
"""
from __future__ import annotations

import rospy
import tf2_ros

FUTURE_LIMIT = 5.0   # [s] a transform stamped further ahead of this node's clock is stale
_NO_WAIT = rospy.Duration(0.0)


class Buffer(tf2_ros.Buffer):
    """Drop-in for ``tf2_ros.Buffer`` whose waits end, not raise, when time goes back."""

    def can_transform(self, target_frame, source_frame, time, timeout=_NO_WAIT,
                      return_debug_tuple=False):
        try:
            return super().can_transform(target_frame, source_frame, time, timeout,
                                         return_debug_tuple)
        except rospy.ROSTimeMovedBackwardsException:
            core = self.can_transform_core(target_frame, source_frame, time)
            return core if return_debug_tuple else core[0]

    def can_transform_full(self, target_frame, target_time, source_frame, source_time,
                           fixed_frame, timeout=_NO_WAIT, return_debug_tuple=False):
        try:
            return super().can_transform_full(target_frame, target_time, source_frame,
                                              source_time, fixed_frame, timeout,
                                              return_debug_tuple)
        except rospy.ROSTimeMovedBackwardsException:
            core = self.can_transform_full_core(target_frame, target_time, source_frame,
                                                source_time, fixed_frame)
            return core if return_debug_tuple else core[0]


class TransformListener(tf2_ros.TransformListener):
    """Drop-in for ``tf2_ros.TransformListener(buffer)`` (see the module doc)."""

    def callback(self, data):
        self.check_for_reset()
        now = rospy.Time.now()
        limit = None if now.is_zero() else now + rospy.Duration(FUTURE_LIMIT)
        who = data._connection_header.get('callerid', 'default_authority')
        for transform in data.transforms:
            if limit is not None and transform.header.stamp > limit:
                continue
            self.buffer.set_transform(transform, who)


def tf_buffer(cache_time: float = 10.0, debug: bool = True) -> Buffer:
    """A :class:`Buffer` keeping ``cache_time`` [s] of transforms (tf2's default is 10 s)."""
    return Buffer(rospy.Duration(cache_time), debug=debug)


def tf_listener(cache_time: float = 10.0) -> tuple[Buffer, TransformListener]:
    """A :class:`Buffer` of ``cache_time`` [s] and the :class:`TransformListener` filling it from
    /tf and /tf_static; keep both (the listener's subscriptions live as long as it does)."""
    buffer = tf_buffer(cache_time)
    return buffer, TransformListener(buffer)
