"""``Container``: what StateMachine, Concurrence and Iterator share.

A container is a State holding child states and its own ``userdata``. It is built inside
``with container:`` where the containers' static construction methods (``StateMachine.add``,
``Concurrence.add``, ``Iterator.set_contained_state``) find it: opening pushes it on a stack of
open containers (one stack per thread), closing pops it and runs ``check_consistency()``, logging
what it finds (smach does not raise at the end of a ``with`` block: states can still be added in
a later one). ``execute`` checks again and raises.

When it runs, a container copies its input keys from the parent's userdata into its own, and its
output keys back at the end. Callbacks, with smach's signatures (``cb_args`` appended):

- start: ``cb(userdata, initial_states, *cb_args)`` when the container is entered;
- transition: ``cb(userdata, active_states, *cb_args)`` when its active states change;
- termination: ``cb(userdata, terminal_states, container_outcome, *cb_args)`` when it ends.

An exception in a callback is logged and does not stop the container.

``pickle.dumps(container)`` and ``copy.deepcopy(container)`` work (as in smach since 2.5.1): the
locks and conditions listed in ``_SYNC`` are left out and made anew in the copy.
"""
from __future__ import annotations

import contextlib
import threading
import traceback
from collections.abc import Callable

import smach
from smach.exceptions import InvalidConstructionError, InvalidStateError, InvalidTransitionError
from smach.state import State
from smach.user_data import UserData
from smach.util import has_smach_interface


class _OpenContainers(threading.local):
    """The containers open for construction in this thread, innermost last."""

    def __init__(self):
        self.stack: list[Container] = []


_OPEN = _OpenContainers()


