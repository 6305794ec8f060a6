"""GoalAction: the report's move_base goal client (set_goal_action.py, chapter 5.3.5).

Action client of ``move_base`` (move_base_msgs/MoveBaseAction) with the report's API:

- ``createGoal(x, y, th_deg)`` -> geometry_msgs/PoseStamped in the ``map`` frame
  (x, y [m], heading th_deg [deg] as a quaternion about z), stamped now.
- ``createGoalAction(x, y, th_deg)`` -> move_base_msgs/MoveBaseGoal holding that pose.
- ``moveToGoal(x, y, th_deg, feedbackCallback=None)`` sends the goal and returns at once (it waits
  only for the first /clock on sim time and for the action server, each up to ``server_timeout``
  [s], raising GoalActionError if absent);
  ``feedbackCallback(MoveBaseFeedback)`` gets move_base's feedback (base_position).
- ``getStatus()`` -> actionlib_msgs/GoalStatus code of the last goal (LOST before any goal);
  ``getStatusText()``: the server's text (move_base's reason for ABORTED).
- ``cancel()`` cancels the last goal.
- ``waitForResult(timeout)`` (added): wait [s] for the goal to finish; the final status code, or
  None on timeout (the goal is left running).

Needs rospy initialised (``rospy.init_node``) by the caller.
"""
from __future__ import annotations

import math
import time

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped, Quaternion
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

from omni_common.se2 import quaternion_from_yaw


class GoalActionError(RuntimeError):
    """The goal could not be sent (no /clock on sim time, or no action server)."""


class GoalAction:
    """Client of the move_base action; one goal at a time (a new goal replaces the last)."""

    def __init__(self, action_name: str = 'move_base', frame_id: str = 'map',
                 server_timeout: float = 10.0, client=None):
        self.action_name = action_name
        self.frame_id = frame_id
        self.server_timeout = float(server_timeout)  # [s]
        self.client = client if client is not None else \
            actionlib.SimpleActionClient(action_name, MoveBaseAction)
        self._goal_sent = False

    def waitForServer(self, timeout: float) -> bool:
        """True when the action server is connected within ``timeout`` [s] (0: no wait)."""
        return bool(self.client.wait_for_server(rospy.Duration(max(float(timeout), 1e-3))))

    def _wait_for_clock(self) -> None:
        """On simulated time, wait (wall time, up to server_timeout) for the first /clock: a goal
        stamped 0 is older than any earlier goal and a simple action server drops it."""
        deadline = time.monotonic() + self.server_timeout
        while rospy.Time.now().is_zero():
            if time.monotonic() > deadline or rospy.is_shutdown():
                raise GoalActionError(f'no /clock after {self.server_timeout:g} s (use_sim_time '
                                      'is true: is the simulator running?)')
            time.sleep(0.01)

    def createGoal(self, x: float, y: float, th_deg: float) -> PoseStamped:
        pose = PoseStamped()
        pose.header.frame_id = self.frame_id
        pose.header.stamp = rospy.Time.now()
        pose.pose.position.x = float(x)
        pose.pose.position.y = float(y)
        pose.pose.orientation = Quaternion(*quaternion_from_yaw(math.radians(float(th_deg))))
        return pose

    def createGoalAction(self, x: float, y: float, th_deg: float) -> MoveBaseGoal:
        return MoveBaseGoal(target_pose=self.createGoal(x, y, th_deg))

    def moveToGoal(self, x: float, y: float, th_deg: float, feedbackCallback=None) -> None:
        if not all(math.isfinite(float(v)) for v in (x, y, th_deg)):
            raise ValueError(f'goal must be finite numbers, got ({x}, {y}, {th_deg})')
        self._wait_for_clock()
        if not self.waitForServer(self.server_timeout):
            raise GoalActionError(f"action server '{self.action_name}' not available after "
                                  f'{self.server_timeout:g} s')
        self.client.send_goal(self.createGoalAction(x, y, th_deg), feedback_cb=feedbackCallback)
        self._goal_sent = True

    def getStatus(self) -> int:
        if not self._goal_sent:
            return GoalStatus.LOST
        return int(self.client.get_state())

    def getStatusText(self) -> str:
        return self.client.get_goal_status_text() if self._goal_sent else ''

    def cancel(self) -> None:
        if self._goal_sent:
            self.client.cancel_goal()

    def waitForResult(self, timeout: float) -> int | None:
        """Final status code of the last goal, or None when it is not done within ``timeout``
        [s] (0 or less: wait for ever)."""
        if not self._goal_sent:
            return None
        duration = rospy.Duration(float(timeout)) if timeout > 0 else rospy.Duration(0)
        if not self.client.wait_for_result(duration):
            return None
        return self.getStatus()
