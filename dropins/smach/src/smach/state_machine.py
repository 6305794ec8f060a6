"""``StateMachine``: a finite state machine container (itself a State, so machines nest).

Built with the static ``StateMachine.add(label, state, transitions=None, remapping=None)`` inside
``with sm:``. ``transitions`` maps each outcome of the state to the label of another state or to
an outcome of the machine; an outcome left out (or mapped to None) ends the machine with the
container outcome of the same name. ``remapping`` maps the state's userdata keys to the
machine's. The first state added is the initial state unless ``set_initial_state`` says
otherwise. ``add_auto(label, state, connector_outcomes, ...)`` also connects the listed outcomes
to the state added next (unless ``transitions`` maps them).

``execute(parent_ud)`` checks consistency (raising InvalidTransitionError; smach logged and
returned None), copies the input keys in, runs states until one's outcome leads to a container
outcome, copies the output keys out and returns that outcome. It returns None if the injected
shutdown check fires between states.

Preemption: ``request_preempt()`` raises the machine's flag and forwards it to the running state.
If that state services it, the machine's request is complete and the machine goes on with the
transition of the state's outcome (usually towards a 'preempted' outcome); if it does not, the
next state is preempted before it runs, and so on. A request that arrives between states
preempts the next state before it runs.
"""
from __future__ import annotations

import threading
import traceback

import smach
from smach.container import Container
from smach.exceptions import InvalidStateError, InvalidTransitionError, InvalidUserCodeError
from smach.state import State
from smach.user_data import Remapper
from smach.util import has_smach_interface, is_shutdown


