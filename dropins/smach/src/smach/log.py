"""smach's logging functions and the way to redirect them (``set_loggers``).

smach has no logging of its own: it calls ``smach.loginfo``, ``logwarn``, ``logdebug`` and
``logerr``, which a middleware replaces (smach_ros points them at rospy). By default they go to the
Python ``logging`` logger ``'smach'``.
"""
from __future__ import annotations

import logging
from collections.abc import Callable

_LOGGER = logging.getLogger('smach')


class _Loggers:
    """The four logging callables in use (one instance, replaced by ``set_loggers``)."""

    info: Callable[[str], None] = _LOGGER.info
    warn: Callable[[str], None] = _LOGGER.warning
    debug: Callable[[str], None] = _LOGGER.debug
    error: Callable[[str], None] = _LOGGER.error


def set_loggers(info: Callable, warn: Callable, debug: Callable, error: Callable) -> None:
    """Send smach's log messages to these callables (each takes one message string).

    The argument order is smach's: info, warn, debug, error.
    """
    for name, fn in (('info', info), ('warn', warn), ('debug', debug), ('error', error)):
        if not callable(fn):
            raise TypeError(f'set_loggers: {name} logger {fn!r} is not callable')
    _Loggers.info, _Loggers.warn, _Loggers.debug, _Loggers.error = info, warn, debug, error


def loginfo(msg) -> None:
    _Loggers.info(str(msg))


def logwarn(msg) -> None:
    _Loggers.warn(str(msg))


def logdebug(msg) -> None:
    _Loggers.debug(str(msg))


def logerr(msg) -> None:
    _Loggers.error(str(msg))
