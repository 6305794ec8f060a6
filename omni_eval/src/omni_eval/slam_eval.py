"""Command-line tool ``slam_eval`` (no ROS master needed).

``rosrun omni_eval slam_eval TRAJECTORY RELATIONS [--within]`` (also ``rosrun omni_slam
slam_eval``, its earlier name) prints the Kuemmerle et al. metric
(:mod:`omni_eval.trajectory_metrics`) of a trajectory file (``timestamp x y theta`` lines, as
``slam_replay`` writes) against ground-truth relations as one JSON line (--within: only the
relations inside the trajectory's time span, for a replay of part of a log).
Exit status: 0 ok, 1 unreadable input (the message names the file and the cause), 2 bad
arguments.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from omni_eval.trajectory_metrics import metric, read_relations, read_trajectory


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="slam_eval", description="Kuemmerle et al. 2009 metric")
    ap.add_argument("trajectory", type=Path)
    ap.add_argument("relations", type=Path)
    ap.add_argument("--within", action="store_true",
                    help="only the relations whose two stamps lie within the trajectory's span")
    ns = ap.parse_args(argv)
    try:
        stamps, poses = read_trajectory(ns.trajectory)
        relations = read_relations(ns.relations)
        if ns.within:
            inside = (relations[:, :2] >= stamps.min()) & (relations[:, :2] <= stamps.max())
            relations = relations[inside.all(axis=1)]
        result = metric(stamps, poses, relations)
    except ValueError as e:
        print(f"slam_eval: {e}", file=sys.stderr)
        return 1
    print(json.dumps(result))
    return 0
