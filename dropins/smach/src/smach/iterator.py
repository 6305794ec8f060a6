"""``Iterator``: a container that runs one contained state once per item of an iterable.

``Iterator(outcomes, input_keys, output_keys, it=(), it_label='it_data',
exhausted_outcome='exhausted')``; inside ``with iterator:`` the static
``Iterator.set_contained_state(label, state, loop_outcomes=(), break_outcomes=(),
final_outcome_map=None)`` sets the state and ``Iterator.set_iteritems(it, it_label)`` may replace
the items. ``it`` may be a callable returning the iterable, evaluated when the iterator starts.

Each cycle puts the item into the iterator's userdata under ``it_label`` and runs the state on
that userdata (as smach does, the contained state sees the iterator's whole userdata). An outcome
in ``break_outcomes`` (or, when only ``loop_outcomes`` is given, any outcome not in it) ends the
iterator with that outcome; the others go on to the next item (with neither list given, every
outcome goes on). When the items run out the
outcome is ``exhausted_outcome``. ``final_outcome_map`` renames the final outcome (unlisted
outcomes fall through under their own name). A preempt is forwarded to the contained state and
ends the iteration after its cycle. On shutdown the iterator stops and returns None.
"""
from __future__ import annotations

import traceback

import smach
from smach.container import Container
from smach.exceptions import InvalidStateError, InvalidTransitionError, InvalidUserCodeError
from smach.state import State
from smach.util import _names, is_shutdown


