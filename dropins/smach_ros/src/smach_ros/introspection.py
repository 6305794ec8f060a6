"""SMACH introspection on the smach_msgs topics (what smach_viewer and smach_graph read).

``IntrospectionServer(server_name, state, path)``; ``start()`` walks the machine from ``state``
(its path, e.g. ``'/SM_ROOT'``; a child container's path is ``path + '/' + label``) and, for
every container, publishes on ``<server_name>/smach/``:

- ``container_structure`` (smach_msgs/SmachContainerStructure): children, internal edges
  (outcome, from, to; ``'None'`` for an outcome that falls through), container outcomes;
- ``container_status`` (smach_msgs/SmachContainerStatus): initial and active states, the
  userdata (``local_data``: the userdata dictionary pickled with protocol 2 and base64-encoded,
  as smach_ros >= 2.5 and smach_viewer on Noetic expect; a value that cannot be pickled is sent
  as its repr) and ``info``: ``HEARTBEAT``, ``START``, ``TRANSITION: A --outcome--> B``,
  ``TERMINATED: A --outcome--> container_outcome`` or ``REMOTE_INIT``;

both every ``update_rate`` [s, wall time] (the heartbeat, 2 s as smach_ros), and the status also
whenever a container starts, changes state or ends (smach_ros publishes on transitions only). It
subscribes to ``<server_name>/smach/container_init`` (SmachContainerInitialStatusCmd) and applies
``set_initial_state`` to the container at ``path``. Unlike smach_ros, that userdata is unpickled
with an unpickler that only builds plain Python values and ROS messages, so a message on the
graph cannot run code in the server.

``IntrospectionClient().get_servers()`` lists the servers on the graph;
``set_initial_state(server, path, initial_states, initial_userdata, timeout)`` sends an init
command (and, with a timeout, waits until the server's status shows it).
"""
from __future__ import annotations

import base64
import collections
import io
import pickle
import threading

import _compat_pickle
import genpy
import rosgraph
import rospy
import rostopic
import smach
from smach_msgs.msg import (
    SmachContainerInitialStatusCmd,
    SmachContainerStatus,
    SmachContainerStructure,
)
from std_msgs.msg import Header

from smach_ros.util import seconds

STATUS_TOPIC = '/smach/container_status'
INIT_TOPIC = '/smach/container_init'
STRUCTURE_TOPIC = '/smach/container_structure'


# ---- userdata on the wire -------------------------------------------------------------------

def encode_userdata(data: dict) -> str:
    """A userdata dictionary as smach_msgs' ``local_data``: base64 of a protocol-2 pickle."""
    try:
        raw = pickle.dumps(dict(data), 2)
    except Exception:
        safe = {}
        for key, value in dict(data).items():
            try:
                pickle.dumps(value, 2)
                safe[key] = value
            except Exception:
                safe[key] = repr(value)
        raw = pickle.dumps(safe, 2)
    return base64.b64encode(raw).decode('ascii')


_SAFE_GLOBALS = {
    ('builtins', name) for name in ('dict', 'list', 'tuple', 'set', 'frozenset', 'str', 'bytes',
                                    'bytearray', 'int', 'float', 'complex', 'bool', 'range',
                                    'slice')
} | {('collections', 'OrderedDict'), ('collections', 'deque'), ('_codecs', 'encode')}


class _PlainUnpickler(pickle.Unpickler):
    """Builds only plain Python values, ROS messages and ROS times."""

    def find_class(self, module, name):
        if (module, name) in _compat_pickle.NAME_MAPPING:  # protocol 2 writes Python 2 names
            module, name = _compat_pickle.NAME_MAPPING[(module, name)]
        module = _compat_pickle.IMPORT_MAPPING.get(module, module)
        if (module, name) in _SAFE_GLOBALS:
            return super().find_class(module, name)
        ros = module.endswith('.msg') or '.msg._' in module or module in ('genpy.rostime',
                                                                          'rospy.rostime')
        cls = super().find_class(module, name) if ros else None
        if isinstance(cls, type) and issubclass(cls, (genpy.Message, genpy.rostime.TVal)):
            return cls
        raise pickle.UnpicklingError(f'userdata may only hold plain values and ROS messages, '
                                     f'not {module}.{name}')


def decode_userdata(text) -> dict:
    """``local_data`` back to a dictionary (base64 or, from old servers, raw pickle bytes)."""
    raw = text.encode('latin-1') if isinstance(text, str) else bytes(text)
    try:
        raw = base64.b64decode(raw, validate=True)
    except ValueError:
        pass  # not base64: a pre-2.5 server's raw pickle
    data = _PlainUnpickler(io.BytesIO(raw)).load() if raw else {}
    if not isinstance(data, dict):
        raise pickle.UnpicklingError(f'userdata must be a dictionary, got {type(data).__name__}')
    return data


