"""``ConditionState``: poll a condition.

``ConditionState(cond_cb, input_keys=(), poll_rate=0.05, timeout=None, max_checks=1)`` (times
in seconds or as rospy.Duration), outcomes ``true``, ``false``, ``preempted``. ``cond_cb(ud)`` is
called up to ``max_checks`` times (-1: without limit), ``poll_rate`` [s, ROS time] apart: the
first True ends the state ``true``; ``max_checks`` False answers, or ``timeout`` [s, ROS time]
elapsed, end it ``false``. An exception in ``cond_cb`` raises InvalidUserCodeError.
"""
from __future__ import annotations

import traceback

import rospy
import smach

from smach_ros.util import seconds


class ConditionState(smach.State):
    """Check ``cond_cb`` until it holds, a number of times."""

    def __init__(self, cond_cb, input_keys=(), poll_rate=0.05, timeout=None, max_checks=1):
        super().__init__(outcomes=['true', 'false', 'preempted'], input_keys=input_keys)
        if not callable(cond_cb):
            raise smach.InvalidStateError(f'ConditionState condition {cond_cb!r} is not '
                                          'callable')
        if smach.has_smach_interface(cond_cb):
            self.register_input_keys(cond_cb.get_registered_input_keys())
            self.register_output_keys(cond_cb.get_registered_output_keys())
        self._cond_cb = cond_cb
        self._poll = seconds(poll_rate, 'poll_rate')
        self._timeout = seconds(timeout, 'timeout')
        self._max_checks = int(max_checks)

    def execute(self, ud):
        start = rospy.get_time()
        checks = 0
        while self._max_checks == -1 or checks < self._max_checks:
            if self.preempt_requested():
                self.service_preempt()
                return 'preempted'
            if self._timeout is not None and rospy.get_time() - start > self._timeout:
                break
            try:
                if self._cond_cb(ud):
                    return 'true'
            except Exception as exc:
                raise smach.InvalidUserCodeError(
                    f'Error thrown while executing condition callback {self._cond_cb}: '
                    + traceback.format_exc()) from exc
            checks += 1
            if self._max_checks == -1 or checks < self._max_checks:
                try:
                    rospy.sleep(self._poll)
                except rospy.ROSTimeMovedBackwardsException:  # a simulator reset
                    start = rospy.get_time()
                except rospy.ROSInterruptException:
                    return 'preempted'
        return 'false'