class Iterator(Container):
    """Loop a state over items."""

    def __init__(self, outcomes, input_keys=(), output_keys=(), it=(), it_label='it_data',
                 exhausted_outcome='exhausted'):
        outcomes = list(_names(outcomes))
        if exhausted_outcome not in outcomes:
            outcomes.append(exhausted_outcome)
        super().__init__(outcomes, input_keys, output_keys)
        self._items = it
        self._items_label = it_label
        self._exhausted_outcome = exhausted_outcome
        self._state_label: str = ''
        self._state: State | None = None
        self._loop_outcomes: list[str] = []
        self._break_outcomes: list[str] = []
        self._final_outcome_map: dict[str, str] = {}
        self._is_running = False

    # -- construction
    @staticmethod
    def set_iteritems(it, it_label='it_data') -> None:
        """Set the items (an iterable, or a callable returning one) of the open iterator."""
        self = Iterator._currently_opened_container()
        self._items, self._items_label = it, it_label

    @staticmethod
    def set_contained_state(label: str, state: State, loop_outcomes=(), break_outcomes=(),
                            final_outcome_map=None) -> State:
        """Set the state the open iterator runs on each item."""
        self = Iterator._currently_opened_container()
        self._check_child(label, state, unique=False)
        loop, brk = list(_names(loop_outcomes)), list(_names(break_outcomes))
        if loop and brk:
            smach.logwarn('Both loop_outcomes and break_outcomes were specified when constructing '
                          'SMACH iterator container; break_outcomes take precedence.')
        registered = state.get_registered_outcomes()
        unknown = [o for o in loop + brk if o not in registered]
        if unknown:
            raise InvalidTransitionError(f"Iterator state '{label}' has no outcomes {unknown}; "
                                         f'its outcomes are {list(registered)}')
        if brk or not loop:  # neither given: every outcome goes on to the next item
            loop = [o for o in registered if o not in brk]
        else:
            brk = [o for o in registered if o not in loop]
        self._state_label, self._state = label, state
        self._loop_outcomes, self._break_outcomes = loop, brk
        self._final_outcome_map = dict(final_outcome_map or {})
        return state

    def check_consistency(self) -> None:
        """A contained state is set; every outcome that can end the iterator (break outcomes and
        the exhausted outcome, after final_outcome_map) is a container outcome."""
        if self._state is None:
            raise InvalidStateError('Iterator has no contained state: call '
                                    'Iterator.set_contained_state inside "with iterator:"')
        finals = {self._final_outcome_map.get(o, o)
                  for o in self._break_outcomes + [self._exhausted_outcome]}
        missing = sorted(finals - set(self._outcomes))
        if missing:
            raise InvalidTransitionError(f'Iterator outcomes {missing} (break outcomes after '
                                         'final_outcome_map) are not container outcomes '
                                         f'{list(self._outcomes)}')

    # -- execution
    def execute(self, parent_ud=None):
        if self._state is None:
            raise InvalidStateError('Iterator has no contained state: call '
                                    'Iterator.set_contained_state inside "with iterator:"')
        self._is_running = True
        self._copy_input_keys(parent_ud, self.userdata)
        self.call_start_cbs()
        outcome = self._exhausted_outcome
        try:
            items = self._items() if callable(self._items) else self._items
            for item in items:
                if is_shutdown():
                    smach.logwarn('Iterator stopping: shutdown requested')
                    outcome = None
                    break
                smach.loginfo(f'Iterating {item} of {self._items}')
                self.userdata[self._items_label] = item
                if self._preempt_requested:
                    self._state.request_preempt()
                outcome = self._run_cycle()
                if outcome is None:  # the contained container stopped for shutdown
                    break
                if self._preempt_requested or outcome in self._break_outcomes:
                    self._preempt_requested = False
                    break
                self.call_transition_cbs()
            else:
                outcome = self._exhausted_outcome
        finally:
            self._is_running = False
        if outcome is None:  # shutdown
            return None
        outcome = self._final_outcome_map.get(outcome, outcome)
        if outcome not in self._outcomes:
            raise InvalidTransitionError(f"Iterator ends with outcome '{outcome}', which is not "
                                         f'one of its outcomes {list(self._outcomes)}')
        self._copy_output_keys(self.userdata, parent_ud)
        self.call_termination_cbs([self._state_label], outcome)
        return outcome

    def _run_cycle(self) -> str:
        try:
            outcome = self._state.execute(self.userdata)
        except InvalidUserCodeError:
            raise
        except Exception as exc:
            raise InvalidUserCodeError(
                f"Could not execute iterator state '{self._state_label}' of type "
                f"'{type(self._state).__name__}': " + traceback.format_exc()) from exc
        if outcome is None and is_shutdown():
            return None
        if outcome not in self._state.get_registered_outcomes():
            raise InvalidTransitionError(
                f"Iterator state '{self._state_label}' returned outcome '{outcome}', not one "
                f'of {list(self._state.get_registered_outcomes())}')
        return outcome

    def request_preempt(self) -> None:
        self._preempt_requested = True
        if self._is_running and self._state is not None:
            self._state.request_preempt()

    # -- container interface
    def get_children(self) -> dict[str, State]:
        return {self._state_label: self._state} if self._state is not None else {}

    def set_initial_state(self, initial_states, userdata=None) -> None:
        labels = list(initial_states or ())
        if len(labels) > 1:
            smach.logwarn('Attempting to set initial state to include more than one state, but '
                          'Iterator container can only have one initial state.')
        if labels and labels[0] != self._state_label:
            smach.logwarn(f"Attempting to set state '{labels[0]}' as initial state in Iterator "
                          f"container. The only available state is '{self._state_label}'.")
            raise KeyError(labels[0])
        if userdata is not None:
            self.userdata.update(userdata)

    def get_initial_states(self) -> list[str]:
        return [self._state_label]

    def get_active_states(self) -> list[str]:
        return [self._state_label] if self._is_running else []

    def get_internal_edges(self) -> list[tuple[str, str, str | None]]:
        edges = [(o, self._state_label, self._state_label) for o in self._loop_outcomes]
        for outcome in self._break_outcomes:
            final = self._final_outcome_map.get(outcome, outcome)
            edges.append((outcome, self._state_label, None if final == outcome else final))
        return edges
