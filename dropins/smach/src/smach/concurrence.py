"""``Concurrence``: a container that runs all its children at once, each in its own thread.

``Concurrence(outcomes, default_outcome, input_keys=(), output_keys=(), outcome_map=None,
outcome_cb=None, child_termination_cb=None)``; children are added with the static
``Concurrence.add(label, state, remapping=None)``. The container ends when every child has ended.

- ``child_termination_cb(outcomes)`` is called each time a child ends, with a dict of every
  child's outcome so far (None while it runs). What it returns is used as smach's code uses it:
  anything true (True, a list of labels) preempts every child still running, anything false
  (False, None, an empty list) keeps waiting. (smach's docstring says a list preempts only the
  listed children; its code preempts all of them.)
- The container outcome: ``'preempted'`` if the concurrence serviced a preempt (see below) and
  'preempted' is one of its outcomes. Otherwise the ``outcome_map`` entry ``{container_outcome:
  {label: child_outcome, ...}}`` whose every listed child ended with the listed outcome (children
  not listed do not matter; of two satisfied entries the one with more criteria wins, of equal
  ones the first), else ``default_outcome``; then ``outcome_cb(outcomes)``, if given, overrides
  that with what it returns if it returns a non-empty string (returned as it is, as smach does:
  an outcome the concurrence did not register makes its parent StateMachine raise
  InvalidTransitionError). Anything else is logged (an error if it is not a string, a warning if
  it is None or empty) and the mapped or default outcome stays.
- ``request_preempt()`` preempts every running child. If all of them service it, the concurrence
  services its own preempt; a child that did not is warned about and its request recalled.
- A concurrence with no children raises InvalidStateError on ``execute`` (smach 2.5.2's fix of a
  hang). A child that raises ends the container with InvalidStateError (the others are preempted
  first); one that returns an outcome it did not declare, with InvalidTransitionError; a
  child_termination_cb or outcome_cb that raises, with InvalidUserCodeError. A child that returns
  None during shutdown (a container that stopped) makes the concurrence return None.
"""
from __future__ import annotations

import threading
import traceback

import smach
from smach.container import Container
from smach.exceptions import InvalidStateError, InvalidTransitionError, InvalidUserCodeError
from smach.state import State
from smach.user_data import Remapper
from smach.util import is_shutdown


