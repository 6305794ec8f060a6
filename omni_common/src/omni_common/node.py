"""Node start-up and shut-down, the one way every node of the workspace begins and ends (a ROS
adapter: uses rospy).

``run(name, ParamsClass, make)`` is a node's whole ``main``: :func:`init` (``rospy.init_node``
and the signal handlers), the ``~`` parameters read into the frozen dataclass and validated
(:func:`read_params`), the node object built by ``make(params)``, then its ``run()`` method if
it has one, else ``rospy.spin()``. Each parameter in the node's namespace that it does not read
is warned about once, by name. A bad parameter, or a ``ValueError`` from ``make`` (an
unreadable world, map or waypoint file), is logged with ``rospy.logfatal`` naming the node and
the cause, and the process exits with 1.

Shut-down: SIGINT and SIGTERM start rospy's shutdown (hooks run, loops polling
``rospy.is_shutdown()`` end) and the process is gone within :data:`EXIT_GRACE` seconds, whatever
it is doing: when the shutdown is not over by then (a thread that does not stop, a master that
is gone and does not answer), the process ends itself with ``os._exit``. Once a signal has started
the shutdown, the process also ends with ``os._exit`` as soon as rospy's shutdown is over and the
node's loop has returned, never through the interpreter's own finalisation: that runs after the
daemon threads are frozen, where nothing can cut a hang short. No traceback either way.
A callback that waits (``rospy.sleep``, a tf lookup with a timeout) or publishes while the node
shuts down gets rospy's ``ROSInterruptException`` or a closed topic's ``ROSException``:
:func:`quiet_at_shutdown` makes it return instead (rospy would log it as a "bad callback" with
its traceback, into the node's log file once ``rospy.is_shutdown()``).
"""
from __future__ import annotations

import functools
import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable

import rospy

from omni_common import sim_sleep_ros
from omni_common.param_groups import classes_of, fields_of, from_flat
from omni_common.params import names_of, unknown_parameters

EXIT_GRACE = 1.5  # [s] of wall time between SIGINT / SIGTERM and the end of the process
_stopping: dict = {}  # set by stop(): 'status' to exit with, 'thread' running rospy's shutdown,
#                       'until' (time.monotonic()) its grace ends


def init(name: str, anonymous: bool = False) -> None:
    """``rospy.init_node`` with this module's SIGINT / SIGTERM handling (see the module doc)."""
    rospy.init_node(name, anonymous=anonymous, disable_signals=True)
    install_signal_handlers()
    quiet_shutdown_races()
    sim_sleep_ros.install()  # each sleeping thread woken at its deadline, not at every /clock


class _ShutdownRaceFilter(logging.Filter):
    """Drops rospy's 'bad callback' errors raised while the node shuts down (a callback that
    publishes on a topic the shutdown has just closed): nothing is lost, the node is ending.

    rospy logs these on ``rosout`` only until ``rospy.is_shutdown()``; after that (a wait that
    the shutdown interrupts, ``rospy.sleep`` raising ``ROSInterruptException``) it logs "during
    shutdown, bad callback" on ``rospy.topics``, into the node's log file, which this filter does
    not see: such callbacks are wrapped in :func:`quiet_at_shutdown`."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not (shutting_down() and str(record.msg).startswith("bad callback"))


def quiet_shutdown_races() -> None:
    """No tracebacks from callbacks and timers that publish while the shutdown closes topics."""
    logging.getLogger("rosout").addFilter(_ShutdownRaceFilter())
    default_hook = threading.excepthook

    def hook(args):
        if shutting_down() and issubclass(args.exc_type, rospy.ROSException):
            return
        default_hook(args)

    threading.excepthook = hook


def quiet_at_shutdown(callback: Callable) -> Callable:
    """``callback`` (a subscriber's, a timer's) returning None, not raising, when rospy raises
    ``ROSException`` (``ROSInterruptException`` from a wait, a publish on a closed topic) once the
    node shuts down; before that the exception is raised as ever."""
    @functools.wraps(callback)
    def wrapper(*args, **kwargs):
        try:
            return callback(*args, **kwargs)
        except rospy.ROSException:
            if not shutting_down():
                raise
            return None
    return wrapper


def install_signal_handlers(grace: float = EXIT_GRACE) -> None:
    stopping = threading.Event()

    def on_signal(signum, _frame):
        if stopping.is_set():
            return
        stopping.set()
        stop(signal.Signals(signum).name, grace, status=128 + signum)

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)


def stop(reason: str, grace: float = EXIT_GRACE, status: int = 0) -> None:
    """Start rospy's shutdown in the background; the process ends within ``grace`` seconds."""
    deadline = threading.Timer(grace, _exit_now, args=(status,))
    deadline.daemon = True
    deadline.start()
    shutdown = threading.Thread(target=rospy.signal_shutdown, args=(reason,), daemon=True)
    _stopping.update(status=status, thread=shutdown, until=time.monotonic() + grace)
    shutdown.start()


