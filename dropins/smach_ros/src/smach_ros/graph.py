"""A SMACH machine as graphviz DOT text, from what its introspection server publishes.

Each container is a cluster labelled with its name; inside it, a point marks its entry (an arc
goes from it to each initial state), leaf states are rounded boxes, and its outcomes are
ellipses. A child container is a nested cluster: arcs into it end at its entry point, arcs out of
it leave from its outcome ellipses. Edges carry the outcome names. Active states are filled
green, active containers shaded. Plain Python (no rospy): ``graph_node`` feeds it the
smach_msgs messages.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

ACTIVE_FILL = '#7ed67e'
ACTIVE_CLUSTER = '#eaf7ea'


@dataclass(frozen=True)
class ContainerView:
    """One container: its path ('/SM_ROOT/SUB'), children, internal edges (outcome, from, to;
    to 'None' when the outcome falls through), outcomes, initial and active states."""

    path: str
    children: tuple[str, ...]
    edges: tuple[tuple[str, str, str], ...]
    outcomes: tuple[str, ...]
    initial: tuple[str, ...] = ()
    active: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        return self.path.rstrip('/').rsplit('/', 1)[-1] or '/'

    def child_path(self, label: str) -> str:
        return f"{self.path.rstrip('/')}/{label}"

    def is_active(self, label: str) -> bool:
        return label in self.active


def _q(text: str) -> str:
    """A DOT identifier or label, quoted."""
    return '"' + str(text).replace('\\', '\\\\').replace('"', '\\"') + '"'


def _entry(path: str) -> str:
    return _q(f'{path}#entry')


def _outcome_node(path: str, outcome: str) -> str:
    return _q(f'{path}#outcome:{outcome}')


class _Drawer:
    def __init__(self, containers: Mapping[str, ContainerView]):
        self.containers = dict(containers)
        self.lines: list[str] = []
        self.edges: list[str] = []
        self.outcome_nodes = {p: list(dict.fromkeys(c.outcomes))
                              for p, c in self.containers.items()}
        for view in self.containers.values():
            for outcome, src, dst in view.edges:
                child = self.containers.get(view.child_path(src))
                if child is not None and outcome not in self.outcome_nodes[child.path]:
                    self.outcome_nodes[child.path].append(outcome)
                if dst not in view.children:
                    final = outcome if dst in ('None', '') else dst
                    if final not in self.outcome_nodes[view.path]:
                        self.outcome_nodes[view.path].append(final)

    def roots(self) -> list[ContainerView]:
        def parent(path):
            return path.rstrip('/').rsplit('/', 1)[0]
        return [v for p, v in sorted(self.containers.items())
                if parent(p) not in self.containers]

    def head(self, view: ContainerView, label: str) -> str:
        """Where an arc into child ``label`` of ``view`` ends."""
        path = view.child_path(label)
        return _entry(path) if path in self.containers else _q(path)

    def cluster(self, view: ContainerView, indent: str, active: bool) -> None:
        self.lines.append(f'{indent}subgraph {_q("cluster_" + view.path)} {{')
        inner = indent + '  '
        fill = ACTIVE_CLUSTER if active else 'white'
        self.lines.append(f'{inner}label={_q(view.name)}; style="rounded,filled"; '
                          f'fillcolor={_q(fill)}; color="#555555";')
        self.lines.append(f'{inner}{_entry(view.path)} [shape=point, width=0.1, label=""];')
        running = [s for s in view.active if s not in ('None', '')]
        for label in view.children:
            path = view.child_path(label)
            child_active = active and label in running
            if path in self.containers:
                self.cluster(self.containers[path], inner, child_active)
            else:
                fill = ACTIVE_FILL if child_active else 'white'
                self.lines.append(f'{inner}{_q(path)} [label={_q(label)}, shape=box, '
                                  f'style="rounded,filled", fillcolor={_q(fill)}];')
        for outcome in self.outcome_nodes[view.path]:
            self.lines.append(f'{inner}{_outcome_node(view.path, outcome)} '
                              f'[label={_q(outcome)}, shape=ellipse, style=filled, '
                              'fillcolor="#f2f2f2"];')
        self.lines.append(f'{indent}}}')
        self.arcs(view)

    def arcs(self, view: ContainerView) -> None:
        for label in view.initial:
            if label in view.children:
                self.edges.append(f'  {_entry(view.path)} -> {self.head(view, label)};')
        for outcome, src, dst in view.edges:
            src_path = view.child_path(src)
            tail = _outcome_node(src_path, outcome) if src_path in self.containers \
                else _q(src_path)
            if dst in view.children:
                head = self.head(view, dst)
            else:
                head = _outcome_node(view.path, outcome if dst in ('None', '') else dst)
            self.edges.append(f'  {tail} -> {head} [label={_q(outcome)}];')


def to_dot(containers: Mapping[str, ContainerView], name: str = 'smach') -> str:
    """DOT text of the machine(s) in ``containers`` (keyed by path)."""
    drawer = _Drawer(containers)
    for root in drawer.roots():
        running = [s for s in root.active if s not in ('None', '')]
        drawer.cluster(root, '  ', active=bool(running))
    head = [f'digraph {_q(name)} {{',
            '  rankdir=TB; newrank=true; fontname="Helvetica";',
            '  node [fontname="Helvetica", fontsize=11];',
            '  edge [fontname="Helvetica", fontsize=9];']
    return '\n'.join(head + drawer.lines + drawer.edges + ['}']) + '\n'
