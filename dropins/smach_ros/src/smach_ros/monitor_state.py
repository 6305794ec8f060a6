"""``MonitorState``: watch a topic until a message fails a condition.

``MonitorState(topic, msg_type, cond_cb, max_checks=-1, input_keys=(), output_keys=())``,
outcomes ``valid``, ``invalid``, ``preempted``. While the state runs it subscribes to ``topic``
and calls ``cond_cb(ud, msg)`` on each message: True keeps monitoring, False ends the state with
``invalid``. After ``max_checks`` messages that all passed (max_checks > 0) it ends ``valid``; with
max_checks -1 it monitors until a message fails or it is preempted. An exception in ``cond_cb`` is
logged and ends the state ``invalid``. The subscription exists only while the state runs (a
latched topic delivers its last message to each new subscription).
"""
from __future__ import annotations

import threading

import rospy
import smach


class MonitorState(smach.State):
    """Block while the messages of a topic satisfy ``cond_cb``."""

    def __init__(self, topic, msg_type, cond_cb, max_checks=-1, input_keys=(), output_keys=()):
        super().__init__(outcomes=['valid', 'invalid', 'preempted'], input_keys=input_keys,
                         output_keys=output_keys)
        if not callable(cond_cb):
            raise smach.InvalidStateError(f'MonitorState condition {cond_cb!r} is not callable')
        if smach.has_smach_interface(cond_cb):
            self.register_input_keys(cond_cb.get_registered_input_keys())
            self.register_output_keys(cond_cb.get_registered_output_keys())
        self._topic, self._msg_type, self._cond_cb = topic, msg_type, cond_cb
        self._max_checks = int(max_checks)
        self._lock = threading.Lock()
        self._trigger = threading.Event()
        self._n_checks = 0
        self._verdict: str | None = None  # 'valid' / 'invalid' once decided

    def execute(self, ud):
        if self.preempt_requested():
            self.service_preempt()
            return 'preempted'
        with self._lock:
            self._n_checks, self._verdict = 0, None
            self._trigger.clear()
        sub = rospy.Subscriber(self._topic, self._msg_type, self._cb, callback_args=ud,
                               queue_size=10)
        try:
            while not self._trigger.wait(0.2):
                if rospy.is_shutdown():
                    return 'preempted'
        finally:
            sub.unregister()
        if self.preempt_requested():
            self.service_preempt()
            return 'preempted'
        with self._lock:
            return self._verdict or 'invalid'

    def _cb(self, msg, ud) -> None:
        with self._lock:
            if self._verdict is not None:
                return  # decided: later messages are not checked
            self._n_checks += 1
            try:
                keep = self._cond_cb(ud, msg)
            except Exception as exc:
                rospy.logerr(f'Error thrown while executing condition callback '
                             f'{self._cond_cb}: {exc!r}')
                keep = False
            if not keep:
                self._verdict = 'invalid'
            elif 0 < self._max_checks <= self._n_checks:
                self._verdict = 'valid'
            if self._verdict is not None:
                self._trigger.set()

    def request_preempt(self) -> None:
        super().request_preempt()
        self._trigger.set()