class Container(State):
    """Base class of SMACH containers."""

    #: attribute -> factory of the locks and conditions a container keeps: they are left out
    #: when it is pickled or deep-copied, and made anew in the copy
    _SYNC: dict[str, Callable[[], object]] = {}

    def __init__(self, outcomes=(), input_keys=(), output_keys=()):
        super().__init__(outcomes, input_keys, output_keys)
        self.userdata = UserData()
        self._start_cbs: list[tuple[Callable, tuple]] = []
        self._transition_cbs: list[tuple[Callable, tuple]] = []
        self._termination_cbs: list[tuple[Callable, tuple]] = []
        self._make_sync()

    # -- copying (pickle, copy.deepcopy)
    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k not in self._SYNC}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._make_sync()

    def _make_sync(self) -> None:
        for name, make in self._SYNC.items():
            setattr(self, name, make())

    # -- the interface each container implements
    def get_children(self) -> dict[str, State]:
        raise NotImplementedError

    def __getitem__(self, label: str) -> State:
        children = self.get_children()
        if label not in children:
            smach.logerr(f"Attempting to get state '{label}' from {type(self).__name__} container. "
                         f'The only available states are: {list(children)}')
            raise KeyError(label)
        return children[label]

    def set_initial_state(self, initial_states, userdata=None) -> None:
        raise NotImplementedError

    def get_initial_states(self) -> list[str]:
        raise NotImplementedError

    def get_active_states(self) -> list[str]:
        raise NotImplementedError

    def get_internal_edges(self) -> list[tuple[str, str, str | None]]:
        """(outcome, from_label, to_label) of every edge inside the container; to_label None
        means the outcome falls through to the container outcome of the same name."""
        raise NotImplementedError

    def check_consistency(self) -> None:
        raise NotImplementedError

    # -- userdata passing
    def _copy_input_keys(self, parent_ud, ud) -> None:
        self._copy_keys(self.get_registered_input_keys(), parent_ud, ud, 'input')

    def _copy_output_keys(self, ud, parent_ud) -> None:
        self._copy_keys(self.get_registered_output_keys(), ud, parent_ud, 'output')

    @staticmethod
    def _copy_keys(keys, src, dst, kind: str) -> None:
        if src is None or dst is None:
            return
        for key in keys:
            if key in src:
                dst[key] = src[key]
            else:
                smach.logwarn(f"Attempting to copy {kind} key '{key}', but this key does not "
                              'exist.')

    def _check_child(self, label, state, unique: bool = True) -> None:
        """InvalidStateError unless ``label`` is a new non-empty string and ``state`` has the
        State interface."""
        if not isinstance(label, str) or not label:
            raise InvalidStateError(f'State label {label!r} must be a non-empty string')
        if unique and label in self.get_children():
            raise InvalidStateError(f"Attempting to add state with label '{label}' to "
                                    f'{type(self).__name__}, but this label is already being '
                                    'used.')
        if not has_smach_interface(state) or not callable(getattr(state, 'execute', None)):
            raise InvalidStateError(f"State '{label}' is a {type(state).__name__}, which does "
                                    'not implement the smach.State interface')

    # -- callbacks
    def register_start_cb(self, start_cb: Callable, cb_args=()) -> None:
        self._start_cbs.append((start_cb, tuple(cb_args)))

    def register_transition_cb(self, transition_cb: Callable, cb_args=()) -> None:
        self._transition_cbs.append((transition_cb, tuple(cb_args)))

    def register_termination_cb(self, termination_cb: Callable, cb_args=()) -> None:
        self._termination_cbs.append((termination_cb, tuple(cb_args)))

    def _call_each(self, kind: str, cbs, *args) -> None:
        for cb, extra in list(cbs):
            try:
                cb(self.userdata, *args, *extra)
            except Exception:  # a callback must not break the container
                smach.logerr(f'Could not execute {kind} callback: {traceback.format_exc()}')

    def call_start_cbs(self) -> None:
        self._call_each('start', self._start_cbs, self.get_initial_states())

    def call_transition_cbs(self) -> None:
        self._call_each('transition', self._transition_cbs, self.get_active_states())

    def call_termination_cbs(self, terminal_states, outcome) -> None:
        self._call_each('termination', self._termination_cbs, list(terminal_states), outcome)

    # -- construction
    def __enter__(self):
        return self.open()

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc_type is None:
            self.close()
        else:
            if self.is_opened():
                _OPEN.stack.pop()
            if not issubclass(exc_type, (InvalidStateError, InvalidTransitionError)):
                smach.logerr('Error raised during SMACH container construction: \n'
                             + ''.join(traceback.format_exception(exc_type, exc, tb)))
        return False

    @contextlib.contextmanager
    def opened(self, **kwargs):
        """``with container.opened():`` is ``with container:``."""
        self.open()
        try:
            yield self
        finally:
            self.close()

    def open(self):
        """Make this the container that the static construction methods add to."""
        _OPEN.stack.append(self)
        return self

    def close(self) -> None:
        """Stop construction and check the container (problems are logged, not raised)."""
        self._pop()
        try:
            self.check_consistency()
        except (InvalidStateError, InvalidTransitionError) as exc:
            smach.logerr(f'Container consistency check failed: {exc}')

    def _pop(self) -> None:
        if not _OPEN.stack or _OPEN.stack[-1] is not self:
            raise InvalidStateError('Attempting to close a container that is not currently '
                                    'open.')
        _OPEN.stack.pop()

    def is_opened(self) -> bool:
        return bool(_OPEN.stack) and _OPEN.stack[-1] is self

    def assert_opened(self, msg: str = '') -> None:
        if not self.is_opened():
            raise InvalidConstructionError(msg or f'{type(self).__name__} is not open')

    @staticmethod
    def _any_containers_opened() -> bool:
        return bool(_OPEN.stack)

    @classmethod
    def _currently_opened_container(cls):
        """The innermost open container, which must be a ``cls`` (InvalidStateError if not)."""
        if not _OPEN.stack:
            raise InvalidStateError(
                f'Attempting to call a {cls.__name__} construction method, but no container is '
                f'opened: add states inside "with {cls.__name__.lower()}:".')
        current = _OPEN.stack[-1]
        if not isinstance(current, cls):
            raise InvalidStateError(
                f'Attempting to call a {cls.__name__} construction method without having '
                f'opened a {cls.__name__} (the open container is a {type(current).__name__}).')
        return current
