"""The workspace's structure, enforced: no import cycles, and cores that work without ROS.

- Packages (omni_common, omni_slam, ...) and, inside each, subpackages and top-level modules
  (omni_navigation.costmap, omni_navigation.grid_search, ...) import each other in one direction
  only: the graph of their imports has no cycle.
- Every core module (a module of a package's ``src/`` that is not a ROS adapter) imports with
  rospy, tf2_ros, actionlib, rosbag and every message package made unimportable, and names none
  of them, nor a ROS adapter of the workspace, in any import, inside functions too (those run
  only when called, so importing the module does not show them). Adapters are named so:
  ``*_node``, ``*_ros``, ``conversions``, ``node`` (omni_common's start-up), or listed in
  ``ADAPTERS`` with the reason.
- Evaluation stays apart: no runtime package (every one but ``omni_eval``), nor any executable
  of one, imports ``omni_eval``; the simulator imports no navigation code.
"""
from __future__ import annotations

import ast
import json
import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SRC_DIRS = sorted(p for p in [*REPO.glob("omni_*/src/*"), *REPO.glob("dropins/*/src/*")]
                  if p.is_dir() and (p / "__init__.py").exists())
ADAPTERS = {  # modules, or whole packages (every module below the name)
    "omni_navigation.goal_action": "the report's actionlib client of move_base",
    "smach_ros": "smach's ROS side (smach's own split: smach is the core, smach_ros the adapter)",
}
LAZY_ADAPTER_IMPORTS = {  # (core module, adapter it imports inside a function): the reason
    ("omni_slam.replay_cli", "omni_slam.io.bagfile_ros"):
        "slam_replay reads a .bag log through rosbag, a CARMEN log without ROS",
    ("omni_navigation.nav_report.cli", "omni_navigation.nav_report.bag_ros"):
        "nav_report reads its run from a bag through rosbag; its analysis has no ROS",
}
EVAL = "omni_eval"
EVAL_LAUNCHERS = {  # executables of runtime packages that run an omni_eval tool: the reason
    "omni_slam/nodes/slam_eval": "slam_eval's earlier name (rosrun omni_slam slam_eval)",
}
ADAPTER_SUFFIXES = ("_node", "_ros")
ADAPTER_NAMES = ("conversions", "node")
BLOCKED = ("rospy", "roslib", "rosbag", "rosgraph", "rosnode", "tf", "tf2_ros", "tf2_py",
           "actionlib", "genpy", "dynamic_reconfigure", "message_filters")


def modules() -> dict[str, Path]:
    """Dotted name -> file of every module of the workspace's Python packages."""
    out = {}
    for pkg in SRC_DIRS:
        for f in sorted(pkg.rglob("*.py")):
            parts = f.relative_to(pkg.parent).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


