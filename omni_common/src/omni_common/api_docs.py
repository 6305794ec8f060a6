"""The nodes' ROS API blocks in docs/: found, rendered, written and checked.

    python -m omni_common.api_docs --write    # refresh every block in docs/
    python -m omni_common.api_docs --check    # exit 1 naming each stale or missing block

The nodes are the modules that the executables under ``*/nodes/`` and ``dropins/*/{nodes,
scripts}/`` start (``from MODULE import main``) and that are named ``*_node`` (the offline tools,
slam_eval and slam_replay, are not nodes); each declares ``API``
(:class:`omni_common.api.NodeApi`). A block lives in the page ``API.page`` between its markers;
``--write`` replaces it there, or appends it to the page when the page has none yet.

:func:`ros_names` reads, from the source (AST, no import), the names a node passes as string
literals to ``rospy.Publisher / Subscriber / Service / ServiceProxy``, to
``omni_common.publisher_ros.direct_publisher`` and to actionlib's clients and servers, in its
module and in the adapters of the workspace it imports (its package's modules that use rospy or
actionlib, and every ``*_ros`` / ``*_node`` module but the helpers in ``NOT_SCANNED``), and
counts the calls whose name is not a literal. The node modules are imported by name at run time
(importlib), so this module itself imports no ROS.
"""
from __future__ import annotations

import argparse
import ast
import importlib
import re
import sys
from pathlib import Path

from omni_common.api import begin_marker, end_marker, render

REPO = Path(__file__).resolve().parents[3]
EXECUTABLE_DIRS = ('*/nodes', 'dropins/*/nodes', 'dropins/*/scripts')
CALL_KINDS = {'Publisher': 'publishes', 'Subscriber': 'subscribes', 'Service': 'services',
              'ServiceProxy': 'calls'}
# helpers whose ROS calls take their names from the caller (its calls are scanned instead)
NOT_SCANNED = ('omni_common.node', 'omni_common.publisher_ros')
IMPORT_MAIN = re.compile(r'^from ([\w.]+) import (?:main|replay_main)\b', re.M)


def src_roots(repo: Path = REPO) -> list[Path]:
    return sorted(p for p in [*repo.glob('omni_*/src'), *repo.glob('dropins/*/src')]
                  if p.is_dir())


def module_file(name: str, repo: Path = REPO) -> Path | None:
    """The source file of workspace module ``name`` (None: not the workspace's)."""
    rel = Path(*name.split('.'))
    for root in src_roots(repo):
        for cand in (root / rel.with_suffix('.py'), root / rel / '__init__.py'):
            if cand.is_file():
                return cand
    return None


def executables(repo: Path = REPO) -> list[Path]:
    return sorted(p for pattern in EXECUTABLE_DIRS for p in repo.glob(pattern + '/*')
                  if p.is_file())


