"""Node start-up, the one way every node of the workspace begins (a ROS adapter: uses rospy).

``run(name, ParamsClass, make)`` is a node's whole ``main``: ``rospy.init_node``, the ``~``
parameters read into the frozen dataclass and validated (:func:`read_params`), the node object
built by ``make(params)``, then its ``run()`` method if it has one, else ``rospy.spin()``. A bad
parameter, or a ``ValueError`` from ``make`` (an unreadable world, map or waypoint file), is
logged with ``rospy.logfatal`` naming the node and the cause, and the process exits with 1.
"""
from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable

import rospy

from omni_common.params import from_mapping


def read_params(cls, aliases: dict | None = None, namespace: str = '~'):
    """Build ``cls`` (a parameter dataclass) from the ``~<field>`` parameters and validate it.

    A parameter not on the server takes the field's default; a field without a default is
    required. ``aliases`` maps legacy names to fields. On a bad value it logs the error with
    rospy.logfatal and exits with status 1.
    """
    names = [f.name for f in dataclasses.fields(cls)] + list(aliases or ())
    values = {n: rospy.get_param(namespace + n) for n in names if rospy.has_param(namespace + n)}
    try:
        params = from_mapping(cls, values, aliases)
        params.validate()
    except ValueError as err:
        rospy.logfatal('%s: bad parameter: %s', rospy.get_name(), err)
        sys.exit(1)
    return params


def fatal(message: str, status: int = 1):
    """Log ``message`` as fatal (prefixed with the node's name), shut down and exit."""
    rospy.logfatal('%s: %s', rospy.get_name(), message)
    rospy.signal_shutdown(message)
    sys.exit(status)


def run(name: str, params_cls, make: Callable, *, anonymous: bool = False,
        errors: tuple = (ValueError,)) -> int:
    """Start node ``name``: init, read and validate ``params_cls``, build, run or spin.

    ``make(params)`` builds the node; an exception of ``errors`` raised there ends the node with
    a fatal log line and exit status 1. ``params_cls`` None: the node has no parameters.
    """
    rospy.init_node(name, anonymous=anonymous)
    params = read_params(params_cls) if params_cls is not None else None
    try:
        node = make(params)
    except errors as err:
        fatal(str(err))
    runner = getattr(node, 'run', None)
    if callable(runner):
        runner()
    else:
        rospy.spin()
    return 0
