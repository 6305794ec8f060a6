"""A dynamic_reconfigure server for a node's frozen parameter dataclass (a ROS adapter).

``ReconfigureServer(spec, params, on_change, namespace)`` serves the generated definition
``spec.module`` (``scripts/gen_reconfigure.py``, run by ``make setup``) with
dynamic_reconfigure's own Python server: topics ``<ns>/parameter_descriptions`` and
``<ns>/parameter_updates``, service ``<ns>/set_parameters``, so ``dynparam``, rqt_reconfigure and
``dynamic_reconfigure.client`` work as with ROS's nodes. The server starts from the node's
current parameters (not the .cfg defaults, which would undo names read through aliases). A
request becomes a new frozen instance, validated: ``on_change(new)`` is called with it (the node
swaps it in at its next cycle); a bad value is refused with a warning naming the parameter and its
range, and the configuration stays as it was. ``restore_defaults`` brings back the start-up one.
"""
from __future__ import annotations

import importlib
import threading
from collections.abc import Callable

import rospy

from .reconfigure import RESTORE, ReconfigureSpec


def load_definition(spec: ReconfigureSpec):
    """The generated ``<package>.cfg.<Name>Config`` module; ValueError when it is missing."""
    try:
        return importlib.import_module(spec.module)
    except ImportError as err:
        raise ValueError(f"dynamic_reconfigure definition {spec.module} not found ({err}): "
                         "run `make setup`, which generates it") from None


def _server_class():
    from dynamic_reconfigure.server import Server

    class NodeServer(Server):
        """dynamic_reconfigure's server, not reading the parameter server at start: the node
        read and validated its parameters already (a list where the .cfg has a string, as
        costmap_2d's footprint, would break the server's clamping), and the first callback
        reports them."""

        def _copy_from_parameter_server(self):
            pass

    return NodeServer


class ReconfigureServer:
    def __init__(self, spec: ReconfigureSpec, params, on_change: Callable,
                 namespace: str = "~"):
        self.spec = spec
        self.initial = self.current = params
        self.on_change = on_change
        self.lock = threading.Lock()
        self.namespace = namespace
        self._started = False
        # dynamic_reconfigure's server takes "" for the node's own namespace ("~" would be "~/")
        self.server = _server_class()(load_definition(spec), self._callback,
                                      "" if namespace == "~" else namespace)

    def _config(self, params, config: dict) -> dict:
        config.update(self.spec.values(params))
        if RESTORE in config:
            config[RESTORE] = False
        return config

    def _callback(self, config: dict, _level: int) -> dict:
        with self.lock:
            if not self._started:  # the server's first call: report the node's parameters
                self._started = True
                return self._config(self.current, config)
            try:
                new = self.spec.apply(self.current, config, self.initial)
            except ValueError as err:
                rospy.logwarn("%s: reconfigure of %s refused: %s", rospy.get_name(),
                              self.namespace, err)
                return self._config(self.current, config)
            if new != self.current:
                changed = self.spec.changes(self.current, self.spec.values(new))
                rospy.loginfo("%s: reconfigured %s: %s", rospy.get_name(), self.namespace,
                              ", ".join(f"{k}={v!r}" for k, v in changed.items()))
                self.current = new
                self.on_change(new)
            return self._config(new, config)
