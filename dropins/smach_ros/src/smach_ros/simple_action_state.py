"""``SimpleActionState``: one actionlib goal as a SMACH state.

``SimpleActionState(action_name, action_spec, goal=None, goal_key=None, goal_slots=(),
goal_cb=None, goal_cb_args=(), goal_cb_kwargs=None, result_key=None, result_slots=(),
result_cb=None, result_cb_args=(), result_cb_kwargs=None, input_keys=(), output_keys=(),
outcomes=(), exec_timeout=None, preempt_timeout=60.0, server_wait_timeout=60.0)``
(timeouts in seconds or as rospy.Duration), outcomes ``succeeded``, ``aborted``, ``preempted``
(and ``outcomes``).

The goal is built and the result stored as ``message_state`` says: ``goal`` (default: an empty
goal of the action), ``ud[goal_key]``, ``goal_slots``, then ``goal_cb(ud, goal, *goal_cb_args,
**goal_cb_kwargs)``; after the result ``result_cb(ud, status, result, *args, **kwargs)`` (a
return value that is not None is the outcome), ``ud[result_key]``, ``result_slots``.

Outcomes, as smach_ros:
- ``succeeded``: the goal SUCCEEDED;
- ``preempted``: this state was preempted (before the goal was sent, or the goal was cancelled
  because of it and ended PREEMPTED or RECALLED); the preempt is serviced;
- ``aborted``: everything else: ABORTED, REJECTED, LOST, a goal cancelled by someone else, the
  ``exec_timeout`` [ROS time] elapsed (the goal is cancelled), no result within
  ``preempt_timeout`` [ROS time] after a cancel, the server not available within
  ``server_wait_timeout`` (wall time, counted from each execute; smach counts from construction),
  a failing goal or result callback.

Added to smach's: the state waits (wall time, within ``server_wait_timeout``) for a running ROS
clock before sending, so that on simulated time a goal is never stamped 0, and
``get_goal_status_text()`` gives the server's text of the last goal (move_base's reason).
"""
from __future__ import annotations

import copy
import threading
import time

import actionlib
import rospy
import smach
from actionlib.action_client import CommState
from actionlib_msgs.msg import GoalStatus

from smach_ros.message_state import Callback, MessageState
from smach_ros.util import seconds

_NAMES = {v: k for k, v in vars(GoalStatus).items() if k.isupper() and isinstance(v, int)}


def status_name(status) -> str:
    """'SUCCEEDED' for 3, ...; 'UNKNOWN(<n>)' otherwise."""
    return _NAMES.get(status, f'UNKNOWN({status})')


