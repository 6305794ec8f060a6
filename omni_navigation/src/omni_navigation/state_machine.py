"""A small SMACH-style state machine library (no ROS inside).

smach (executive_smach) is on neither Debian nor PyPI here, so this module keeps its concepts and
names for the waypoint mission of the report (chapter 5.3.5):

- ``State(outcomes, input_keys, output_keys, io_keys)`` with ``execute(userdata) -> outcome``;
  ``request_preempt`` / ``preempt_requested`` / ``service_preempt`` / ``recall_preempt``.
- ``UserData`` (attribute or item access) and ``Remapper``, the view a state gets of its
  container's userdata: only its declared keys, renamed through ``remapping``
  (state-local key -> container key).
- ``StateMachine(outcomes, input_keys, output_keys)``, itself a ``State`` (so machines nest), built
  with ``add(label, state, transitions, remapping=None)``, inside ``with sm:`` (checked at
  ``__exit__``) or followed by ``check_consistency()``; ``execute`` checks it too.
- Introspection: ``register_transition_cb(cb)``; ``cb(StatusEvent)`` is called when the machine
  starts, on every transition and when it terminates (active state, transition taken, userdata
  keys). A ROS adapter publishes these events (``navigation_sm_node`` does, as JSON).
- Logging and the shutdown check are injected: ``Loggers`` (four callables) and
  ``shutdown_check`` (a callable returning True when the process is shutting down).

Differences from smach, on purpose: ``add`` is an instance method (smach's static ``add`` needs a
module-level stack of open containers); an outcome with no transition, or one mapped to ``None``,
ends the container with the container outcome of the same name, which must exist (checked when
built, not at run time); the consistency check also rejects unused container outcomes and states
that cannot be reached from the initial state.
"""
from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

PREEMPTED = 'preempted'


class StateMachineError(Exception):
    """Base class of the errors of this module."""


class InvalidStateError(StateMachineError):
    """A state label or a state object is not usable (duplicate, unknown, not a State)."""


class InvalidTransitionError(StateMachineError):
    """A transition names an unknown outcome or an unknown target, or an outcome is unused."""


class InvalidUserCodeError(StateMachineError):
    """A state's execute() returned an undeclared outcome or used an undeclared userdata key."""


def _default_logger() -> logging.Logger:
    return logging.getLogger('omni_navigation.state_machine')


@dataclass(frozen=True)
class Loggers:
    """The logging callables of a container, each taking one message string."""

    debug: Callable[[str], None] = field(default_factory=lambda: _default_logger().debug)
    info: Callable[[str], None] = field(default_factory=lambda: _default_logger().info)
    warn: Callable[[str], None] = field(default_factory=lambda: _default_logger().warning)
    error: Callable[[str], None] = field(default_factory=lambda: _default_logger().error)


def _never_shutdown() -> bool:
    return False


class State:
    """One state: declares its outcomes and userdata keys; ``execute`` returns one outcome.

    ``io_keys`` are both input and output keys. A state that runs for long should poll
    ``preempt_requested()`` and, when True, call ``service_preempt()`` and return its
    ``'preempted'`` outcome (if it declared one).
    """

    def __init__(self, outcomes: Iterable[str] = (), input_keys: Iterable[str] = (),
                 output_keys: Iterable[str] = (), io_keys: Iterable[str] = ()):
        io = tuple(io_keys)
        self._outcomes = frozenset(outcomes)
        self._input_keys = frozenset(input_keys) | frozenset(io)
        self._output_keys = frozenset(output_keys) | frozenset(io)
        self._preempt_event = threading.Event()

    def execute(self, userdata) -> str:
        raise NotImplementedError(f'{type(self).__name__}.execute(userdata) is not implemented')

    def get_registered_outcomes(self) -> frozenset[str]:
        return self._outcomes

    def get_registered_input_keys(self) -> frozenset[str]:
        return self._input_keys

    def get_registered_output_keys(self) -> frozenset[str]:
        return self._output_keys

    def request_preempt(self) -> None:
        """Ask the state to stop as soon as it can (thread-safe)."""
        self._preempt_event.set()

    def preempt_requested(self) -> bool:
        return self._preempt_event.is_set()

    def service_preempt(self) -> None:
        """Acknowledge a preempt request (the state is stopping because of it)."""
        self._preempt_event.clear()

    def recall_preempt(self) -> None:
        """Withdraw a preempt request that was not serviced."""
        self._preempt_event.clear()


