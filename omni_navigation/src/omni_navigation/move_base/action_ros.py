"""move_base's action server: actionlib's SimpleActionServer, with each new goal taken in
SETTLE seconds after it arrives.

Why: rospy's SimpleActionClient publishes a goal and only then keeps its handle. A status or
result of that goal that reaches the client in between (a server that accepts within a
millisecond, or refuses at once) is logged as "Got a transition callback on a goal handle that
we're not tracking" and lost; a goal refused at once then never ends for that client. Holding
each incoming goal for SETTLE seconds (wall time) before the server sees it closes that window;
goals keep their order (one worker takes them in turn), and a cancel sent meanwhile is applied
as actionlib applies a cancel that precedes its goal.
"""
from __future__ import annotations

import queue
import threading
import time

import actionlib

SETTLE = 0.05  # [s] wall time between a goal's arrival and the server taking it


class SettledActionServer(actionlib.SimpleActionServer):
    def __init__(self, name, action_spec, execute_cb):
        super().__init__(name, action_spec, execute_cb=execute_cb, auto_start=False)
        self._incoming: queue.Queue = queue.Queue()
        receive = self.action_server.internal_goal_callback
        self.action_server.internal_goal_callback = self._hold
        threading.Thread(target=self._release, args=(receive,), daemon=True,
                         name="move_base_goal_settle").start()

    def _hold(self, goal):
        self._incoming.put((time.monotonic() + SETTLE, goal))

    def _release(self, receive):
        while True:
            due, goal = self._incoming.get()
            time.sleep(max(0.0, due - time.monotonic()))
            receive(goal)
