"""tf2_ros's TransformListener, safe when sim time jumps back (a ROS adapter: uses rospy, tf2).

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
