"""``Sequence``: a StateMachine whose states run in the order they are added.

``Sequence(outcomes, connector_outcome)``: each ``Sequence.add(label, state, transitions=None,
remapping=None)`` connects the previous state's ``connector_outcome`` to the new state, unless
the previous state's own transitions already map that outcome. The last state's connector outcome
falls through to the container outcome of that name, as any unmapped outcome does.
"""
from __future__ import annotations

import smach
from smach.state import State
from smach.state_machine import StateMachine


class Sequence(StateMachine):
    """States executed one after the other along ``connector_outcome``."""

    def __init__(self, outcomes, connector_outcome: str, input_keys=(), output_keys=()):
        super().__init__(outcomes, input_keys, output_keys)
        self._connector_outcome = connector_outcome
        self._last_added_seq_label: str | None = None

    @staticmethod
    def add(label: str, state: State, transitions=None, remapping=None) -> State:
        self = Sequence._currently_opened_container()
        added = self._add_state(label, state, transitions, remapping)
        previous = self._last_added_seq_label
        if previous is not None:
            trans = self._transitions[previous]
            if self._connector_outcome not in trans:
                smach.logerr(f"Sequence: state '{previous}' has no outcome "
                             f"'{self._connector_outcome}' to connect to '{label}'")
            elif trans[self._connector_outcome] is None:
                trans[self._connector_outcome] = label
        self._last_added_seq_label = label
        return added