# ---- the server -------------------------------------------------------------------------------

class _Publishers:
    """The three topics of one introspection server."""

    def __init__(self, server_name: str, on_init):
        self.structure = rospy.Publisher(server_name + STRUCTURE_TOPIC, SmachContainerStructure,
                                         queue_size=50)
        self.status = rospy.Publisher(server_name + STATUS_TOPIC, SmachContainerStatus,
                                      queue_size=50)
        self.init = rospy.Subscriber(server_name + INIT_TOPIC, SmachContainerInitialStatusCmd,
                                     on_init, queue_size=10)

    def close(self) -> None:
        for topic in (self.structure, self.status, self.init):
            topic.unregister()


class ContainerProxy:
    """Publishes the structure and status of one container."""

    def __init__(self, pubs: _Publishers, container, path: str, active: threading.Event):
        self._pubs, self._container, self.path = pubs, container, path
        self._active = active
        self._lock = threading.Lock()
        self._last_active = list(container.get_active_states())
        container.register_start_cb(self._start_cb)
        container.register_transition_cb(self._transition_cb)
        container.register_termination_cb(self._termination_cb)

    @property
    def container(self):
        return self._container

    def structure_msg(self) -> SmachContainerStructure:
        edges = list(self._container.get_internal_edges())
        return SmachContainerStructure(
            header=Header(stamp=rospy.Time.now()), path=self.path,
            children=[str(c) for c in self._container.get_children()],
            internal_outcomes=[str(o) for o, _, _ in edges],
            outcomes_from=[str(f) for _, f, _ in edges],
            outcomes_to=[str(t) for _, _, t in edges],
            container_outcomes=[str(o) for o in self._container.get_registered_outcomes()])

    def status_msg(self, info: str) -> SmachContainerStatus:
        ud = self._container.userdata
        data = {key: ud[key] for key in ud.keys()}
        return SmachContainerStatus(
            header=Header(stamp=rospy.Time.now()), path=self.path,
            initial_states=[str(s) for s in self._container.get_initial_states()],
            active_states=[str(s) for s in self._container.get_active_states()],
            local_data=encode_userdata(data), info=info)

    def publish_structure(self) -> None:
        if self._active.is_set():
            self._publish(self._pubs.structure, self.structure_msg())

    def publish_status(self, info: str) -> None:
        if not self._active.is_set():
            return
        with self._lock:  # one status at a time, in the order of the container's changes
            self._publish(self._pubs.status, self.status_msg(info))

    @staticmethod
    def _publish(pub, msg) -> None:
        """Publish, except on a topic rospy closed at shutdown (the machine's last status)."""
        try:
            pub.publish(msg)
        except rospy.ROSException:
            if not rospy.is_shutdown():
                raise

    # -- container callbacks
    def _start_cb(self, ud, initial_states, *args) -> None:
        self._last_active = list(initial_states)
        self.publish_status('START')

    def _transition_cb(self, ud, active_states, *args) -> None:
        before, self._last_active = self._last_active, list(active_states)
        self.publish_status('TRANSITION: ' + self._describe(before, active_states))

    def _termination_cb(self, ud, terminal_states, outcome, *args) -> None:
        self._last_active = []
        self.publish_status('TERMINATED: ' + self._describe(terminal_states, [outcome]))

    def _describe(self, before, after) -> str:
        """'A --outcome--> B' (the outcome read from the internal edges), 'A ended' or
        'started B' for the change from the active states ``before`` to ``after``."""
        ended = [s for s in before if s not in after]
        started = [s for s in after if s not in before]
        if not ended and not started:  # a state that transitioned to itself
            ended, started = list(before), list(after)
        if ended and started:
            edges = self._container.get_internal_edges()
            return ', '.join(
                f"{src} --{'|'.join(self._outcomes_between(edges, src, dst)) or '?'}--> {dst}"
                for src in ended for dst in started)
        if ended:
            return ', '.join(f'{s} ended' for s in ended)
        return 'started ' + ', '.join(started)

    @staticmethod
    def _outcomes_between(edges, src, dst) -> list[str]:
        return [str(o) for o, f, t in edges
                if f == src and (t == dst or (t is None and o == dst))]

    def init_cmd(self, msg) -> None:
        """Apply a SmachContainerInitialStatusCmd addressed to this path."""
        children = self._container.get_children()
        unknown = [s for s in msg.initial_states if s not in children]
        if unknown:
            rospy.logerr(f"Attempting to set initial state in container '{self.path}' to "
                         f"'{list(msg.initial_states)}', but this container only has states: "
                         f'{list(children)}')
            return
        try:
            data = decode_userdata(msg.local_data)
        except Exception as exc:
            rospy.logerr(f"Initial userdata for '{self.path}' rejected: {exc}")
            return
        self._container.set_initial_state(list(msg.initial_states), smach.UserData(**data))
        self.publish_status('REMOTE_INIT')


