"""The exceptions smach raises, under smach's names.

- ``InvalidStateError``: a state or container is specified wrongly (a label used twice, an object
  that is not a state, a construction method called with no container of that type open, a
  Concurrence without an outcome policy, a concurrent child that raised).
- ``InvalidTransitionError``: a transition names an outcome the state does not declare, targets
  neither a state nor a container outcome, or a state returned an outcome it did not declare;
  ``check_consistency`` raises it with every problem it found.
- ``InvalidUserCodeError``: user code failed while a container ran it (a state's ``execute``
  raised, or read a userdata key it did not declare as input).
- ``InvalidConstructionError``: a container method that needs the container open was called on a
  closed one.

All four derive from ``SmachError`` (not in smach; catch the four by name to stay portable).
"""


class SmachError(Exception):
    """Base class of this package's exceptions."""


class InvalidStateError(SmachError):
    """A state or container specification is invalid."""


class InvalidTransitionError(SmachError):
    """A transition or an outcome is invalid."""


class InvalidUserCodeError(SmachError):
    """User code run by a container failed."""


class InvalidConstructionError(SmachError):
    """A container was modified while it was not open for construction."""
