"""smach_graph: draw a running SMACH machine from its introspection server, with graphviz.

    rosrun smach_ros smach_graph SERVER_NAME --out sm.png    # PNG (or .svg, .pdf) of the machine
    rosrun smach_ros smach_graph SERVER_NAME --dot           # the DOT text on stdout
    rosrun smach_ros smach_graph                             # list the servers on the graph

SERVER_NAME is the namespace of an IntrospectionServer (its topics are
SERVER_NAME/smach/container_structure and container_status), e.g. /navigation_sm. The tool
listens until it has seen a whole heartbeat round of every container (about 2 s) or
``--timeout`` [s, wall time] passes, then draws the machine as it is now, active states
highlighted. Without ``--out`` it prints the DOT text. Exit status: 0 done; 1 no introspection
messages within the timeout, or graphviz failed; 2 bad arguments or no / several servers and
none named; 130 Ctrl-C.

ROS API: docs/smach.md#ros-api-smach_graph, generated from ``API`` below.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import threading
import time
from collections import Counter
from pathlib import Path

import rospy
from smach_msgs.msg import SmachContainerStatus, SmachContainerStructure

from omni_common.api import NodeApi, Topic
from smach_ros.graph import ContainerView, to_dot
from smach_ros.introspection import STATUS_TOPIC, STRUCTURE_TOPIC, IntrospectionClient

_SERVER = 'the SERVER_NAME argument'
API = NodeApi(
    name='smach_graph', page='docs/smach.md',
    summary='Draws a running SMACH machine from its introspection server with graphviz; no '
    'parameters, its options are arguments.',
    subscribes=(
        Topic('SERVER_NAME/smach/container_structure', 'smach_msgs/SmachContainerStructure',
              "each container's states and transitions", computed=_SERVER),
        Topic('SERVER_NAME/smach/container_status', 'smach_msgs/SmachContainerStatus',
              'the active states', computed=_SERVER)),
    publishes=(Topic('SERVER_NAME/smach/container_init',
                     'smach_msgs/SmachContainerInitialStatusCmd',
                     "IntrospectionClient's (not sent by the tool)", computed=_SERVER),))

FORMATS = ('png', 'svg', 'pdf', 'jpg', 'gif')


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog='smach_graph', description='Draw a running SMACH machine (its introspection '
        'server) with graphviz.')
    parser.add_argument('server', nargs='?', help='introspection server name, e.g. '
                        '/navigation_sm (none: list the servers)')
    parser.add_argument('--out', type=Path, help='write the picture to this file '
                        f'({", ".join(FORMATS)}, by its suffix)')
    parser.add_argument('--dot', action='store_true', help='print the DOT text')
    parser.add_argument('--timeout', type=float, default=5.0,
                        help='seconds to wait for the messages (default 5)')
    args = parser.parse_args(argv)
    if args.timeout <= 0.0:
        parser.error('--timeout must be > 0')
    if args.out is not None and args.out.suffix.lstrip('.').lower() not in FORMATS:
        parser.error(f'--out {args.out}: the suffix must be one of {", ".join(FORMATS)}')
    return args


class Collector:
    """The latest structure and status of each container of one server."""

    def __init__(self, server: str):
        self._lock = threading.Lock()
        self.structures: dict[str, SmachContainerStructure] = {}
        self.statuses: dict[str, SmachContainerStatus] = {}
        self._seen = Counter()
        self._subs = [rospy.Subscriber(server + STRUCTURE_TOPIC, SmachContainerStructure,
                                       self._on_structure, queue_size=100),
                      rospy.Subscriber(server + STATUS_TOPIC, SmachContainerStatus,
                                       self._on_status, queue_size=100)]

    def _on_structure(self, msg) -> None:
        with self._lock:
            self.structures[msg.path] = msg
            self._seen[msg.path] += 1

    def _on_status(self, msg) -> None:
        with self._lock:
            self.statuses[msg.path] = msg

    def complete(self) -> bool:
        """A container's structure came twice (so a whole heartbeat round was seen) and every
        container has a status."""
        with self._lock:
            return bool(self._seen) and max(self._seen.values()) >= 2 \
                and set(self.structures) <= set(self.statuses)

    def views(self) -> dict[str, ContainerView]:
        with self._lock:
            out = {}
            for path, s in self.structures.items():
                status = self.statuses.get(path)
                out[path] = ContainerView(
                    path=path, children=tuple(s.children),
                    edges=tuple(zip(s.internal_outcomes, s.outcomes_from, s.outcomes_to,
                                    strict=False)),
                    outcomes=tuple(s.container_outcomes),
                    initial=tuple(status.initial_states) if status else (),
                    active=tuple(status.active_states) if status else ())
            return out

    def close(self) -> None:
        for sub in self._subs:
            sub.unregister()


def choose_server(name: str | None) -> str:
    """The server to draw: the one named, or the only one on the graph (SystemExit 2 if none
    or several)."""
    if name:
        return rospy.resolve_name(name)
    servers = IntrospectionClient().get_servers()
    if len(servers) == 1:
        return servers[0]
    if servers:
        print('introspection servers on the graph (name one):\n  ' + '\n  '.join(servers))
    else:
        print('smach_graph: no SMACH introspection server on the graph', file=sys.stderr)
    raise SystemExit(2)


def render(dot_text: str, out: Path) -> None:
    """Write ``dot_text`` as a picture with graphviz's dot (RuntimeError naming the cause)."""
    dot = shutil.which('dot')
    if dot is None:
        raise RuntimeError("graphviz's 'dot' is not installed (apt-get install graphviz)")
    fmt = out.suffix.lstrip('.').lower()
    proc = subprocess.run([dot, f'-T{fmt}', '-o', str(out)], input=dot_text, text=True,
                          capture_output=True, timeout=60)
    if proc.returncode != 0:
        raise RuntimeError(f'dot failed on {out}: {proc.stderr.strip()}')


def main(argv=None) -> int:
    args = parse_args(rospy.myargv(sys.argv if argv is None else argv)[1:])
    rospy.init_node('smach_graph', anonymous=True, disable_signals=True)
    try:
        return draw(args)
    except KeyboardInterrupt:
        return 130
    finally:
        rospy.signal_shutdown('smach_graph done')


def draw(args) -> int:
    server = choose_server(args.server)
    collector = Collector(server)
    deadline = time.monotonic() + args.timeout
    while not collector.complete() and time.monotonic() < deadline:
        time.sleep(0.05)
    collector.close()
    views = collector.views()
    if not views:
        print(f'smach_graph: no introspection messages from {server} within '
              f'{args.timeout:g} s (is {server + STRUCTURE_TOPIC} published?)', file=sys.stderr)
        return 1
    dot_text = to_dot(views, name=server)
    if args.dot or args.out is None:
        sys.stdout.write(dot_text)
    if args.out is not None:
        try:
            render(dot_text, args.out)
        except (RuntimeError, OSError, subprocess.TimeoutExpired) as exc:
            print(f'smach_graph: {exc}', file=sys.stderr)
            return 1
        active = {p: list(v.active) for p, v in views.items()}
        print(f'smach_graph: {len(views)} containers of {server} written to {args.out} '
              f'(active: {active})', file=sys.stderr)
    return 0
