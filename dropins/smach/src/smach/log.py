"""smach's logging: four default loggers that print, and ``set_loggers`` to replace them.

The loggers in use are the package's attributes ``smach.loginfo``, ``smach.logwarn``,
``smach.logdebug`` and ``smach.logerr``; smach's own code looks them up there each time it logs,
so ``set_loggers(info, warn, debug, error)`` and a plain ``smach.loginfo = f`` both take effect at
once (smach_ros points them at rospy's loggers). ``set_loggers`` stores what it is given, as
smach does: ``set_loggers(smach.loginfo, ...)`` keeps the current ones, and a logger that is not
callable (``None``) makes the next message of that level raise TypeError where it is logged.

The defaults, here in ``smach.log``, print each message on stdout with smach's prefixes::

    [  INFO ] : State machine starting in initial state 'FOO' with userdata: ...
    [  WARN ] : ...
    [ DEBUG ] : ...
    [ ERROR ] : ...
"""
from __future__ import annotations

import smach


def loginfo(msg) -> None:
    print('[  INFO ] : ' + str(msg))


def logwarn(msg) -> None:
    print('[  WARN ] : ' + str(msg))


def logdebug(msg) -> None:
    print('[ DEBUG ] : ' + str(msg))


def logerr(msg) -> None:
    print('[ ERROR ] : ' + str(msg))


def set_loggers(info, warn, debug, error) -> None:
    """Send smach's messages to these callables (each takes one message string), in smach's
    order: info, warn, debug, error."""
    smach.loginfo, smach.logwarn, smach.logdebug, smach.logerr = info, warn, debug, error


class _InUse:
    """The loggers in use, read from the package (``_Loggers.info`` is ``smach.loginfo``): what
    a test saves before ``set_loggers`` and gives back to it afterwards."""

    info = property(lambda self: smach.loginfo)
    warn = property(lambda self: smach.logwarn)
    debug = property(lambda self: smach.logdebug)
    error = property(lambda self: smach.logerr)


_Loggers = _InUse()