class StateMachine(Container):
    """A SMACH state machine."""

    _SYNC = {'_lock': threading.RLock}

    def __init__(self, outcomes, input_keys=(), output_keys=()):
        super().__init__(outcomes, input_keys, output_keys)
        self._states: dict[str, State] = {}
        self._transitions: dict[str, dict[str, str | None]] = {}
        self._remappings: dict[str, dict[str, str]] = {}
        self._initial_state_label: str | None = None
        self._current_label: str | None = None
        self._current_state: State | None = None
        self._preempted_label: str | None = None
        self._preempted_state: State | None = None
        self._is_running = False
        self._last_added_label: str | None = None
        self._connector_outcomes: tuple[str, ...] = ()

    # -- construction
    @staticmethod
    def add(label: str, state: State, transitions=None, remapping=None) -> State:
        """Add ``state`` under ``label`` to the open state machine; returns the state."""
        self = StateMachine._currently_opened_container()
        return self._add_state(label, state, transitions, remapping)

    @staticmethod
    def add_auto(label: str, state: State, connector_outcomes, transitions=None,
                 remapping=None) -> State:
        """Add a state whose ``connector_outcomes`` lead to the state added after it."""
        self = StateMachine._currently_opened_container()
        connectors = tuple(connector_outcomes)
        registered = state.get_registered_outcomes() if has_smach_interface(state) else ()
        unknown = [o for o in connectors if o not in registered]
        if unknown:
            raise InvalidStateError(
                f'Attempting to auto-connect states with outcomes {list(connectors)}, but state '
                f"'{label}' only has registered outcomes: {list(registered)}")
        added = self._add_state(label, state, transitions, remapping)
        self._last_added_label, self._connector_outcomes = label, connectors
        return added

    def _add_state(self, label, state, transitions, remapping) -> State:
        self._check_child(label, state)
        trans = {o: (t or None) for o, t in dict(transitions or {}).items()}
        registered = state.get_registered_outcomes()
        for outcome in trans:
            if outcome not in registered:
                raise InvalidTransitionError(
                    f"Specified outcome '{outcome}' on state '{label}', which only has "
                    f'available registered outcomes: {list(registered)}')
        for outcome in registered:
            trans.setdefault(outcome, None)
        with self._lock:
            if self._initial_state_label is None:
                self._initial_state_label = label
            self._link_auto_connectors(label)
            self._states[label] = state
            self._transitions[label] = trans
            self._remappings[label] = dict(remapping or {})
        smach.logdebug(f"Adding state '{label}' to the state machine with transitions {trans}")
        return state

    def _link_auto_connectors(self, label: str) -> None:
        """Point the connector outcomes of the last add_auto state at ``label``."""
        last = self._last_added_label
        if last is not None:
            for outcome in self._connector_outcomes:
                if self._transitions[last].get(outcome) is None:
                    self._transitions[last][outcome] = label
        self._last_added_label, self._connector_outcomes = None, ()

    # -- consistency
    def check_consistency(self) -> None:
        """Raise InvalidTransitionError listing every problem: no or unknown initial state, a
        transition to neither a state nor a container outcome, an outcome left unconnected
        that is not a container outcome."""
        with self._lock:
            errors = []
            if self._initial_state_label is None:
                errors.append('No initial state set.')
            elif self._initial_state_label not in self._states:
                errors.append(f"Initial state label: '{self._initial_state_label}' is not in "
                              'the state machine.')
            for label, state in self._states.items():
                trans = self._transitions[label]
                unknown = sorted({t for t in trans.values()
                                  if t is not None and t not in self._states
                                  and t not in self._outcomes})
                if unknown:
                    errors.append(f"State '{label}' references unknown states: {unknown}")
                open_ends = sorted(o for o in state.get_registered_outcomes()
                                   if trans.get(o) is None and o not in self._outcomes)
                if open_ends:
                    errors.append(f"State '{label}' references unregistered outcomes: "
                                  f'{open_ends}')
            available = sorted(self._states) + sorted(self._outcomes)
        if errors:
            raise InvalidTransitionError('State machine failed consistency check: \n\t'
                                         + '\n\t'.join(errors)
                                         + f'\n\n\tAvailable states: {available}')

    # -- execution
    def execute(self, parent_ud=None):
        try:
            self.check_consistency()
        except InvalidTransitionError as exc:
            smach.logerr(f'Container consistency check failed: {exc}')
            raise
        with self._lock:
            self._is_running = True
            self._preempted_label = self._preempted_state = None
            self._set_current(self._initial_state_label)
        self._copy_input_keys(parent_ud, self.userdata)
        smach.loginfo(f"State machine starting in initial state '{self._current_label}' with "
                      f'userdata: \n\t{self.userdata.keys()}')
        self.call_start_cbs()
        outcome = None
        try:
            while outcome is None:
                if is_shutdown():
                    smach.logwarn(f"State machine stopping before state '{self._current_label}': "
                                  'shutdown requested')
                    break
                done, outcome = self._update_once()
                if done:
                    break
        finally:
            self._copy_output_keys(self.userdata, parent_ud)
            with self._lock:
                self._is_running = False
                self._set_current(None)
        return outcome

    def _update_once(self) -> tuple[bool, str | None]:
        """Run the current state; follow its transition. (True, container outcome) when the
        machine ends, (True, None) when a state stopped for shutdown, else (False, None)."""
        with self._lock:
            label, state = self._current_label, self._current_state
            self._forward_pending_preempt()
        outcome = self._run_state(label, state)
        if outcome is None:
            smach.logwarn(f"State machine stopping: state '{label}' returned no outcome on "
                          'shutdown')
            return True, None
        target = self._transitions[label].get(outcome)
        if target in self._states:
            with self._lock:
                self._set_current(target)
            smach.loginfo(f"State machine transitioning '{label}':'{outcome}'-->'{target}'")
            self.call_transition_cbs()
            return False, None
        container_outcome = outcome if target is None else target
        if container_outcome not in self._outcomes:
            raise InvalidTransitionError(
                f"Outcome '{outcome}' of state '{label}' with transition target "
                f"'{container_outcome}' is neither a registered state nor a registered "
                'container outcome.')
        with self._lock:
            if self._preempt_requested and self._preempted_state is not None \
                    and not state.preempt_requested():
                self.service_preempt()
            self._set_current(None)
        smach.loginfo(f"State machine terminating '{label}':'{outcome}':'{container_outcome}'")
        self.call_termination_cbs([label], container_outcome)
        return True, container_outcome

    def _run_state(self, label: str, state: State) -> str:
        ud = Remapper(self.userdata, state.get_registered_input_keys(),
                      state.get_registered_output_keys(), self._remappings[label])
        try:
            outcome = state.execute(ud)
        except InvalidUserCodeError:
            smach.logerr(f"State '{label}' failed to execute.")
            raise
        except Exception as exc:
            raise InvalidUserCodeError(
                f"Could not execute state '{label}' of type '{type(state).__name__}': "
                + traceback.format_exc()) from exc
        if outcome is None and is_shutdown():
            return None  # a container below stopped for shutdown: stop too
        if outcome not in state.get_registered_outcomes():
            raise InvalidTransitionError(
                f"Attempted to return outcome '{outcome}' from state '{label}' of type "
                f"'{type(state).__name__}' which only has registered outcomes: "
                f'{list(state.get_registered_outcomes())}')
        return outcome

    def _set_current(self, label: str | None) -> None:
        self._current_label = label
        self._current_state = self._states[label] if label is not None else None

    # -- preemption
    def request_preempt(self) -> None:
        """Preempt the machine: forwarded to the running state (see the module docstring)."""
        with self._lock:
            self._preempt_requested = True
            if self._current_state is not None:
                self._preempt_current_state()

    def _forward_pending_preempt(self) -> None:
        """Before a state runs: carry an unserviced preempt over to it, or finish a serviced
        one."""
        if not self._preempt_requested:
            return
        last = self._preempted_state
        if last is None or last.preempt_requested():
            if last is not None:
                smach.loginfo(f"Last state '{self._preempted_label}' did not service preempt. "
                              f"Preempting next state '{self._current_label}' before executing...")
            self._preempt_current_state()
        else:
            self._preempt_requested = False
            self._preempted_label = self._preempted_state = None

    def _preempt_current_state(self) -> None:
        if self._preempted_state is self._current_state:
            return
        if self._preempted_state is not None:
            self._preempted_state.recall_preempt()
        self._preempted_state, self._preempted_label = self._current_state, self._current_label
        try:
            self._current_state.request_preempt()
        except Exception:
            smach.logerr(f"Failed to preempt contained state '{self._current_label}': "
                         + traceback.format_exc())

    # -- container interface
    def get_children(self) -> dict[str, State]:
        return dict(self._states)

    def set_initial_state(self, initial_states, userdata=None) -> None:
        """Start at ``initial_states[0]`` (a StateMachine has one active state) and merge
        ``userdata`` into the machine's userdata. A plain string is one label."""
        labels = [initial_states] if isinstance(initial_states, str) else list(initial_states)
        if len(labels) > 1:
            smach.logwarn('Attempting to set initial state to include more than one state, but '
                          'the StateMachine container can only have one initial state. Taking the '
                          'first one.')
        with self._lock:
            if labels:
                self._initial_state_label = labels[0]
                if labels[0] not in self._states:
                    smach.logwarn(f"Try to set initial state '{labels[0]}', but it does not exist. "
                                  f'Available states are: {list(self._states)}')
        if userdata is not None:
            self.userdata.update(userdata)

    def get_initial_states(self) -> list[str]:
        return [str(self._initial_state_label)]

    def get_active_states(self) -> list[str]:
        """``[label]`` of the running state; ``['None']`` when not running (as smach)."""
        return [str(self._current_label)]

    def get_internal_edges(self) -> list[tuple[str, str, str | None]]:
        with self._lock:
            return [(outcome, label, target) for label, trans in self._transitions.items()
                    for outcome, target in trans.items()]

    def is_running(self) -> bool:
        return self._is_running
