"""``ActionServerWrapper``: run a SMACH container as an actionlib action server.

``ActionServerWrapper(server_name, action_spec, wrapped_container, succeeded_outcomes=(),
aborted_outcomes=(), preempted_outcomes=(), goal_key='action_goal',
feedback_key='action_feedback', result_key='action_result', goal_slots_map=None,
feedback_slots_map=None, result_slots_map=None, expand_goal_slots=False,
pack_result_slots=False)``; ``run_server()`` starts the server (it does not block).

Each goal runs the container: the goal is put into the wrapper's userdata under ``goal_key``
(and its fields under the keys of ``goal_slots_map`` {goal field: key}, or under their own names
with ``expand_goal_slots``); each transition of the container publishes ``ud[feedback_key]`` of
the container's userdata (where its states write it) as feedback; at the end the result is
``ud[result_key]`` (its fields filled from ``result_slots_map`` {result field: key}, or from
like-named keys with ``pack_result_slots``), and the container outcome picks the final status:
SUCCEEDED for ``succeeded_outcomes``, PREEMPTED for ``preempted_outcomes``, ABORTED otherwise.
A cancel from the client preempts the container. An exception in the container aborts the goal.
"""
from __future__ import annotations

import copy
import traceback

import rospy
import smach
from actionlib.simple_action_server import SimpleActionServer


class ActionServerWrapper:
    """A SMACH container behind a SimpleActionServer (a top-level wrapper, not a State)."""

    def __init__(self, server_name, action_spec, wrapped_container, succeeded_outcomes=(),
                 aborted_outcomes=(), preempted_outcomes=(), goal_key='action_goal',
                 feedback_key='action_feedback', result_key='action_result',
                 goal_slots_map=None, feedback_slots_map=None, result_slots_map=None,
                 expand_goal_slots=False, pack_result_slots=False):
        self.wrapped_container = wrapped_container
        self.userdata = smach.UserData()
        self._goal_key, self._feedback_key, self._result_key = goal_key, feedback_key, result_key
        self._goal_slots_map = dict(goal_slots_map or {})
        self._feedback_slots_map = dict(feedback_slots_map or {})
        self._result_slots_map = dict(result_slots_map or {})
        self._expand_goal_slots, self._pack_result_slots = expand_goal_slots, pack_result_slots
        self._action_spec = action_spec
        self._server_name = server_name
        self.userdata[goal_key] = copy.copy(action_spec().action_goal.goal)
        self.userdata[result_key] = copy.copy(action_spec().action_result.result)
        self.userdata[feedback_key] = copy.copy(action_spec().action_feedback.feedback)
        self._succeeded = set(succeeded_outcomes)
        self._aborted = set(aborted_outcomes)
        self._preempted = set(preempted_outcomes)
        if len(self._succeeded | self._aborted | self._preempted) != \
                len(self._succeeded) + len(self._aborted) + len(self._preempted):
            rospy.logerr('Succeeded, aborted, and preempted outcome lists were not mutually '
                         'disjoint... expect undefined behavior.')
        wrapped_container.register_transition_cb(self.transition_cb)
        wrapped_container.register_termination_cb(self.termination_cb)
        self._action_server = SimpleActionServer(server_name, action_spec,
                                                 execute_cb=self.execute_cb, auto_start=False)

    def run_server(self) -> None:
        """Start the action server (returns at once)."""
        self._action_server.register_preempt_callback(self.preempt_cb)
        self._action_server.start()
        rospy.loginfo(f"Started SMACH action server wrapper, advertising as "
                      f"'{self._server_name}'")

    # -- container callbacks
    def transition_cb(self, userdata, active_states, *args) -> None:
        """Each transition publishes the container's ``userdata[feedback_key]``."""
        self.publish_feedback(userdata)

    def termination_cb(self, userdata, terminal_states, container_outcome, *args) -> None:
        rospy.logdebug(f'Wrapped state machine has terminated with final state: '
                       f'{terminal_states} and container outcome: {container_outcome}')

    def publish_feedback(self, userdata) -> None:
        """Publish ``userdata[feedback_key]`` (its fields set from feedback_slots_map)."""
        if self._feedback_key not in userdata:
            return
        feedback = userdata[self._feedback_key]
        for field, key in self._feedback_slots_map.items():
            if key in userdata:
                setattr(feedback, field, userdata[key])
        self._action_server.publish_feedback(feedback)

    # -- action server callbacks
    def execute_cb(self, goal) -> None:
        ud = self.userdata
        if self._expand_goal_slots:
            for slot in goal.__slots__:
                ud[slot] = getattr(goal, slot)
        ud[self._goal_key] = goal
        for field, key in self._goal_slots_map.items():
            ud[key] = getattr(goal, field)
        container = self.wrapped_container
        try:
            outcome = container.execute(smach.Remapper(
                ud, container.get_registered_input_keys(), container.get_registered_output_keys(),
                {}))
        except Exception:
            rospy.logerr('Exception thrown while executing wrapped container: '
                         + traceback.format_exc())
            self._action_server.set_aborted()
            return
        result = ud[self._result_key]
        for field, key in self._result_slots_map.items():
            setattr(result, field, ud[key])
        if self._pack_result_slots:
            for slot in result.__slots__:
                if slot in ud:
                    setattr(result, slot, ud[slot])
        if outcome in self._succeeded:
            self._action_server.set_succeeded(result)
        elif outcome in self._preempted:
            self._action_server.set_preempted(result)
        else:
            self._action_server.set_aborted(result, f'container outcome {outcome!r}')

    def preempt_cb(self) -> None:
        rospy.loginfo('Preempt on state machine requested!')
        self.wrapped_container.request_preempt()
