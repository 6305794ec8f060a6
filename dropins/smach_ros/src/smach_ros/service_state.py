"""``ServiceState``: one service call as a SMACH state.

``ServiceState(service_name, service_spec, request=None, request_cb=None, request_cb_args=(),
request_cb_kwargs=None, request_key=None, request_slots=(), response_cb=None,
response_cb_args=(), response_cb_kwargs=None, response_key=None, response_slots=(),
input_keys=(), output_keys=(), outcomes=())``, outcomes ``succeeded``, ``aborted``,
``preempted`` (and ``outcomes``). The state waits (preemptible) for the service, builds the
request and stores the response as ``message_state`` says (``request``, ``ud[request_key]``,
``request_slots``, ``request_cb(ud, request)``; ``response_cb(ud, response)``, which may choose the
outcome, ``response_key``, ``response_slots``) and calls the service; a failing call ends it
``aborted``.
"""
from __future__ import annotations

import rospy

from smach_ros.message_state import Callback, MessageState


class ServiceState(MessageState):
    """Call a ROS service."""

    def __init__(self, service_name, service_spec, request=None, request_cb=None,
                 request_cb_args=(), request_cb_kwargs=None, request_key=None, request_slots=(),
                 response_cb=None, response_cb_args=(), response_cb_kwargs=None,
                 response_key=None, response_slots=(), input_keys=(), output_keys=(),
                 outcomes=()):
        super().__init__(
            f"service '{service_name}'",
            service_spec._request_class() if request is None else request, request_key,
            request_slots,
            Callback(request_cb, tuple(request_cb_args), dict(request_cb_kwargs or {})),
            response_key, response_slots,
            Callback(response_cb, tuple(response_cb_args), dict(response_cb_kwargs or {})),
            input_keys, output_keys, outcomes)
        self._service_name, self._service_spec = service_name, service_spec
        self._proxy = None

    def execute(self, ud):
        stop = self._before_sending(self._connect)
        if stop is not None:
            return stop
        request = self._build_request(ud)
        if request is None:
            return 'aborted'
        try:
            response = self._proxy(request)
        except (rospy.ServiceException, rospy.ROSException) as exc:
            rospy.logerr(f"Exception when calling service '{self._service_name}': {exc}")
            return 'aborted'
        ok, cb_outcome = self._take_reply(ud, response)
        if not ok:
            return 'aborted'
        return cb_outcome if cb_outcome is not None else 'succeeded'

    def _connect(self) -> bool:
        """Wait (preemptible) for the service."""
        while self._proxy is None:
            if rospy.is_shutdown() or self.preempt_requested():
                return False
            try:
                rospy.wait_for_service(self._service_name, 1.0)
            except rospy.ROSException:
                rospy.logwarn_throttle(10.0, f"Still waiting for service '{self._service_name}'"
                                       '...')
                continue
            self._proxy = rospy.ServiceProxy(self._service_name, self._service_spec)
        return True
