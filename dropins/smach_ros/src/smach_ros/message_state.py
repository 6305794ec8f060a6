"""``MessageState``: what SimpleActionState and ServiceState share.

A request (an action goal, a service request) is built, in this order, from a default message,
replaced by ``ud[<request>_key]``, its fields ``<request>_slots`` set from like-named userdata
keys, then ``<request>_cb(ud, request, *args, **kwargs)`` (a return value that is not None is the
request). The reply (the action result, the service response) goes through
``<reply>_cb(ud, ..., reply, *args, **kwargs)`` (a return value that is not None is the outcome,
which must be registered), then into ``ud[<reply>_key]`` and the like-named keys of its fields
``<reply>_slots``. A callback with a ``smach.cb_interface`` gets a userdata view with its own
keys (its outcomes are added to the state's); without one it gets the state's ``input_keys`` and
``output_keys``. A failing callback, or a key the userdata does not have, is logged and the state
ends ``aborted``.
"""
from __future__ import annotations

import traceback
from dataclasses import dataclass, field

import rospy
import smach


@dataclass
class Callback:
    """A user callback with its extra arguments (``fn`` None: no callback)."""

    fn: object = None
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)


class MessageState(smach.State):
    """Base of the states that send one message and get one reply."""

    def __init__(self, name: str, request, request_key, request_slots, request_cb: Callback,
                 reply_key, reply_slots, reply_cb: Callback, input_keys, output_keys, outcomes):
        super().__init__(outcomes=['succeeded', 'aborted', 'preempted'])
        self._name = name
        for what, cb in (('request', request_cb), ('reply', reply_cb)):
            if cb.fn is not None and not callable(cb.fn):
                raise smach.InvalidStateError(f'{type(self).__name__}: the {what} callback '
                                              f'{cb.fn!r} IS NOT a function object')
        self._request = request
        self._request_key, self._request_slots = request_key, list(request_slots)
        self._reply_key, self._reply_slots = reply_key, list(reply_slots)
        self._request_cb, self._reply_cb = request_cb, reply_cb
        self._request_cb_keys = self._callback_keys(request_cb.fn, input_keys, output_keys)
        self._reply_cb_keys = self._callback_keys(reply_cb.fn, input_keys, output_keys)
        self.register_input_keys(([request_key] if request_key is not None else [])
                                 + self._request_slots)
        self.register_output_keys(([reply_key] if reply_key is not None else [])
                                  + self._reply_slots)
        self.register_input_keys(input_keys)
        self.register_output_keys(output_keys)
        self.register_outcomes(outcomes)

    def _callback_keys(self, cb, input_keys, output_keys) -> tuple[tuple, tuple]:
        if not smach.has_smach_interface(cb):
            return tuple(input_keys), tuple(output_keys)
        self.register_input_keys(cb.get_registered_input_keys())
        self.register_output_keys(cb.get_registered_output_keys())
        self.register_outcomes(cb.get_registered_outcomes())
        return cb.get_registered_input_keys(), cb.get_registered_output_keys()

    def _before_sending(self, connect) -> str | None:
        """'preempted' or 'aborted' if the state must end before sending; ``connect()`` waits
        for the server (False: not available or preempted)."""
        if not self.preempt_requested() and connect():
            return None
        if self.preempt_requested():
            rospy.loginfo(f'Preempting {self._name} before sending.')
            self.service_preempt()
            return 'preempted'
        return 'aborted'

    def _build_request(self, ud):
        """The request (None: logged, the state aborts)."""
        request = self._request
        if self._request_key is not None:
            if self._request_key not in ud:
                rospy.logerr(f"{self._name}: userdata key '{self._request_key}' (the request) "
                             f'is missing; keys: {ud.keys()}')
                return None
            request = ud[self._request_key]
        for key in self._request_slots:
            if key not in ud:
                rospy.logerr(f"{self._name}: userdata key '{key}' (a request slot) is missing; "
                             f'keys: {ud.keys()}')
                return None
            setattr(request, key, ud[key])
        if self._request_cb.fn is not None:
            try:
                update = self._request_cb.fn(smach.Remapper(ud, *self._request_cb_keys), request,
                                             *self._request_cb.args, **self._request_cb.kwargs)
            except Exception:
                rospy.logerr(f'{self._name}: could not execute the request callback: '
                             + traceback.format_exc())
                return None
            if update is not None:
                request = update
        if request is None:
            rospy.logerr(f'{self._name}: no request to send')
        return request

    def _take_reply(self, ud, reply, *cb_args) -> tuple[bool, str | None]:
        """Run the reply callback (with ``*cb_args`` before the reply) and store the reply:
        (True, the callback's outcome or None), or (False, None) if the callback failed."""
        outcome = None
        if self._reply_cb.fn is not None:
            try:
                outcome = self._reply_cb.fn(smach.Remapper(ud, *self._reply_cb_keys), *cb_args,
                                            reply, *self._reply_cb.args, **self._reply_cb.kwargs)
            except Exception:
                rospy.logerr(f'{self._name}: could not execute the reply callback: '
                             + traceback.format_exc())
                return False, None
            if outcome is not None and outcome not in self.get_registered_outcomes():
                rospy.logerr(f"{self._name}: the reply callback returned '{outcome}' but the only "
                             f'registered outcomes are: {list(self.get_registered_outcomes())}')
                return False, None
        if self._reply_key is not None:
            ud[self._reply_key] = reply
        if reply is not None:
            for key in self._reply_slots:
                ud[key] = getattr(reply, key)
        return True, outcome
