"""Benchmark of the global planner (omni profile: A*; and Dijkstra) on two maps.

- maze: maps/maze.yaml if it exists, else the walls of worlds/maze.world rasterised at 0.05 m;
  the omni profile's global costmap (static + inflation 0.6 m, factor 5, the real footprint);
  plans between the four navigation-test goals and the spawn (all pairs);
- big: a synthetic 2,000 x 2,000 cell map (100 x 100 m at 0.05 m) with 400 random walls,
  inflated the same way, planned corner to corner.
Prints one JSON line: medians [ms] of wall time (maze_ms, big_ms for A*, the omni profile's
planner; *_dijkstra for Dijkstra, the report profile's navfn-like planner) and of CPU time
(*_cpu_ms: less sensitive to other load on the machine), path lengths, the cells of each map.
Usage: .venv/bin/python bench/planner.py [--repeat N]
"""
import argparse
import json
import time
from pathlib import Path

import numpy as np

from omni_description.geometry import load_geometry
from omni_navigation.costmap import build_costmap
from omni_navigation.planner import GlobalPlanner, GlobalPlannerParams

REPO = Path(__file__).resolve().parents[1]
FOOTPRINT = [list(p) for p in load_geometry().footprint]  # the omni profile's footprint
POINTS = [(2.0, 3.0), (5.0, 0.0), (3.2, 5.7), (-2.5, 5.0), (-2.5, 2.0)]


def maze_occupancy(res: float = 0.05):
    """(int8 OccupancyGrid data, origin_x, origin_y) of the maze, from the map or the SDF."""
    yaml_path = REPO / "maps" / "maze.yaml"
    if yaml_path.exists():
        from omni_slam.io.map_files import load_map
        m = load_map(yaml_path)
        return m.data, m.origin[0], m.origin[1], m.resolution, str(yaml_path)
    from omni_sim.sdf_world import distance_to_walls, load_world, world_footprints
    shapes = world_footprints(load_world(REPO / "worlds" / "maze.world"))
    lo, hi = np.array([-4.6, -1.45]), np.array([6.45, 9.1])
    w, h = np.ceil((hi - lo) / res).astype(int)
    gx, gy = np.meshgrid(lo[0] + (np.arange(w) + 0.5) * res, lo[1] + (np.arange(h) + 0.5) * res)
    d = distance_to_walls(shapes, np.c_[gx.ravel(), gy.ravel()]).reshape(h, w)
    return np.where(d <= res / 2, 100, 0).astype(np.int8), lo[0], lo[1], res, "maze.world (SDF)"


def inflated(occupancy, origin_x, origin_y, res, inflation_radius: float = 0.6,
             cost_scaling_factor: float = 5.0):
    """Master costmap (static + inflation around FOOTPRINT) of an occupancy grid."""
    _, lc = build_costmap({"footprint": FOOTPRINT, "footprint_padding": 0.0,
                           "plugins": [{"name": "s", "type": "costmap_2d::StaticLayer"},
                                       {"name": "i", "type": "costmap_2d::InflationLayer"}],
                           "i": {"inflation_radius": inflation_radius,
                                 "cost_scaling_factor": cost_scaling_factor}})
    lc.layer("s").set_map(occupancy, res, origin_x, origin_y)
    lc.update_map(0.0, 0.0, 0.0)
    return lc.master


def big_occupancy(n: int = 2000, walls: int = 400, seed: int = 0):
    rng = np.random.default_rng(seed)
    data = np.zeros((n, n), dtype=np.int8)
    for _ in range(walls):
        i, j, k = rng.integers(0, n), rng.integers(0, n), rng.integers(40, 300)
        if rng.random() < 0.5:
            data[i:i + 3, j:j + k] = 100
        else:
            data[i:i + k, j:j + 3] = 100
    data[:40, :40] = 0
    data[-40:, -40:] = 0
    return data


def timed(planner, costmap, start, goal, repeat):
    """Wall and CPU times [s] of ``repeat`` plans, and the last result."""
    times, cpu, res = [], [], None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        res = planner.make_plan(costmap, start, goal)
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return times, cpu, res


def path_length(poses):
    return float(np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T))) if len(poses) else 0.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    occ, ox, oy, res, source = maze_occupancy()
    maze = inflated(occ, ox, oy, res)
    big = inflated(big_occupancy(), 0.0, 0.0, 0.05)
    out = {"maze_source": source, "maze_cells": int(maze.data.size),
           "big_cells": int(big.data.size)}
    for name, dijkstra in (("", False), ("_dijkstra", True)):
        planner = GlobalPlanner(GlobalPlannerParams(use_dijkstra=dijkstra, cost_factor=3.0))
        planner.make_plan(maze, (*POINTS[0], 0.0), (*POINTS[1], 0.0))  # numba warm-up
        maze_t, maze_c, lengths = [], [], []
        for a in POINTS:
            for b in POINTS:
                if a != b:
                    t, c, r = timed(planner, maze, (*a, 0.0), (*b, 0.0), args.repeat)
                    assert r.ok, (a, b, r.reason)
                    maze_t += t
                    maze_c += c
                    lengths.append(path_length(r.poses))
        big_t, big_c, r = timed(planner, big, (0.5, 0.5, 0.0), (99.5, 99.5, 0.0),
                                max(1, args.repeat // 2))
        assert r.ok, r.reason
        out[f"maze_ms{name}"] = round(1000 * float(np.median(maze_t)), 2)
        out[f"big_ms{name}"] = round(1000 * float(np.median(big_t)), 1)
        out[f"maze_cpu_ms{name}"] = round(1000 * float(np.median(maze_c)), 2)
        out[f"big_cpu_ms{name}"] = round(1000 * float(np.median(big_c)), 1)
        out[f"maze_mean_path_m{name}"] = round(float(np.mean(lengths)), 2)
        out[f"big_path_m{name}"] = round(path_length(r.poses), 2)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
