"""Each node's ROS API block in docs/ is the one its code declares, and its declaration the code.

The nodes are found from the executables (``*/nodes/*``, ``dropins/*/{nodes,scripts}/*``), so a
new node without ``API`` fails here. For each: its block in ``API.page`` is the rendered one
(``python -m omni_common.api_docs --write`` refreshes it); every field of its parameter classes
has a ``doc`` and a row; and the topic, service and action names its modules pass as string
literals to rospy and actionlib (an AST scan, :func:`omni_common.api_docs.ros_names`) are the
ones ``API`` declares without ``computed=``, and vice versa. A call whose name is computed needs
a ``computed`` entry of its kind in ``API``. The renderer is tested on a small node of its own.
"""
from __future__ import annotations

import dataclasses
import importlib
from dataclasses import dataclass

import pytest

from omni_common import api_docs
from omni_common.api import KINDS, NodeApi, ParamSet, Tf, Topic, render
from omni_common.params import Params, field_doc, frame, param

NODES = api_docs.node_modules()
# Nodes whose API is not declared yet, with the reason; each is skipped, visibly, until it is.
PENDING: dict[str, str] = {}


_CACHE: dict = {}


def api_of(module: str) -> NodeApi:
    if module not in _CACHE:
        _CACHE[module] = getattr(importlib.import_module(module), 'API', None)
    if module in PENDING:
        pytest.skip(f'{module}: {PENDING[module]}')
    return _CACHE[module]


def test_a_pending_node_has_no_api_yet():
    for module in PENDING:
        assert module in NODES and not hasattr(importlib.import_module(module), 'API'), (
            f'{module} is in PENDING but declares an API (or is no node): drop it from PENDING')


def test_the_nodes_are_found():
    assert {'omni_kinematics.ik_node', 'omni_navigation.move_base.move_base_node',
            'omni_sim.sim_node'} <= set(NODES)
    assert 'omni_slam.replay_cli' not in NODES  # an offline tool


@pytest.mark.parametrize('module', sorted(NODES))
def test_each_node_declares_its_api_and_its_block_is_current(module):
    api = api_of(module)
    assert isinstance(api, NodeApi), f'{module} (started by {NODES[module]}) declares no API'
    assert api_docs.stale(api) is None, (
        f'{api_docs.stale(api)}: run python -m omni_common.api_docs --write')


@pytest.mark.parametrize('module', sorted(NODES))
def test_every_parameter_field_has_a_doc_and_a_row(module):
    api = api_of(module)
    block = render(api)
    for pset in api.params:
        for f in dataclasses.fields(pset.cls):
            assert field_doc(f), f'{pset.cls.__name__}.{f.name} has no doc='
            assert f'| `~{pset.prefix}{f.name}` |' in block


@pytest.mark.parametrize('module', sorted(NODES))
def test_the_declared_names_are_the_ones_the_code_creates(module):
    api = api_of(module)
    literal, computed = api_docs.ros_names(module, plugins=api.plugins)
    problems = []
    for kind in KINDS:
        code, declared = literal.get(kind, set()), api.names(kind)
        problems += [f'{kind}: {n!r} in the code, not in API' for n in sorted(code - declared)]
        problems += [f'{kind}: {n!r} in API, no such literal in the code'
                     for n in sorted(declared - code)]
        if computed.get(kind) and not api.names(kind, computed=True):
            problems.append(f'{kind}: {computed[kind]} call(s) with a computed name, '
                            'API declares none with computed=')
    assert not problems, f'{module}:\n' + '\n'.join(problems)


@dataclass(frozen=True)
class _Sample(Params):
    rate: float = param(5.0, gt=0.0, le=100.0, unit='Hz', doc='how often it publishes')
    mode: str = param('a', choices=('a', 'b'), doc='which way')
    base: str = frame('base_link', doc='the robot frame')
    limit: float | None = param(None, gt=0.0, unit='m', doc='none: no limit')
    on: bool = param(True, doc='publish at all')