def imports_of(name: str, path: Path) -> set[str]:
    """Dotted names imported by a module (relative imports resolved; every scope counted)."""
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                stem = base[:len(base) - node.level + 1]
                mod = ".".join(stem + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.add(mod)
            found.update(f"{mod}.{a.name}" for a in node.names)
    return found


def unit_of(name: str, known: dict) -> str | None:
    """The package of a module (level 1) or its subpackage / top-level module (level 2)."""
    parts = name.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in known:
            return ".".join(parts[:2])
    return None


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of a directed graph as [a, b, ..., a], or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(u):
        state[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if state.get(v) == 1:
                return stack[stack.index(v):] + [v]
            if v not in state:
                cycle = visit(v)
                if cycle:
                    return cycle
        state[u] = 2
        stack.pop()
        return None

    for u in sorted(graph):
        if u not in state:
            cycle = visit(u)
            if cycle:
                return cycle
    return None


def dependency_graphs():
    """(package graph, unit graph): edges from importer to imported, self-edges dropped."""
    mods = modules()
    packages: dict[str, set[str]] = {}
    units: dict[str, set[str]] = {}
    for name, path in mods.items():
        src_unit, src_pkg = unit_of(name, mods), name.split(".")[0]
        for imp in imports_of(name, path):
            dst_unit = unit_of(imp, mods)
            if dst_unit is None:
                continue
            dst_pkg = dst_unit.split(".")[0]
            if dst_pkg != src_pkg:
                packages.setdefault(src_pkg, set()).add(dst_pkg)
            elif dst_unit != src_unit and src_unit != src_pkg and dst_unit != dst_pkg:
                units.setdefault(src_unit, set()).add(dst_unit)
    return packages, units


def test_cycle_finder_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycle_between_packages():
    packages, _ = dependency_graphs()
    assert "omni_common" in {p for deps in packages.values() for p in deps}
    assert packages.get("omni_common", set()) == set(), "omni_common must depend on nothing"
    assert find_cycle(packages) is None, f"package import cycle: {find_cycle(packages)}"


def test_no_import_cycle_between_subpackages():
    _, units = dependency_graphs()
    assert "omni_navigation.costmap" in units.get("omni_navigation.move_base", set())
    assert find_cycle(units) is None, f"subpackage import cycle: {find_cycle(units)}"


def test_costmap_does_not_reach_into_move_base_and_dwa_not_into_the_planner():
    _, units = dependency_graphs()
    assert "omni_navigation.move_base" not in units.get("omni_navigation.costmap", set())
    assert "omni_navigation.planner" not in units.get("omni_navigation.dwa", set())
    assert "omni_navigation.planner" not in units.get("omni_navigation.local_planner", set())


SLAM_LAYERS = {  # omni_slam's subpackages: the only others each may import (the filter none)
    "omni_slam.filter": set(),
    "omni_slam.frontend": {"omni_slam.filter"},
    "omni_slam.loops": {"omni_slam.frontend"},
    "omni_slam.io": {"omni_slam.conversions"},
}


def test_slam_layers_import_downwards_only():
    """filter <- frontend <- loops, files apart: no layer reaches up into another, the pipeline,
    the parameters or a node (openslam_gmapping's gridfastslam knows no slam_gmapping)."""
    _, units = dependency_graphs()
    assert "omni_slam.filter" in units["omni_slam.pipeline"]
    for layer, allowed in SLAM_LAYERS.items():
        assert units.get(layer, set()) <= allowed, (layer, units.get(layer))


def is_adapter(name: str) -> bool:
    last = name.split(".")[-1]
    return any(name == a or name.startswith(a + ".") for a in ADAPTERS) \
        or last.endswith(ADAPTER_SUFFIXES) or last in ADAPTER_NAMES


def is_ros(name: str) -> bool:
    top = name.split(".")[0]
    return top in BLOCKED or top.endswith(("_msgs", "_srvs"))


def ros_imports_of_cores() -> dict[str, list[str]]:
    """Core module -> the ROS modules and workspace adapters it imports in any scope."""
    mods = modules()
    adapters = {n for n in mods if is_adapter(n)}
    found = {}
    for name, path in mods.items():
        if is_adapter(name):
            continue
        bad = sorted(imp for imp in imports_of(name, path)
                     if (is_ros(imp) or imp in adapters)
                     and (name, imp) not in LAZY_ADAPTER_IMPORTS)
        if bad:
            found[name] = bad
    return found


def test_no_core_module_imports_ros_in_any_scope():
    found = ros_imports_of_cores()
    assert found == {}, "core modules importing ROS (in a function too):\n" + "\n".join(
        f"  {k}: {', '.join(v)}" for k, v in sorted(found.items()))


def test_the_scope_check_sees_imports_inside_functions(tmp_path):
    f = tmp_path / "late.py"
    f.write_text("def read(p):\n    import rosbag\n    from nav_msgs.msg import Odometry\n")
    assert {i for i in imports_of("pkg.late", f) if is_ros(i)} == {
        "rosbag", "nav_msgs.msg", "nav_msgs.msg.Odometry"}



def test_every_allowed_lazy_import_is_a_core_importing_an_adapter():
    mods = modules()
    for core, adapter in LAZY_ADAPTER_IMPORTS:
        assert core in mods and not is_adapter(core), core
        assert adapter in mods and is_adapter(adapter), adapter
        assert adapter in imports_of(core, mods[core]), (core, adapter)


def executable_imports() -> dict[str, set[str]]:
    """``<package dir>/nodes/<exe>`` -> what the executable imports."""
    out = {}
    for f in sorted([*REPO.glob("omni_*/nodes/*"), *REPO.glob("dropins/*/nodes/*")]):
        if f.is_file():
            out[str(f.relative_to(REPO))] = imports_of("__main__", f)
    return out


def test_no_runtime_package_imports_omni_eval():
    packages, _ = dependency_graphs()
    assert EVAL in packages and "omni_sim" in packages[EVAL]
    users = sorted(p for p, deps in packages.items() if EVAL in deps)
    assert users == [], f"runtime packages importing {EVAL}: {users}"
    exes = executable_imports()
    assert set(EVAL_LAUNCHERS) <= set(exes)
    users = sorted(e for e, imps in exes.items() if any(i.split(".")[0] == EVAL for i in imps)
                   and e not in EVAL_LAUNCHERS and not e.startswith(f"{EVAL}/"))
    assert users == [], f"runtime executables importing {EVAL}: {users}"


def test_the_simulator_imports_no_navigation():
    packages, _ = dependency_graphs()
    assert "omni_common" in packages["omni_sim"]
    assert "omni_navigation" not in packages["omni_sim"]
    exes = executable_imports()
    assert not any(i.startswith("omni_navigation") for e, imps in exes.items()
                   if e.startswith("omni_sim/") for i in imps)


IMPORT_WITHOUT_ROS = textwrap.dedent("""
    import importlib, importlib.abc, json, sys
    BLOCKED = set(json.loads(sys.argv[1]))

    class NoRos(importlib.abc.MetaPathFinder):
        def find_spec(self, fullname, path, target=None):
            top = fullname.split(".")[0]
            if top in BLOCKED or top.endswith(("_msgs", "_srvs")):
                raise ImportError(f"{top} is not importable in a core module")
            return None

    sys.meta_path.insert(0, NoRos())
    failed = {}
    for name in json.loads(sys.argv[2]):
        try:
            importlib.import_module(name)
        except Exception as err:  # noqa: BLE001 - report every kind of failure
            failed[name] = f"{type(err).__name__}: {err}"
    print(json.dumps(failed))
""")


def test_every_core_module_imports_without_ros():
    cores = sorted(n for n in modules() if not is_adapter(n))
    assert "omni_slam.filter.rbpf" in cores and "omni_navigation.amcl.amcl_node" not in cores
    assert "smach.state_machine" in cores and "smach_ros.introspection" not in cores
    out = subprocess.run([sys.executable, "-c", IMPORT_WITHOUT_ROS, json.dumps(BLOCKED),
                          json.dumps(cores)], capture_output=True, text=True, timeout=600,
                         check=True)
    failed = json.loads(out.stdout.strip().splitlines()[-1])
    assert failed == {}, "core modules that need ROS:\n" + "\n".join(
        f"  {k}: {v}" for k, v in failed.items())


def test_the_blocker_blocks():
    out = subprocess.run([sys.executable, "-c", IMPORT_WITHOUT_ROS, json.dumps(BLOCKED),
                          json.dumps(["omni_common.conversions", "omni_common.node"])],
                         capture_output=True, text=True, timeout=120, check=True)
    failed = json.loads(out.stdout.strip().splitlines()[-1])
    assert set(failed) == {"omni_common.conversions", "omni_common.node"}