class UserData:
    """Key-value store shared by the states of a container (``ud.key`` or ``ud['key']``)."""

    def __init__(self, **initial):
        object.__setattr__(self, '_data', dict(initial))

    def keys(self) -> list[str]:
        return sorted(self._data)

    def __contains__(self, key: str) -> bool:
        return key in self._data

    def __getitem__(self, key: str):
        try:
            return self._data[key]
        except KeyError:
            raise KeyError(f"userdata has no key '{key}' (keys: {self.keys()})") from None

    def __setitem__(self, key: str, value) -> None:
        self._data[key] = value

    def __getattr__(self, key: str):
        if key.startswith('_'):
            raise AttributeError(key)
        try:
            return self[key]
        except KeyError as exc:
            raise AttributeError(str(exc)) from None

    def __setattr__(self, key: str, value) -> None:
        self[key] = value

    def update(self, other: Mapping) -> None:
        self._data.update(other)


class Remapper:
    """A state's view of a container's userdata: declared keys only, renamed by ``remapping``.

    ``remapping`` maps the state's own key names to the container's key names; a key not in it
    keeps its name.
    """

    def __init__(self, ud: UserData, input_keys: Iterable[str], output_keys: Iterable[str],
                 remapping: Mapping[str, str] | None = None, owner: str = 'state'):
        object.__setattr__(self, '_ud', ud)
        object.__setattr__(self, '_in', frozenset(input_keys))
        object.__setattr__(self, '_out', frozenset(output_keys))
        object.__setattr__(self, '_map', dict(remapping or {}))
        object.__setattr__(self, '_owner', owner)

    def _outer(self, key: str) -> str:
        return self._map.get(key, key)

    def keys(self) -> list[str]:
        return sorted(k for k in self._in if self._outer(k) in self._ud)

    def __contains__(self, key: str) -> bool:
        return key in self._in and self._outer(key) in self._ud

    def __getitem__(self, key: str):
        if key not in self._in:
            raise InvalidUserCodeError(
                f"{self._owner} reads userdata key '{key}' but declared as input only "
                f"{sorted(self._in)}")
        return self._ud[self._outer(key)]

    def __setitem__(self, key: str, value) -> None:
        if key not in self._out:
            raise InvalidUserCodeError(
                f"{self._owner} writes userdata key '{key}' but declared as output only "
                f"{sorted(self._out)}")
        self._ud[self._outer(key)] = value

    def __getattr__(self, key: str):
        if key.startswith('_'):
            raise AttributeError(key)
        return self[key]

    def __setattr__(self, key: str, value) -> None:
        self[key] = value


@dataclass(frozen=True)
class StatusEvent:
    """What an introspection callback receives.

    kind: 'start' (container entered), 'transition' (a state returned and the next one is chosen)
    or 'terminate' (the container returned ``container_outcome``). ``path`` is the container's
    path, e.g. 'SM_ROOT' or 'SM_ROOT/CHILD'; ``active_state`` is the state now running (None after
    termination); ``previous_state``/``outcome``/``target`` describe the transition taken.
    """

    kind: str
    path: str
    active_state: str | None
    previous_state: str | None
    outcome: str | None
    target: str | None
    container_outcome: str | None
    userdata_keys: tuple[str, ...]
    states: tuple[str, ...]
    outcomes: tuple[str, ...]

    def as_dict(self) -> dict:
        return {'kind': self.kind, 'path': self.path, 'active_state': self.active_state,
                'previous_state': self.previous_state, 'outcome': self.outcome,
                'target': self.target, 'container_outcome': self.container_outcome,
                'userdata_keys': list(self.userdata_keys), 'states': list(self.states),
                'outcomes': list(self.outcomes)}


@dataclass(frozen=True)
class _Entry:
    state: State
    transitions: dict[str, str]
    remapping: dict[str, str]