def shutting_down() -> bool:
    """True from the moment a shut-down starts (``rospy.is_shutdown()`` becomes True only once
    rospy's shutdown hooks, which close the topics, have run)."""
    return rospy.core.is_shutdown_requested()


def _exit_now(status: int) -> None:
    """End the process at once (the shutdown overran its grace time)."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)


def warn_unknown(schema: dict, namespace: str = '~', values: dict | None = None) -> list[str]:
    """Warn once, naming the node and the parameter, for each parameter in ``namespace`` that
    ``schema`` (see :func:`omni_common.params.unknown_parameters`) does not know: a typo or a
    parameter this node does not read, ignored. Returns the full names warned about."""
    if values is None:
        values = rospy.get_param(namespace, {})
    base = rospy.resolve_name(namespace).rstrip('/') + '/'
    warned = []
    for name, close in unknown_parameters(values if isinstance(values, dict) else {}, schema):
        hint = f' (did you mean {base}{close}?)' if close else ''
        rospy.logwarn('%s: unknown parameter %s%s ignored: this node does not read it%s',
                      rospy.get_name(), base, name, hint)
        warned.append(base + name)
    return warned


def read_params(cls, aliases: dict | None = None, namespace: str = '~', known=None):
    """Build ``cls`` (a parameter dataclass) from the ``~<field>`` parameters and validate it.

    ``cls`` may be a :class:`omni_common.param_groups.Groups` class: every field of every group
    is read flat, under its own name, from the one namespace.

    A parameter not on the server takes the field's default; a field without a default is
    required. ``aliases`` maps legacy names to fields. On a bad value it logs the error with
    rospy.logfatal and exits with status 1. Unless ``known`` is False, every other parameter in
    the namespace is warned about once (:func:`warn_unknown`); ``known`` names more accepted ones
    (names, or a schema dict with sub-namespaces).
    """
    if known is not False:
        extra = known if isinstance(known, dict) else {k: None for k in (known or ())}
        warn_unknown({**names_of(*classes_of(cls), aliases=aliases or ()), **extra}, namespace)
    names = list(fields_of(cls)) + list(aliases or ())
    values = {n: rospy.get_param(namespace + n) for n in names if rospy.has_param(namespace + n)}
    try:
        params = from_flat(cls, values, aliases)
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
        errors: tuple = (ValueError,), known=None) -> int:
    """Start node ``name``: init, read and validate ``params_cls``, build, run or spin.

    ``make(params)`` builds the node; an exception of ``errors`` raised there ends the node with
    a fatal log line and exit status 1. ``params_cls`` None: the node reads its parameters in
    ``make`` (and warns about unknown ones there). ``known``: as for :func:`read_params`.
    """
    init(name, anonymous)
    params = read_params(params_cls, known=known) if params_cls is not None else None
    try:
        node = make(params)
    except errors as err:
        fatal(str(err))
    except ConnectionError as err:  # the master went away while the node was being built
        if _stopping:
            _stopping['thread'].join(max(_stopping['until'] - time.monotonic(), 0.0))
            _exit_now(_stopping['status'])
        fatal(f'lost the ROS master while starting: {err}')
    runner = getattr(node, 'run', None)
    try:
        if callable(runner):
            runner()
        else:
            rospy.spin()
    except rospy.ROSInterruptException:
        pass
    except rospy.ROSException:
        if not shutting_down():
            raise  # a real error; at shut-down it is a publish to a topic already closed
    if _stopping:  # a signal ended it: end here once rospy's shutdown is over (module doc)
        _stopping['thread'].join(max(_stopping['until'] - time.monotonic(), 0.0))
        _exit_now(_stopping['status'])
    rospy.signal_shutdown('done')
    return 0