class SimpleActionState(MessageState):
    """Send a goal to an action server and wait for its result."""

    def __init__(self, action_name, action_spec, goal=None, goal_key=None, goal_slots=(),
                 goal_cb=None, goal_cb_args=(), goal_cb_kwargs=None, result_key=None,
                 result_slots=(), result_cb=None, result_cb_args=(), result_cb_kwargs=None,
                 input_keys=(), output_keys=(), outcomes=(), exec_timeout=None,
                 preempt_timeout=60.0, server_wait_timeout=60.0):
        if goal is not None and callable(goal):
            raise smach.InvalidStateError('Goal object given to SimpleActionState that IS a '
                                          'function object')
        spec = action_spec()
        for what, slots, msg in (('Goal', goal_slots, spec.action_goal.goal),
                                 ('Result', result_slots, spec.action_result.result)):
            bad = [s for s in slots if s not in msg.__slots__]
            if bad:
                raise smach.InvalidStateError(f'{what} slots {bad} are not valid slots. '
                                              f'Available slots: {list(msg.__slots__)}')
        default = copy.copy(spec.action_goal.goal) if goal is None else goal
        super().__init__(
            f"action '{action_name}'", default, goal_key, goal_slots,
            Callback(goal_cb, tuple(goal_cb_args), dict(goal_cb_kwargs or {})),
            result_key, result_slots,
            Callback(result_cb, tuple(result_cb_args), dict(result_cb_kwargs or {})),
            input_keys, output_keys, outcomes)
        self._action_name = action_name
        self._exec_timeout = seconds(exec_timeout, 'exec_timeout')
        self._preempt_timeout = seconds(preempt_timeout, 'preempt_timeout')
        self._server_wait_timeout = seconds(server_wait_timeout, 'server_wait_timeout')
        # actionlib's ActionClient, not SimpleActionClient: the goal handle is ours, so the last
        # status updates of a goal that ended do not log errors once the next goal is sent
        self._client = actionlib.ActionClient(action_name, action_spec)
        self._gh = None
        self._cond = threading.Condition()
        self._done = False
        self._goal_status = None
        self._goal_result = None

    # -- smach State API
    def request_preempt(self) -> None:
        rospy.loginfo(f"Preempt requested on action '{self._action_name}'")
        super().request_preempt()
        with self._cond:
            self._cond.notify_all()

    def get_goal_status_text(self) -> str:
        """The server's status text of the last goal ('' before any goal)."""
        gh = self._gh
        return gh.get_goal_status_text() if gh is not None else ''

    def execute(self, ud):
        stop = self._before_sending(self._wait_for_server)
        if stop is not None:
            return stop
        goal = self._build_request(ud)
        if goal is None:
            return 'aborted'
        with self._cond:
            self._done, self._goal_status, self._goal_result = False, None, None
        start = rospy.Time.now()
        gh = self._client.send_goal(goal, transition_cb=self._transition_cb)
        with self._cond:
            self._gh = gh
        self._transition_cb(gh)  # in case it ended before it was ours
        cancelled_by_timeout = self._wait_for_result(start)
        return self._outcome(ud, cancelled_by_timeout)

    # -- steps
    def _wait_for_server(self) -> bool:
        """Wait (wall time, preemptible) for a running ROS clock and the action server."""
        deadline = time.monotonic() + (self._server_wait_timeout or 0.0)
        warned = False
        while not rospy.is_shutdown() and not self.preempt_requested():
            if not rospy.Time.now().is_zero() and \
                    self._client.wait_for_server(rospy.Duration(0.1)):
                if warned:
                    rospy.loginfo(f"Connected to action server '{self._action_name}'.")
                return True
            if time.monotonic() > deadline:
                rospy.logerr(f"Action server '{self._action_name}' is not available after "
                             f'{self._server_wait_timeout:g} s (server_wait_timeout)'
                             + (': the ROS clock is not running' if rospy.Time.now().is_zero()
                                else ''))
                return False
            if not warned:
                rospy.logwarn(f"Still waiting for action server '{self._action_name}' to "
                              'start... is it running?')
                warned = True
            time.sleep(0.05)
        return False

    def _transition_cb(self, gh) -> None:
        if gh.get_comm_state() != CommState.DONE:
            return
        status, result = gh.get_terminal_state(), gh.get_result()
        with self._cond:
            if gh != self._gh or self._done:
                return  # another goal's, or already taken
            self._goal_status, self._goal_result, self._done = status, result, True
            self._cond.notify_all()

    def _wait_for_result(self, start) -> bool:
        """Wait for the result, cancelling on preempt or exec_timeout; True if the timeout
        cancelled the goal. (The goal handle is used outside the lock: actionlib calls back
        holding its own.)"""
        cancel_time, by_timeout = None, False
        while not rospy.is_shutdown():
            with self._cond:
                if self._done:
                    break
                self._cond.wait(0.05)
                if self._done:
                    break
            now = rospy.Time.now()
            if cancel_time is None:
                if self.preempt_requested():
                    rospy.loginfo(f"Preempt on action '{self._action_name}': cancelling the "
                                  'goal')
                    cancel_time = now
                elif self._exec_timeout is not None and \
                        (now - start).to_sec() > self._exec_timeout:
                    rospy.logwarn(f"Action {self._action_name} timed out after "
                                  f'{self._exec_timeout:g} seconds: cancelling the goal')
                    cancel_time, by_timeout = now, True
                if cancel_time is not None:
                    self._gh.cancel()
            elif self._preempt_timeout is not None and \
                    (now - cancel_time).to_sec() > self._preempt_timeout:
                rospy.logerr(f"Action '{self._action_name}': no result "
                             f'{self._preempt_timeout:g} s after cancelling the goal')
                break
        return by_timeout

    def _outcome(self, ud, by_timeout: bool) -> str:
        with self._cond:
            done, status, result = self._done, self._goal_status, self._goal_result
        if not done:
            return 'aborted'
        rospy.logdebug(f"Action {self._action_name} ended {status_name(status)}")
        ok, cb_outcome = self._take_reply(ud, result, status)
        if not ok:
            return 'aborted'
        if status == GoalStatus.SUCCEEDED:
            outcome = 'succeeded'
        elif status in (GoalStatus.PREEMPTED, GoalStatus.RECALLED) and self.preempt_requested():
            self.service_preempt()
            outcome = 'preempted'
        else:
            outcome = 'aborted'
            if by_timeout:
                rospy.logwarn(f"Action {self._action_name}: aborted after exec_timeout")
        return cb_outcome if cb_outcome is not None else outcome