class Concurrence(Container):
    """Split-join concurrency of SMACH states."""

    _SYNC = {'_cond': lambda: threading.Condition(threading.RLock())}

    def __init__(self, outcomes, default_outcome, input_keys=(), output_keys=(),
                 outcome_map=None, outcome_cb=None, child_termination_cb=None):
        super().__init__(outcomes, input_keys, output_keys)
        outcome_map = {k: dict(v) for k, v in dict(outcome_map or {}).items()}
        if not (default_outcome or outcome_map or outcome_cb):
            raise InvalidStateError('Concurrence requires an outcome policy')
        errors = []
        if default_outcome is not None and default_outcome not in self._outcomes:
            errors.append(f"Default outcome '{default_outcome}' is unregistered.")
        errors += [f"Unregistered outcome '{o}' in outcome_map." for o in outcome_map
                   if o not in self._outcomes]
        if outcome_cb is not None and not callable(outcome_cb):
            errors.append(f"Outcome callback '{outcome_cb}' is not callable.")
        if child_termination_cb is not None and not callable(child_termination_cb):
            errors.append(f"Child termination callback '{child_termination_cb}' is not "
                          'callable.')
        if errors:
            raise InvalidStateError('Errors specifying outcome policy of concurrence: \n\t'
                                    + '\n\t'.join(errors))
        self._default_outcome = default_outcome
        self._outcome_map = outcome_map
        self._outcome_cb = outcome_cb
        self._child_termination_cb = child_termination_cb
        self._states: dict[str, State] = {}
        self._remappings: dict[str, dict[str, str]] = {}
        self._child_outcomes: dict[str, str | None] = {}
        self._finished: set[str] = set()
        self._failures: dict[str, tuple[type, str]] = {}
        self._preempted: set[str] = set()  # children preempted in this execution
        self._running = False

    # -- construction
    @staticmethod
    def add(label: str, state: State, remapping=None) -> State:
        """Add a child to the open concurrence; returns the state."""
        self = Concurrence._currently_opened_container()
        self._check_child(label, state)
        self._states[label] = state
        self._remappings[label] = dict(remapping or {})
        return state

    def check_consistency(self) -> None:
        """The outcome map names existing children (InvalidStateError) and outcomes they
        declare (InvalidTransitionError)."""
        for container_outcome, criteria in self._outcome_map.items():
            for label, outcome in criteria.items():
                if label not in self._states:
                    raise InvalidStateError(
                        f"Outcome map entry '{container_outcome}' references state '{label}', "
                        f'which is not in the concurrence: {list(self._states)}')
                if outcome not in self._states[label].get_registered_outcomes():
                    raise InvalidTransitionError(
                        'Outcome map in SMACH Concurrence references a state outcome that does '
                        f"not exist. Requested state outcome: '{outcome}', but state '{label}' "
                        f'only has outcomes {list(self._states[label].get_registered_outcomes())}')

    # -- execution
    def execute(self, parent_ud=None):
        if not self._states:
            raise InvalidStateError('Concurrence has no child states: add them with '
                                    'Concurrence.add inside "with concurrence:".')
        self.check_consistency()
        self._copy_input_keys(parent_ud, self.userdata)
        labels = list(self._states)
        with self._cond:
            self._child_outcomes = dict.fromkeys(labels)
            self._finished, self._failures, self._preempted = set(), {}, set()
            self._running = True
            preempted_before = self._preempt_requested
            if preempted_before:
                self._preempted.update(labels)
        smach.loginfo(f'Concurrence starting with userdata: \n\t{self.userdata.keys()}')
        self.call_start_cbs()
        if preempted_before:  # preempted before it ran: the children start preempted
            for state in self._states.values():
                state.request_preempt()
        threads = [threading.Thread(target=self._run_child, args=(label,), daemon=True,
                                    name=f'concurrence:{label}') for label in labels]
        for thread in threads:
            thread.start()
        self.call_transition_cbs()
        preempted_by_us = self._wait_for_children(labels)
        for thread in threads:
            thread.join()
        with self._cond:
            outcomes = dict(self._child_outcomes)
            failures = dict(self._failures)
            self._running = False
        serviced = self._finish_preempts(preempted_by_us)
        if failures:
            kind, message = next(iter(failures.values()))
            raise kind(message)
        if any(o is None for o in outcomes.values()) and is_shutdown():
            smach.logwarn('Concurrence stopping: a child returned no outcome on shutdown')
            return None
        smach.loginfo(f'Concurrent Outcomes: {outcomes}')
        outcome = self._decide(outcomes, serviced)
        self.call_termination_cbs(labels, outcome)
        self._copy_output_keys(self.userdata, parent_ud)
        return outcome

    def _run_child(self, label: str) -> None:
        state = self._states[label]
        ud = Remapper(self.userdata, state.get_registered_input_keys(),
                      state.get_registered_output_keys(), self._remappings[label])
        failure = None
        outcome = None
        try:
            outcome = state.execute(ud)
        except Exception:
            failure = (InvalidStateError,
                       f"Could not execute child state '{label}': {traceback.format_exc()}")
        else:
            if outcome is None and is_shutdown():
                pass  # a container child stopped for shutdown: the concurrence returns None
            elif outcome is None:
                failure = (InvalidStateError,
                           f"Concurrent state '{label}' returned no outcome on termination.")
            elif outcome not in state.get_registered_outcomes():
                failure = (InvalidTransitionError,
                           f"Concurrent state '{label}' returned outcome '{outcome}', which is "
                           f'not one of its registered outcomes '
                           f'{list(state.get_registered_outcomes())}')
        with self._cond:
            if failure is None:
                self._child_outcomes[label] = outcome
            else:
                self._failures[label] = failure
            self._finished.add(label)
            self._cond.notify_all()
        if failure is None:
            smach.loginfo(f"Concurrent state '{label}' returned outcome '{outcome}' on "
                          'termination.')

    def _wait_for_children(self, labels: list[str]) -> set[str]:
        """Wait for every child, calling child_termination_cb as each ends; returns the labels
        this container preempted itself."""
        handled: set[str] = set()
        preempted_by_us: set[str] = set()
        while len(handled) < len(labels):
            with self._cond:
                while not (self._finished - handled):
                    self._cond.wait(0.5)
                ended = sorted(self._finished - handled)
                outcomes = dict(self._child_outcomes)
                failed = bool(self._failures)
            handled.update(ended)
            self.call_transition_cbs()
            targets = labels if failed else self._termination_targets(labels, outcomes)
            with self._cond:
                running = [lb for lb in targets
                           if lb not in self._finished and lb not in self._preempted]
                self._preempted.update(running)
            for label in running:
                smach.logdebug(f"Concurrence preempting running state '{label}'")
                preempted_by_us.add(label)
                self._states[label].request_preempt()
        return preempted_by_us

    def _termination_targets(self, labels: list[str], outcomes: dict) -> list[str]:
        """The children to preempt after child_termination_cb: all if it returned something
        true (or raised), none if it returned something false."""
        if self._child_termination_cb is None:
            return []
        try:
            answer = self._child_termination_cb(dict(outcomes))
        except Exception:
            with self._cond:
                self._failures.setdefault('', (InvalidUserCodeError,
                                               'Could not execute child termination callback: '
                                               + traceback.format_exc()))
            return labels
        return labels if answer else []

    def _finish_preempts(self, preempted_by_us: set[str]) -> bool:
        """Service this container's preempt if every child serviced it (True then); recall the
        requests that children did not service."""
        if not self._preempt_requested:
            for label in preempted_by_us:
                self._states[label].recall_preempt()
            return False
        unserviced = [lb for lb, s in self._states.items() if s.preempt_requested()]
        for label in unserviced:
            smach.logwarn(f"State '{label}' in concurrence did not service preempt.")
            self._states[label].recall_preempt()
        if unserviced:
            return False
        smach.loginfo('Concurrence serviced preempt.')
        self.service_preempt()
        return True

    def _decide(self, outcomes: dict[str, str | None], serviced_preempt: bool) -> str:
        """The container outcome (see the module docstring)."""
        if serviced_preempt and 'preempted' in self._outcomes:
            return 'preempted'
        satisfied = [(len(crit), co) for co, crit in self._outcome_map.items()
                     if all(outcomes.get(lb) == o for lb, o in crit.items())]
        best = max(satisfied, key=lambda s: s[0], default=None)  # the first of the largest
        outcome = best[1] if best is not None else self._default_outcome
        if self._outcome_cb is None:
            return outcome
        try:
            answer = self._outcome_cb(dict(outcomes))
        except Exception as exc:
            raise InvalidUserCodeError(f"Could not execute outcome callback "
                                       f"'{self._outcome_cb}': {traceback.format_exc()}") from exc
        if answer and isinstance(answer, str):
            return answer
        if answer:
            smach.logerr(f"Outcome callback returned a non-string '{answer}', using outcome "
                         f"'{outcome}'")
        else:
            smach.logwarn(f"Outcome callback returned {answer!r}, using outcome '{outcome}'")
        return outcome

    # -- preemption
    def request_preempt(self) -> None:
        """Preempt every running child (each child is preempted once per execution)."""
        with self._cond:
            self._preempt_requested = True
            running = [lb for lb in self._child_outcomes if self._running
                       and lb not in self._finished and lb not in self._preempted]
            self._preempted.update(running)
            self._cond.notify_all()
        for label in running:
            self._states[label].request_preempt()

    # -- container interface
    def get_children(self) -> dict[str, State]:
        return dict(self._states)

    def set_initial_state(self, initial_states, userdata=None) -> None:
        """Every child starts at once; only the userdata is taken."""
        if initial_states and set(initial_states) != set(self._states):
            smach.logwarn('Attempting to set initial states in Concurrence container, but '
                          'Concurrence children are always all executed initially, ignoring call.')
        if userdata is not None:
            self.userdata.update(userdata)

    def get_initial_states(self) -> list[str]:
        return list(self._states)

    def get_active_states(self) -> list[str]:
        with self._cond:
            if not self._running:
                return []
            return [lb for lb in self._child_outcomes if lb not in self._finished]

    def get_internal_edges(self) -> list[tuple[str, str, str | None]]:
        return [(outcome, label, container_outcome)
                for container_outcome, criteria in self._outcome_map.items()
                for label, outcome in criteria.items()]
