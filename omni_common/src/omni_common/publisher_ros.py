"""Publishers that write to their subscribers' sockets at once, with a send timeout (a ROS adapter).

rospy's ``Publisher(queue_size=N)`` gives every subscriber connection a thread of its own and
hands it each message through a lock, a condition and a ``time.sleep(0)``. For small messages
at high rates (/clock to a dozen nodes, joint states, the IMU, /odom, /tf) that hand-over costs
several times the sending: docs/speed.md (finding 6) has the figures. ``queue_size=None``
(rospy's synchronous mode) sends from the publishing thread, but a subscriber that stops reading
would block it for good once the socket's buffer is full. Here each connection's socket gets a
send timeout: such a subscriber is dropped after ``send_timeout`` (rospy closes a connection
whose write fails, and the subscriber's rospy connects again), as roscpp drops messages for a
subscriber that does not keep up, and the publisher goes on.

Use it where one thread publishes small messages often; keep ``queue_size`` for large ones
(images) and where a publishing thread must never wait at all.
"""
from __future__ import annotations

import warnings

import rospy

SEND_TIMEOUT = 0.5  # [s] wall: a subscriber that has read nothing for this long is dropped


class _SendTimeout(rospy.SubscribeListener):
    """Sets the send timeout on each new connection's socket as it is added."""

    def __init__(self, timeout: float):
        super().__init__()
        self.timeout = timeout
        self.impl = None

    def peer_subscribe(self, topic_name, topic_publish, peer_publish):
        for conn in list(getattr(self.impl, 'connections', ())):
            sock = getattr(conn, 'socket', None)
            if sock is not None and sock.gettimeout() != self.timeout:
                sock.settimeout(self.timeout)


def direct_publisher(topic: str, msg_class, latch: bool = False,
                     send_timeout: float = SEND_TIMEOUT) -> rospy.Publisher:
    """A ``rospy.Publisher`` that sends from the calling thread, each subscriber's socket with
    a send timeout of ``send_timeout`` [s] (see the module doc)."""
    if not send_timeout > 0.0:
        raise ValueError(f'send_timeout must be > 0 s, got {send_timeout!r}')
    listener = _SendTimeout(send_timeout)
    with warnings.catch_warnings():
        # rospy warns that queue_size=None publishes synchronously: that is the point here
        warnings.simplefilter('ignore', SyntaxWarning)
        pub = rospy.Publisher(topic, msg_class, subscriber_listener=listener, latch=latch,
                              queue_size=None)
    listener.impl = pub.impl
    listener.peer_subscribe(pub.resolved_name, None, None)   # connections made already
    return pub


class TransformBroadcaster:
    """Drop-in for ``tf2_ros.TransformBroadcaster`` that sends on a :func:`direct_publisher`
    for /tf (tf2_ros's queues, a thread per listener)."""

    def __init__(self, send_timeout: float = SEND_TIMEOUT):
        from tf2_msgs.msg import TFMessage
        self._msg = TFMessage
        self.pub_tf = direct_publisher('/tf', TFMessage, send_timeout=send_timeout)

    def sendTransform(self, transform):  # noqa: N802 (tf2_ros's name)
        transforms = list(transform) if isinstance(transform, (list, tuple)) else [transform]
        self.pub_tf.publish(self._msg(transforms=transforms))
