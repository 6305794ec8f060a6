"""move_base's action server: actionlib's SimpleActionServer, with each new goal taken in
SETTLE seconds after it arrives.

Why: rospy's SimpleActionClient publishes a goal and only then keeps its handle. A status or
result of that goal that reaches the client in between (a server that accepts within a
millisecond, or refuses at once) is logged as "Got a transition callback on a goal handle that
we're not tracking" and lost; a goal refused at once then never ends for that client. Holding
each incoming goal for SETTLE seconds (wall time) before the server sees it closes that window;
goals keep their order (one worker takes them in turn), and a cancel sent meanwhile is applied
as actionlib applies a cancel that precedes its goal.

Its status, result and feedback publishers send from the calling thread
(:func:`omni_common.publisher_ros.direct_publisher`) instead of actionlib's queued ones: the
feedback goes out once a control cycle, and a queued publisher hands it to each subscriber's
thread with a ``time.sleep(0)`` that gives up the GIL; the control loop then waited for it
behind the costmaps' and the planner's threads (docs/speed.md, finding 8).
"""
from __future__ import annotations

import queue
import threading
import time

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatusArray

from omni_common.publisher_ros import direct_publisher

SETTLE = 0.05  # [s] wall time between a goal's arrival and the server taking it


def _keep_direct(_queue_size) -> None:
    """A direct publisher's implementation keeps sending from the calling thread."""


class SettledActionServer(actionlib.SimpleActionServer):
    def __init__(self, name, action_spec, execute_cb):
        super().__init__(name, action_spec, execute_cb=execute_cb, auto_start=False)
        self._incoming: queue.Queue = queue.Queue()
        receive = self.action_server.internal_goal_callback
        self.action_server.internal_goal_callback = self._hold
        threading.Thread(target=self._release, args=(receive,), daemon=True,
                         name="move_base_goal_settle").start()
        self._direct = self._direct_publishers()

    def _direct_publishers(self):
        """The server's status, result and feedback topics as direct publishers, made before
        actionlib makes its own (at ``start``): rospy gives both Publishers of a topic one
        implementation, whose queue size actionlib's then would set to 50; here it stays
        none, so the publishers actionlib makes send from the calling thread."""
        server = self.action_server
        ns = rospy.remap_name(server.ns)
        pubs = [direct_publisher(ns + "/status", GoalStatusArray, latch=True),
                direct_publisher(ns + "/result", server.ActionResult),
                direct_publisher(ns + "/feedback", server.ActionFeedback)]
        for pub in pubs:
            pub.impl.set_queue_size = _keep_direct
        return pubs

    def _hold(self, goal):
        self._incoming.put((time.monotonic() + SETTLE, goal))

    def _release(self, receive):
        while True:
            due, goal = self._incoming.get()
            time.sleep(max(0.0, due - time.monotonic()))
            receive(goal)