class IntrospectionServer:
    """Server for providing introspection and control of a SMACH machine."""

    def __init__(self, server_name: str, state, path: str, update_rate=2.0):
        self._server_name = server_name.rstrip('/') or '/'
        self._state, self._path = state, path
        self._update_rate = seconds(update_rate, 'update_rate')
        self._proxies: list[ContainerProxy] = []
        self._active = threading.Event()
        self._stop = threading.Event()
        self._pubs: _Publishers | None = None
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        """Publish every container below the root, now and every update_rate."""
        if self._thread is not None:
            return
        self._pubs = _Publishers(self._server_name, self._init_cmd_cb)
        self._active.set()
        self.construct(self._server_name, self._state, self._path)
        for proxy in self._proxies:
            proxy.publish_structure()
            proxy.publish_status('Initial state')
        self._thread = threading.Thread(target=self._heartbeat, daemon=True,
                                        name=f'{self._server_name}:introspection')
        self._thread.start()

    def stop(self) -> None:
        """Stop publishing (the containers' callbacks stay registered, silent)."""
        self._active.clear()
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0 * self._update_rate + 1.0)
            self._thread = None
        if self._pubs is not None:
            self._pubs.close()
            self._pubs = None

    def clear(self) -> None:
        """Forget the proxies."""
        self._proxies = []

    def construct(self, server_name, state, path) -> None:
        """A proxy for ``state`` if it is a container, and recursively for its children."""
        if not isinstance(state, smach.Container):
            return
        self._proxies.append(ContainerProxy(self._pubs, state, path, self._active))
        prefix = '' if path == '/' else path
        for label, child in state.get_children().items():
            self.construct(server_name, child, f'{prefix}/{label}')

    def _heartbeat(self) -> None:
        while not self._stop.wait(self._update_rate) and not rospy.is_shutdown():
            for proxy in list(self._proxies):
                try:
                    proxy.publish_structure()
                    proxy.publish_status('HEARTBEAT')
                except rospy.ROSException:
                    if not rospy.is_shutdown():
                        rospy.logerr('Publishing SMACH introspection messages failed.')

    def _init_cmd_cb(self, msg) -> None:
        for proxy in self._proxies:
            if proxy.path == msg.path:
                proxy.init_cmd(msg)
                return
        rospy.logwarn(f"SMACH init command for unknown path '{msg.path}'; paths: "
                      f'{[p.path for p in self._proxies]}')


# ---- the client -------------------------------------------------------------------------------

class IntrospectionClient:
    """Finds introspection servers and sets the initial state of their containers."""

    def get_servers(self) -> list[str]:
        """The names of the servers publishing SMACH status on the graph (a topic that only
        has subscribers, e.g. a viewer waiting for a server, is not a server)."""
        master = rosgraph.Master(rospy.get_name())
        publishers, _, _ = master.getSystemState()
        published = {topic for topic, nodes in publishers if nodes}
        topics = rostopic.find_by_type('smach_msgs/SmachContainerStatus')
        return sorted(t[:t.rfind(STATUS_TOPIC)] for t in topics
                      if t.endswith(STATUS_TOPIC) and t in published)

    def set_initial_state(self, server, path, initial_states, initial_userdata=None,
                          timeout=None) -> bool:
        """Ask ``server`` to start container ``path`` in ``initial_states`` with
        ``initial_userdata``; with ``timeout`` [s or Duration], True once its status shows
        them (False on timeout); without, send once and return True."""
        data = {} if initial_userdata is None else \
            {k: initial_userdata[k] for k in initial_userdata.keys()}
        cmd = SmachContainerInitialStatusCmd(path=path, initial_states=list(initial_states),
                                             local_data=encode_userdata(data))
        seen = collections.deque(maxlen=1)
        sub = rospy.Subscriber(server + STATUS_TOPIC, SmachContainerStatus,
                               lambda m: seen.append(m) if m.path == path else None)
        pub = rospy.Publisher(server + INIT_TOPIC, SmachContainerInitialStatusCmd,
                              queue_size=1, latch=True)
        try:
            pub.publish(cmd)
            wait = seconds(timeout, 'timeout')
            if wait is None:
                return True
            deadline = rospy.get_time() + wait
            while rospy.get_time() < deadline and not rospy.is_shutdown():
                if seen and self._matches(seen[-1], initial_states, data):
                    return True
                pub.publish(cmd)
                rospy.sleep(0.3)
            return False
        finally:
            sub.unregister()
            pub.unregister()

    @staticmethod
    def _matches(status, initial_states, data) -> bool:
        if not all(s in status.initial_states for s in initial_states):
            return False
        try:
            remote = decode_userdata(status.local_data)
        except Exception:
            return False
        return all(remote.get(k) == v for k, v in data.items())