class StateMachine(State):
    """A finite state machine container; also a State, so it can be added to another machine.

    Args:
        outcomes: the container's outcomes; the machine ends when a transition targets one.
        input_keys / output_keys: container userdata copied from / to the parent's userdata.
        name: path used in introspection events of a root machine ('SM_ROOT' like smach_ros).
        loggers: injected logging callables.
        shutdown_check: injected callable; when it returns True the machine stops between states
            and forwards a preempt to the running state.
    """

    def __init__(self, outcomes: Iterable[str], input_keys: Iterable[str] = (),
                 output_keys: Iterable[str] = (), name: str = 'SM_ROOT',
                 loggers: Loggers | None = None,
                 shutdown_check: Callable[[], bool] = _never_shutdown):
        super().__init__(outcomes, input_keys, output_keys)
        if not self._outcomes:
            raise InvalidStateError(f'state machine {name}: give at least one container outcome')
        self.userdata = UserData()
        self._path = name
        self._entries: dict[str, _Entry] = {}
        self._initial: str | None = None
        self._log = loggers or Loggers()
        self._is_shutdown = shutdown_check
        self._callbacks: list[Callable[[StatusEvent], None]] = []
        self._parent: StateMachine | None = None
        self._lock = threading.Lock()
        self._active: str | None = None
        self._checked = False

    # ---- construction -------------------------------------------------------------------
    def __enter__(self) -> StateMachine:
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc_type is None:
            self.check_consistency()
        return False

    def add(self, label: str, state: State, transitions: Mapping[str, str | None] | None = None,
            remapping: Mapping[str, str] | None = None) -> StateMachine:
        """Add ``state`` under ``label``; ``transitions`` maps its outcomes to labels or
        container outcomes; ``remapping`` maps its userdata keys to container keys."""
        if not isinstance(state, State):
            raise InvalidStateError(f"state '{label}' is a {type(state).__name__}, not a State")
        if not label or label in self._entries:
            raise InvalidStateError(f"state label '{label}' is empty or already used in "
                                    f"{self._path}")
        if label in self._outcomes:
            raise InvalidStateError(f"state label '{label}' is also an outcome of {self._path}")
        trans = {o: t for o, t in (transitions or {}).items() if t is not None}
        self._entries[label] = _Entry(state, trans, dict(remapping or {}))
        if self._initial is None:
            self._initial = label
        if isinstance(state, StateMachine):
            state._parent = self
            state._path = f'{self._path}/{label}'
        self._checked = False
        return self

    def set_initial_state(self, label: str) -> None:
        self._initial = label
        self._checked = False

    def register_transition_cb(self, cb: Callable[[StatusEvent], None]) -> None:
        """Introspection hook, called with a StatusEvent on start, transitions and termination
        of this machine and of the machines nested in it."""
        self._callbacks.append(cb)

    # ---- consistency --------------------------------------------------------------------
    def _target_of(self, entry: _Entry, outcome: str) -> str | None:
        if outcome in entry.transitions:
            return entry.transitions[outcome]
        return outcome if outcome in self._outcomes else None

    def check_consistency(self) -> None:
        """Raise InvalidStateError / InvalidTransitionError naming the first problem found."""
        p = self._path
        if not self._entries:
            raise InvalidStateError(f'state machine {p} has no states')
        if self._initial not in self._entries:
            raise InvalidStateError(f"initial state '{self._initial}' of {p} is not a state; "
                                    f'states: {sorted(self._entries)}')
        used: set[str] = set()
        for label, entry in self._entries.items():
            declared = entry.state.get_registered_outcomes()
            for outcome, target in entry.transitions.items():
                if outcome not in declared:
                    raise InvalidTransitionError(
                        f"{p}/{label}: transition from unknown outcome '{outcome}'; "
                        f'the state declares {sorted(declared)}')
                if target not in self._entries and target not in self._outcomes:
                    raise InvalidTransitionError(
                        f"{p}/{label}: outcome '{outcome}' goes to unknown target '{target}'; "
                        f'states {sorted(self._entries)}, container outcomes '
                        f'{sorted(self._outcomes)}')
            for outcome in declared:
                target = self._target_of(entry, outcome)
                if target is None:
                    raise InvalidTransitionError(
                        f"{p}/{label}: outcome '{outcome}' has no transition and is not a "
                        f'container outcome ({sorted(self._outcomes)})')
                used.add(target)
            self._check_keys(label, entry)
        unused = self._outcomes - used
        if unused:
            raise InvalidTransitionError(f'{p}: container outcomes {sorted(unused)} are never '
                                         'reached by any transition')
        unreachable = set(self._entries) - self._reachable()
        if unreachable:
            raise InvalidStateError(f'{p}: states {sorted(unreachable)} cannot be reached from '
                                    f"the initial state '{self._initial}'")
        self._checked = True

    def _check_keys(self, label: str, entry: _Entry) -> None:
        available = set(self._input_keys) | set(self.userdata.keys())
        for other in self._entries.values():
            available |= {other.remapping.get(k, k)
                          for k in other.state.get_registered_output_keys()}
        for key in entry.state.get_registered_input_keys():
            outer = entry.remapping.get(key, key)
            if outer not in available:
                raise InvalidStateError(
                    f"{self._path}/{label}: input key '{key}' (container key '{outer}') is "
                    'neither a container input key nor written by any state')

    def _reachable(self) -> set[str]:
        seen, todo = set(), [self._initial]
        while todo:
            label = todo.pop()
            if label in seen or label not in self._entries:
                continue
            seen.add(label)
            entry = self._entries[label]
            todo.extend(self._target_of(entry, o) for o in entry.state.get_registered_outcomes())
        return seen

    # ---- execution ----------------------------------------------------------------------
    def get_active_states(self) -> list[str]:
        with self._lock:
            return [self._active] if self._active else []

    def is_running(self) -> bool:
        with self._lock:
            return self._active is not None

    def get_children(self) -> dict[str, State]:
        return {label: e.state for label, e in self._entries.items()}

    def request_preempt(self) -> None:
        """Preempt the machine: forwarded to the active state now and to any state it starts."""
        super().request_preempt()
        with self._lock:
            active = self._entries[self._active].state if self._active else None
        if active is not None:
            active.request_preempt()

    def execute(self, parent_ud=None) -> str | None:
        """Run from the initial state until a container outcome; None only on shutdown when
        the machine has no 'preempted' outcome."""
        if not self._checked:
            self.check_consistency()
        if parent_ud is not None:
            for key in self._input_keys:
                if key in parent_ud:
                    self.userdata[key] = parent_ud[key]
        label = self._initial
        self._set_active(label)
        self._emit('start', label, None, None, None, None)
        while True:
            prev = label
            outcome, target = self._run_state(label)
            if target in self._outcomes:
                return self._terminate(prev, outcome, target, parent_ud)
            if self._is_shutdown():
                self._log.warn(f'{self._path}: shutdown requested after {prev} returned '
                               f"'{outcome}'; stopping")
                final = PREEMPTED if PREEMPTED in self._outcomes else None
                return self._terminate(prev, outcome, final, parent_ud)
            label = target
            self._set_active(label)
            self._log.debug(f"{self._path}: {prev} --{outcome}--> {label}")
            self._emit('transition', label, prev, outcome, target, None)

    def _run_state(self, label: str) -> tuple[str, str]:
        entry = self._entries[label]
        if self.preempt_requested() or self._is_shutdown():
            entry.state.request_preempt()
        ud = Remapper(self.userdata, entry.state.get_registered_input_keys(),
                      entry.state.get_registered_output_keys(), entry.remapping,
                      owner=f'{self._path}/{label}')
        outcome = entry.state.execute(ud)
        if outcome not in entry.state.get_registered_outcomes():
            raise InvalidUserCodeError(
                f"{self._path}/{label} returned outcome '{outcome}', not one of "
                f'{sorted(entry.state.get_registered_outcomes())}')
        return outcome, self._target_of(entry, outcome)

    def _terminate(self, prev: str, outcome: str, final: str | None, parent_ud) -> str | None:
        self._set_active(None)
        if self.preempt_requested():
            self.service_preempt()
            for entry in self._entries.values():
                entry.state.recall_preempt()
        if parent_ud is not None:
            for key in self._output_keys:
                if key in self.userdata:
                    parent_ud[key] = self.userdata[key]
        self._log.info(f"{self._path}: {prev} returned '{outcome}'; machine ends with "
                       f"'{final}'")
        self._emit('terminate', None, prev, outcome, final, final)
        return final

    def _set_active(self, label: str | None) -> None:
        with self._lock:
            self._active = label

    def _emit(self, kind, active, prev, outcome, target, container_outcome) -> None:
        event = StatusEvent(kind, self._path, active, prev, outcome, target, container_outcome,
                            tuple(self.userdata.keys()), tuple(self._entries),
                            tuple(sorted(self._outcomes)))
        self._dispatch(event)

    def _dispatch(self, event: StatusEvent) -> None:
        for cb in self._callbacks:
            try:
                cb(event)
            except Exception as exc:  # an observer must not break the machine
                self._log.error(f'{self._path}: introspection callback failed: {exc!r}')
        if self._parent is not None:
            self._parent._dispatch(event)
