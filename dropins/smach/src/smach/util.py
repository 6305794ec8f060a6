"""The injected shutdown check, and ``cb_interface``: the SMACH interface of a callback.

``is_shutdown()`` is what containers ask between states and while waiting; it returns False until
``set_shutdown_check(fn)`` installs a middleware's check (smach_ros installs rospy.is_shutdown).

``@cb_interface(outcomes=..., input_keys=..., output_keys=..., io_keys=...)`` attaches outcomes
and userdata keys to a callback; a state that takes the callback (CBState, and smach_ros's
callback-taking states) adds them to its own interface.
"""
from __future__ import annotations

import functools
from collections.abc import Callable, Iterable


class _ShutdownCheck:
    """The shutdown check in use (replaced by ``set_shutdown_check``)."""

    check: Callable[[], bool] = staticmethod(lambda: False)


def is_shutdown() -> bool:
    """True when the middleware is shutting down (containers stop between states)."""
    return bool(_ShutdownCheck.check())


def set_shutdown_check(cb: Callable[[], bool]) -> None:
    """Install the callable that ``is_shutdown`` asks (smach_ros: rospy.is_shutdown)."""
    if not callable(cb):
        raise TypeError(f'set_shutdown_check: {cb!r} is not callable')
    _ShutdownCheck.check = staticmethod(cb)


def has_smach_interface(obj) -> bool:
    """True if ``obj`` declares outcomes and userdata keys the way a State does."""
    return all(hasattr(obj, name) for name in (
        'get_registered_input_keys', 'get_registered_output_keys', 'get_registered_outcomes'))


def _names(values: Iterable[str] | None) -> tuple[str, ...]:
    """A tuple of names from a list, tuple or set (a lone string is one name, not letters)."""
    if values is None:
        return ()
    if isinstance(values, str):
        return (values,)
    return tuple(values)


class SmachInterface:
    """Outcomes and userdata keys, declared the way a State declares them."""

    _outcomes: tuple[str, ...] = ()
    _input_keys: tuple[str, ...] = ()
    _output_keys: tuple[str, ...] = ()

    def get_registered_outcomes(self) -> tuple[str, ...]:
        return self._outcomes

    def get_registered_input_keys(self) -> tuple[str, ...]:
        return self._input_keys

    def get_registered_output_keys(self) -> tuple[str, ...]:
        return self._output_keys


class CBInterface(SmachInterface):
    """A callback with a SMACH interface: call it as the function; ask it for its outcomes and
    userdata keys like a State (io_keys count as input and output keys)."""

    def __init__(self, cb: Callable, outcomes=None, input_keys=None, output_keys=None,
                 io_keys=None):
        io = _names(io_keys)
        self._cb = cb
        self._outcomes = tuple(dict.fromkeys(_names(outcomes)))
        self._input_keys = tuple(dict.fromkeys(_names(input_keys) + io))
        self._output_keys = tuple(dict.fromkeys(_names(output_keys) + io))
        functools.update_wrapper(self, cb)

    def __call__(self, *args, **kwargs):
        return self._cb(*args, **kwargs)

    def __get__(self, obj, objtype=None):
        """Decorating a method gives bound callbacks with the same interface."""
        if obj is None:
            return self
        return CBInterface(self._cb.__get__(obj, objtype), self._outcomes, self._input_keys,
                           self._output_keys)


class cb_interface:  # lower case: smach's name
    """Decorator: ``@smach.cb_interface(outcomes=['done'], input_keys=['x'])``."""

    def __init__(self, outcomes=None, input_keys=None, output_keys=None, io_keys=None):
        self._spec = (outcomes, input_keys, output_keys, io_keys)

    def __call__(self, cb: Callable) -> CBInterface:
        return CBInterface(cb, *self._spec)
