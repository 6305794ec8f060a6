"""A node's ROS API declared once, as constants, and rendered to Markdown in one format.

Each node module declares ``API = NodeApi(...)``: its name, a one-line summary, the page of
``docs/`` that shows it, its parameter classes (with the sub-namespace each is read from, such
as ``DWAPlannerROS/``), its topics, services, actions and tf frames. :func:`render` turns it
into the block that ``python -m omni_common.api_docs --write`` puts into that page between
``<!-- api:NAME begin -->`` and ``<!-- api:NAME end -->``; the parameter table comes from the
dataclass fields (type, default, unit, accepted range from :meth:`Range.describe`, and the
field's ``doc``), so it cannot drift from the code.

A name the node builds at run time (from a parameter, a plugin's name, an argument) is declared
with ``computed=`` saying where it comes from; the test of the API blocks then does not look for
it among the string literals of the node's ``rospy`` calls. Pure Python.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from omni_common.params import Range, _kind, field_doc


@dataclass(frozen=True)
class Topic:
    """A topic, service or action: its name as the node uses it, its type, one line of doc."""

    name: str
    type: str
    doc: str = ''
    computed: str = ''   # where a name built at run time comes from ('' : a literal in the code)


@dataclass(frozen=True)
class Tf:
    """A transform ``parent -> child`` (frame names, or the parameters that hold them)."""

    parent: str
    child: str
    doc: str = ''


@dataclass(frozen=True)
class ParamSet:
    """A parameter class and the namespace, relative to the node's ``~``, it is read from."""

    cls: type
    prefix: str = ''     # e.g. 'DWAPlannerROS/' or '{global,local}_costmap/'
    doc: str = ''


@dataclass(frozen=True)
class NodeApi:
    """The ROS API of one node (every field a constant of the node's module)."""

    name: str
    summary: str
    page: str                              # the doc page, e.g. 'docs/kinematics.md'
    params: tuple[ParamSet, ...] = ()
    subscribes: tuple[Topic, ...] = ()
    publishes: tuple[Topic, ...] = ()
    services: tuple[Topic, ...] = ()       # offered
    calls: tuple[Topic, ...] = ()          # services called
    action_servers: tuple[Topic, ...] = ()
    action_clients: tuple[Topic, ...] = ()
    tf_provides: tuple[Tf, ...] = ()
    tf_needs: tuple[Tf, ...] = ()
    other_params: tuple[Topic, ...] = ()   # parameters outside the classes (e.g. robot_description)
    plugins: tuple[str, ...] = ()          # modules the node loads by name (their ROS calls count)

    @property
    def anchor(self) -> str:
        """The fragment of the block's heading (GitHub's rule)."""
        return 'ros-api-' + self.name.lower()

    def names(self, kind: str, computed: bool = False) -> set[str]:
        """The names of ``kind`` ('publishes', 'services', ...): literal ones, or computed."""
        return {t.name for t in getattr(self, kind) if bool(t.computed) == computed}


# defaults naming files of the checkout are shown relative to it, so the docs are the same in
# every clone
WORKSPACE = Path(__file__).resolve().parents[3]

KINDS = ('subscribes', 'publishes', 'services', 'calls', 'action_servers', 'action_clients')
TITLES = {'subscribes': 'Subscribed topics', 'publishes': 'Published topics',
          'services': 'Services', 'calls': 'Services called', 'action_servers': 'Action servers',
          'action_clients': 'Action clients'}


def begin_marker(name: str) -> str:
    return f'<!-- api:{name} begin -->'


def end_marker(name: str) -> str:
    return f'<!-- api:{name} end -->'


def _cell(text: str) -> str:
    return text.replace('|', '\\|').replace('\n', ' ')


def _topic_table(topics) -> list[str]:
    rows = ['| name | type | what |', '|---|---|---|']
    for t in topics:
        doc = t.doc + (f' (name from {t.computed})' if t.computed else '')
        rows.append(f'| `{t.name}` | {t.type} | {_cell(doc)} |')
    return rows


def _tf_table(tfs) -> list[str]:
    rows = ['| parent | child | what |', '|---|---|---|']
    rows += [f'| `{t.parent}` | `{t.child}` | {_cell(t.doc)} |' for t in tfs]
    return rows


def format_default(value) -> str:
    """A default as it would be written in a YAML file."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if value is None:
        return 'None'
    if isinstance(value, float):
        return f'{value:g}'
    if isinstance(value, str):
        if value.startswith(f'{WORKSPACE}/'):      # a file of this checkout, wherever it is
            return '<workspace>/' + value[len(str(WORKSPACE)) + 1:]
        return repr(value) if value == '' else value
    if isinstance(value, (tuple, list)):
        return '[' + ', '.join(format_default(v) for v in value) + ']'
    return str(value)


def _type_name(f: dataclasses.Field) -> str:
    kind = _kind(f)
    if kind is not None:
        name = kind.__name__
        return f'{name} or None' if f.default is None else name
    return str(f.type).replace('typing.', '')


def param_rows(pset: ParamSet) -> list[str]:
    """One table row per field of ``pset.cls``: name, type, default, unit, accepted, doc."""
    rows = []
    for f in dataclasses.fields(pset.cls):
        rng = f.metadata.get('range') or Range()
        kind = _kind(f)
        accepted = dataclasses.replace(rng, unit='').describe(kind) if kind is not bool else \
            'true or false'
        if f.default is None and kind is not None:
            accepted = 'None or ' + accepted
        if kind is None:
            accepted = rng.what or '-'
        default = (format_default(f.default) if f.default is not dataclasses.MISSING
                   else '(required)')
        rows.append(f'| `~{pset.prefix}{f.name}` | {_type_name(f)} | `{_cell(default)}` | '
                    f'{rng.unit or "-"} | {_cell(accepted)} | {_cell(field_doc(f))} |')
    return rows


def render(api: NodeApi) -> str:
    """The Markdown block of ``api`` (markers included), the one format of every node."""
    out = [begin_marker(api.name), f'## ROS API: {api.name}', '',
           f'{api.summary} Generated from `API` in the node\'s module by '
           '`python -m omni_common.api_docs --write`; do not edit by hand.']
    for kind in KINDS:
        topics = getattr(api, kind)
        if topics:
            out += ['', f'**{TITLES[kind]}**', '', *_topic_table(topics)]
    for title, tfs in (('tf provided', api.tf_provides), ('tf needed', api.tf_needs)):
        if tfs:
            out += ['', f'**{title}**', '', *_tf_table(tfs)]
    if api.params or api.other_params:
        out += ['', '**Parameters**', '']
        out += [f'- `~{p.prefix}*`: {p.doc}' for p in api.params if p.doc]
        out += [f'- `{t.name}` ({t.type}): {t.doc}' for t in api.other_params]
        if any(p.doc for p in api.params) or api.other_params:
            out.append('')
        out += ['| name | type | default | unit | accepted | what |', '|---|---|---|---|---|---|']
        for pset in api.params:
            out += param_rows(pset)
    out.append(end_marker(api.name))
    return '\n'.join(out) + '\n'
