"""dropins/: the packages under ROS's names are thin launchers of the workspace's nodes.

Each folder is a catkin package of ROS's name (package.xml, CMakeLists.txt) whose executables
only import a workspace node's ``main`` and run it; the executables ROS users call exist
(map_server: map_server, map_saver; gmapping: slam_gmapping; amcl: amcl; move_base: move_base).
"""
from __future__ import annotations

import ast
import importlib
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

DROPINS = Path(__file__).resolve().parents[2] / "dropins"
ROS_EXECUTABLES = {"map_server": {"map_server", "map_saver"}, "gmapping": {"slam_gmapping"},
                   "amcl": {"amcl"}, "move_base": {"move_base"}}


@pytest.mark.parametrize("pkg", sorted(ROS_EXECUTABLES))
def test_package_under_ros_name(pkg):
    root = DROPINS / pkg
    assert ET.parse(root / "package.xml").getroot().findtext("name") == pkg
    assert f"project({pkg})" in (root / "CMakeLists.txt").read_text()
    assert {p.name for p in (root / "nodes").iterdir()} >= ROS_EXECUTABLES[pkg]


@pytest.mark.parametrize("node", sorted(p for p in DROPINS.glob("*/nodes/*")),
                         ids=lambda p: f"{p.parent.parent.name}/{p.name}")
def test_launcher_only_runs_a_workspace_node(node):
    assert os.access(node, os.X_OK)
    text = node.read_text()
    assert text.startswith("#!/usr/bin/env python3\n")
    tree = ast.parse(text)
    imports = [n for n in tree.body if isinstance(n, ast.ImportFrom)]
    assert [n.names[0].name for n in imports if n.module != "sys"] == ["main"]
    module = next(n.module for n in imports if n.names[0].name == "main")
    assert module.split(".")[0] in {"omni_slam", "omni_navigation"}
    assert callable(importlib.import_module(module).main)
    defs = [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.ClassDef))]
    assert defs == [], "no code of its own in a launcher"
