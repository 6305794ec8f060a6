"""``State``: the unit a container runs; ``CBState``: a state made of one function.

A state declares, before it runs, its outcomes and the userdata keys it reads (input keys) and
writes (output keys; io keys are both). Containers check transitions against the outcomes and give
the state a view of their userdata limited to those keys (see ``user_data.Remapper``).

Preemption is cooperative: ``request_preempt()`` only raises a flag. A long-running ``execute``
polls ``preempt_requested()`` and, when True, calls ``service_preempt()`` (lowering the flag, which
tells the container the request was honoured) and returns, usually ``'preempted'``.
``recall_preempt()`` withdraws a request that was not serviced.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable

from smach.exceptions import InvalidStateError
from smach.util import SmachInterface, _names, has_smach_interface


def _merge(current: tuple[str, ...], more: Iterable[str] | None) -> tuple[str, ...]:
    return tuple(dict.fromkeys(current + _names(more)))


class State(SmachInterface):
    """Base class of SMACH states: override ``execute(userdata) -> outcome``."""

    def __init__(self, outcomes=(), input_keys=(), output_keys=(), io_keys=()):
        io = _names(io_keys)
        self._outcomes = _merge((), outcomes)
        self._input_keys = _merge(_names(input_keys), io)
        self._output_keys = _merge(_names(output_keys), io)
        self._preempt_requested = False

    def execute(self, ud) -> str:
        """Run the state on the container's userdata view ``ud``; return one outcome."""
        raise NotImplementedError(f'{type(self).__name__}.execute(ud) is not implemented')

    # -- interface declaration
    def register_outcomes(self, new_outcomes) -> None:
        self._outcomes = _merge(self._outcomes, new_outcomes)

    def register_input_keys(self, keys) -> None:
        self._input_keys = _merge(self._input_keys, keys)

    def register_output_keys(self, keys) -> None:
        self._output_keys = _merge(self._output_keys, keys)

    def register_io_keys(self, keys) -> None:
        self.register_input_keys(keys)
        self.register_output_keys(keys)

    # -- preemption
    def request_preempt(self) -> None:
        """Ask the state to stop as soon as it can."""
        self._preempt_requested = True

    def service_preempt(self) -> None:
        """Acknowledge the request: the state is stopping because of it."""
        self._preempt_requested = False

    def recall_preempt(self) -> None:
        """Withdraw a request that the state did not service."""
        self._preempt_requested = False

    def preempt_requested(self) -> bool:
        return self._preempt_requested


class CBState(State):
    """A state that calls ``cb(ud, *cb_args, **cb_kwargs)`` and returns its outcome.

    If ``cb`` carries a ``cb_interface``, its outcomes and keys are added to the ones given here.
    """

    def __init__(self, cb: Callable, cb_args=(), cb_kwargs=None, outcomes=(), input_keys=(),
                 output_keys=(), io_keys=()):
        super().__init__(outcomes, input_keys, output_keys, io_keys)
        if not callable(cb):
            raise InvalidStateError(f'CBState callback {cb!r} is not callable')
        self._cb = cb
        self._cb_args = tuple(cb_args)
        self._cb_kwargs = dict(cb_kwargs or {})
        if has_smach_interface(cb):
            self.register_outcomes(cb.get_registered_outcomes())
            self.register_input_keys(cb.get_registered_input_keys())
            self.register_output_keys(cb.get_registered_output_keys())

    def execute(self, ud) -> str:
        return self._cb(ud, *self._cb_args, **self._cb_kwargs)