def _imports(name: str, path: Path) -> set[str]:
    """Dotted names of the modules ``path`` imports (``from a import b``: a.b if a module)."""
    out = set()
    package = name if path.name == '__init__.py' else name.rpartition('.')[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                parts = package.split('.')[:len(package.split('.')) - node.level + 1]
                base = '.'.join(parts + ([node.module] if node.module else []))
            out.add(base)
            out.update(f'{base}.{a.name}' for a in node.names)
    return out


def uses_ros(imports: set[str]) -> bool:
    """True when a module's imports name rospy or actionlib."""
    return any(i.split('.')[0] in ('rospy', 'actionlib') for i in imports)


def node_modules(repo: Path = REPO) -> dict[str, list[str]]:
    """Module -> the executables starting it, for every executable whose module is a node
    (``*_node``; offline tools such as slam_eval and slam_replay are not)."""
    out: dict[str, list[str]] = {}
    for exe in executables(repo):
        for name in IMPORT_MAIN.findall(exe.read_text(errors='replace')):
            if name.endswith('_node'):
                out.setdefault(name, []).append(str(exe.relative_to(repo)))
    return out


def scanned_modules(name: str, repo: Path = REPO, plugins=()) -> list[str]:
    """``name``, the modules it loads by name (``plugins``, ``NodeApi.plugins``) and the
    workspace adapters they reach: modules of their own package using rospy or actionlib, and
    ``*_ros`` / ``*_node`` modules (package ``__init__`` files not followed)."""
    top = name.split('.')[0]
    seen, todo = [], [name, *plugins]
    while todo:
        mod = todo.pop()
        path = module_file(mod, repo)
        if mod in seen or path is None or mod in NOT_SCANNED:
            continue
        seen.append(mod)
        for imp in sorted(_imports(mod, path)):
            ipath = module_file(imp, repo)
            if ipath is None or ipath.name == '__init__.py':
                continue
            last = imp.rpartition('.')[2]
            own = imp.split('.')[0] == top and uses_ros(_imports(imp, ipath))
            if own or last.endswith(('_ros', '_node')):
                todo.append(imp)
    return seen


def _call_kind(func: ast.expr) -> str | None:
    attr = func.attr if isinstance(func, ast.Attribute) else getattr(func, 'id', '')
    if isinstance(func, ast.Attribute) and getattr(func.value, 'id', '') == 'rospy':
        return CALL_KINDS.get(attr)
    if attr == 'direct_publisher':       # omni_common.publisher_ros: a rospy.Publisher
        return 'publishes'
    if attr.endswith('ActionServer'):
        return 'action_servers'
    if attr.endswith('ActionClient'):
        return 'action_clients'
    return None


def ros_names(module: str, repo: Path = REPO, plugins=()) -> tuple[dict, dict]:
    """(kind -> literal names, kind -> calls with a computed name) over the scanned modules."""
    literal: dict[str, set[str]] = {}
    computed: dict[str, int] = {}
    for mod in scanned_modules(module, repo, plugins):
        tree = ast.parse(module_file(mod, repo).read_text())
        consts = {t.id: n.value.value for n in tree.body if isinstance(n, ast.Assign)
                  for t in n.targets if isinstance(t, ast.Name)
                  and isinstance(n.value, ast.Constant) and isinstance(n.value.value, str)}
        for node in ast.walk(tree):
            if not isinstance(node, ast.Call) or not node.args:
                continue
            kind = _call_kind(node.func)
            if kind is None:
                continue
            arg = node.args[0]
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                literal.setdefault(kind, set()).add(arg.value)
            elif isinstance(arg, ast.Name) and arg.id in consts:
                literal.setdefault(kind, set()).add(consts[arg.id])
            else:
                computed[kind] = computed.get(kind, 0) + 1
    return literal, computed


def apis(repo: Path = REPO) -> dict[str, object]:
    """Module -> its ``API`` (None when it declares none)."""
    return {m: getattr(importlib.import_module(m), 'API', None) for m in node_modules(repo)}


def block_in(text: str, name: str) -> str | None:
    """The block of node ``name`` in a page's text, markers included (None: absent)."""
    begin, end = begin_marker(name), end_marker(name)
    start = text.find(begin)
    stop = text.find(end, start)
    if start < 0 or stop < 0:
        return None
    return text[start:stop + len(end)] + '\n'


def write(api, repo: Path = REPO) -> bool:
    """Put ``api``'s block into its page; True when the page changed."""
    page = repo / api.page
    text = page.read_text(encoding='utf-8')
    new = render(api)
    old = block_in(text, api.name)
    if old == new:
        return False
    text = text.replace(old, new) if old else text.rstrip('\n') + '\n\n' + new
    page.write_text(text, encoding='utf-8')
    return True


def stale(api, repo: Path = REPO) -> str | None:
    """Why ``api``'s block in its page is not the rendered one (None: up to date)."""
    old = block_in((repo / api.page).read_text(encoding='utf-8'), api.name)
    if old is None:
        return f'{api.page}: no block {begin_marker(api.name)}'
    if old != render(api):
        return f'{api.page}: block api:{api.name} is stale'
    return None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m omni_common.api_docs', description=(
        "Write or check the nodes' ROS API blocks in docs/."))
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument('--write', action='store_true', help='refresh every block')
    group.add_argument('--check', action='store_true', help='exit 1 naming each stale block')
    args = parser.parse_args(argv)
    found = apis()
    missing = sorted(m for m, api in found.items() if api is None)
    for mod in missing:
        print(f'{mod}: no API declared', file=sys.stderr)
    declared = [api for api in found.values() if api is not None]
    if args.write:
        for api in declared:
            if write(api):
                print(f'{api.page}: api:{api.name} written')
        return 1 if missing else 0
    problems = [p for p in (stale(api) for api in declared) if p]
    for p in problems:
        print(p, file=sys.stderr)
    return 1 if problems or missing else 0


if __name__ == '__main__':
    sys.exit(main())
