"""``ServiceState``: one service call as a SMACH state.

``ServiceState(service_name, service_spec, request=None, request_cb=None, request_cb_args=(),
request_cb_kwargs=None, request_key=None, request_slots=(), response_cb=None,
response_cb_args=(), response_cb_kwargs=None, response_key=None, response_slots=(),
input_keys=(), output_keys=(), outcomes=())``, outcomes ``succeeded``, ``aborted``,
``preempted`` (and ``outcomes``). The request is built like SimpleActionState's goal (request,
then ``ud[request_key]``, then ``request_slots``, then ``request_cb(ud, request)``); the state
waits (preemptible) for the service, calls it, then ``response_cb(ud, response)`` may choose the
outcome; ``response_key`` / ``response_slots`` store the response. A failing call or callback, or
a missing request key, ends it ``aborted``.
"""
from __future__ import annotations

import traceback

import rospy
import smach


class ServiceState(smach.State):
    """Call a ROS service."""

    def __init__(self, service_name, service_spec, request=None, request_cb=None,
                 request_cb_args=(), request_cb_kwargs=None, request_key=None, request_slots=(),
                 response_cb=None, response_cb_args=(), response_cb_kwargs=None,
                 response_key=None, response_slots=(), input_keys=(), output_keys=(),
                 outcomes=()):
        super().__init__(outcomes=['succeeded', 'aborted', 'preempted'])
        for what, cb in (('Request', request_cb), ('Response', response_cb)):
            if cb is not None and not callable(cb):
                raise smach.InvalidStateError(f'{what} callback object given to ServiceState '
                                              'that IS NOT a function object')
        self._service_name, self._service_spec = service_name, service_spec
        self._proxy = None
        self._request = service_spec._request_class() if request is None else request
        self._request_cb, self._request_cb_args = request_cb, tuple(request_cb_args)
        self._request_cb_kwargs = dict(request_cb_kwargs or {})
        self._response_cb, self._response_cb_args = response_cb, tuple(response_cb_args)
        self._response_cb_kwargs = dict(response_cb_kwargs or {})
        self._request_cb_keys = self._callback_keys(request_cb, input_keys, output_keys)
        self._response_cb_keys = self._callback_keys(response_cb, input_keys, output_keys)
        self._request_key, self._request_slots = request_key, list(request_slots)
        self._response_key, self._response_slots = response_key, list(response_slots)
        self.register_input_keys(([request_key] if request_key is not None else [])
                                 + self._request_slots)
        self.register_output_keys(([response_key] if response_key is not None else [])
                                  + self._response_slots)
        self.register_input_keys(input_keys)
        self.register_output_keys(output_keys)
        self.register_outcomes(outcomes)

    def _callback_keys(self, cb, input_keys, output_keys):
        if not smach.has_smach_interface(cb):
            return tuple(input_keys), tuple(output_keys)
        self.register_input_keys(cb.get_registered_input_keys())
        self.register_output_keys(cb.get_registered_output_keys())
        self.register_outcomes(cb.get_registered_outcomes())
        return cb.get_registered_input_keys(), cb.get_registered_output_keys()

    def execute(self, ud):
        if self.preempt_requested():
            rospy.loginfo(f'Preempting {self._service_name} before sending request.')
            self.service_preempt()
            return 'preempted'
        if not self._connect():
            if self.preempt_requested():
                self.service_preempt()
                return 'preempted'
            return 'aborted'
        request = self._make_request(ud)
        if request is None:
            return 'aborted'
        try:
            response = self._proxy(request)
        except (rospy.ServiceException, rospy.ROSException) as exc:
            rospy.logerr(f"Exception when calling service '{self._service_name}': {exc}")
            return 'aborted'
        return self._outcome(ud, response)

    def _connect(self) -> bool:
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

    def _make_request(self, ud):
        request = self._request
        if self._request_key is not None:
            if self._request_key not in ud:
                rospy.logerr(f"Requested request key '{self._request_key}' not in userdata "
                             f'structure. Available keys are: {ud.keys()}')
                return None
            request = ud[self._request_key]
        for key in self._request_slots:
            if key not in ud:
                rospy.logerr(f"Requested request slot key '{key}' is not in userdata "
                             f'structure. Available keys are: {ud.keys()}')
                return None
            setattr(request, key, ud[key])
        if self._request_cb is not None:
            try:
                update = self._request_cb(smach.Remapper(ud, *self._request_cb_keys), request,
                                          *self._request_cb_args, **self._request_cb_kwargs)
            except Exception:
                rospy.logerr(f'Could not execute request callback: {traceback.format_exc()}')
                return None
            if update is not None:
                request = update
        if request is None:
            rospy.logerr(f'Attempting to call service {self._service_name} with no request')
        return request

    def _outcome(self, ud, response) -> str:
        cb_outcome = None
        if self._response_cb is not None:
            try:
                cb_outcome = self._response_cb(smach.Remapper(ud, *self._response_cb_keys),
                                               response, *self._response_cb_args,
                                               **self._response_cb_kwargs)
            except Exception:
                rospy.logerr(f'Could not execute response callback: {traceback.format_exc()}')
                return 'aborted'
            if cb_outcome is not None and cb_outcome not in self.get_registered_outcomes():
                rospy.logerr(f'Response callback for service {self._service_name} returned '
                             f"'{cb_outcome}' but the only registered outcomes are: "
                             f'{list(self.get_registered_outcomes())}')
                return 'aborted'
        if self._response_key is not None:
            ud[self._response_key] = response
        for key in self._response_slots:
            ud[key] = getattr(response, key)
        return cb_outcome if cb_outcome is not None else 'succeeded'