_SAMPLE = NodeApi(
    name='sample', summary='A sample node.', page='docs/none.md',
    params=(ParamSet(_Sample), ParamSet(_Sample, 'sub/', doc='the same, for the sub-part')),
    subscribes=(Topic('/in', 'std_msgs/String', 'what comes in'),),
    publishes=(Topic('~out', 'std_msgs/String', 'what goes out | piped'),
               Topic('/x/<name>', 'std_msgs/Float64', 'one per name', computed='~names')),
    tf_provides=(Tf('odom', 'base_link', 'the pose'),))


def test_the_renderer_writes_one_block_of_tables():
    text = render(_SAMPLE)
    lines = text.splitlines()
    assert lines[0] == '<!-- api:sample begin -->' and lines[-1] == '<!-- api:sample end -->'
    assert lines[1] == '## ROS API: sample' and _SAMPLE.anchor == 'ros-api-sample'
    assert '| `/in` | std_msgs/String | what comes in |' in lines
    assert '| `~out` | std_msgs/String | what goes out \\| piped |' in lines
    assert '| `/x/<name>` | std_msgs/Float64 | one per name (name from ~names) |' in lines
    assert '| `odom` | `base_link` | the pose |' in lines
    assert '| `~rate` | float | `5` | Hz | a finite number in (0, 100] | how often it publishes |' \
        in lines
    assert '| `~mode` | str | `a` | - | one of a, b | which way |' in lines
    assert '| `~sub/base` | str | `base_link` | - | a non-empty frame name | the robot frame |' \
        in lines
    assert ('| `~limit` | float or None | `None` | m | None or a finite number > 0 '
            '| none: no limit |') in lines
    assert '| `~on` | bool | `true` | - | true or false | publish at all |' in lines
    assert '- `~sub/*`: the same, for the sub-part' in lines
    assert '**Services**' not in text  # empty sections are left out
    assert lines.index('**Subscribed topics**') < lines.index('**Published topics**') \
        < lines.index('**tf provided**') < lines.index('**Parameters**')


def test_write_replaces_the_block_and_check_sees_a_stale_one(tmp_path):
    (tmp_path / 'docs').mkdir()
    page = tmp_path / 'docs' / 'none.md'
    page.write_text('# Page\n\nProse.\n', encoding='utf-8')
    assert api_docs.stale(_SAMPLE, tmp_path) == 'docs/none.md: no block <!-- api:sample begin -->'
    assert api_docs.write(_SAMPLE, tmp_path) and not api_docs.write(_SAMPLE, tmp_path)
    assert page.read_text().startswith('# Page\n\nProse.\n\n<!-- api:sample begin -->')
    assert api_docs.stale(_SAMPLE, tmp_path) is None
    page.write_text(page.read_text().replace('how often it publishes', 'how often'))
    assert api_docs.stale(_SAMPLE, tmp_path) == 'docs/none.md: block api:sample is stale'
    api_docs.write(_SAMPLE, tmp_path)
    assert page.read_text().count('<!-- api:sample begin -->') == 1
    assert api_docs.stale(_SAMPLE, tmp_path) is None


def test_the_scan_reads_literals_constants_and_counts_computed_names(tmp_path):
    pkg = tmp_path / 'omni_x' / 'src' / 'omni_x'
    pkg.mkdir(parents=True)
    (pkg / '__init__.py').write_text('')
    (pkg / 'x_node.py').write_text(
        'import rospy\nimport actionlib\nfrom omni_x import helper_ros\nTOPIC = "/c"\n'
        'def f(name):\n'
        '    rospy.Publisher("~a", None)\n    rospy.Subscriber(TOPIC, None)\n'
        '    rospy.Service(f"~{name}/s", None)\n'
        '    actionlib.SimpleActionClient("move_base", None)\n')
    (pkg / 'helper_ros.py').write_text('import rospy\nrospy.ServiceProxy("static_map", None)\n')
    literal, computed = api_docs.ros_names('omni_x.x_node', tmp_path)
    assert literal == {'publishes': {'~a'}, 'subscribes': {'/c'}, 'calls': {'static_map'},
                       'action_clients': {'move_base'}}
    assert computed == {'services': 1}
