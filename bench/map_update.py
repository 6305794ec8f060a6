"""Benchmark of one global-costmap update after the SLAM map changed in a 10 x 10 m region, in a
10 x 10 m map and in a 100 x 100 m map (0.05 m cells: 40,000 and 4,000,000 cells).

The costmap is the global costmap of mapping.launch's explorer (the omni profile's files and
move_base_explore.yaml: static, obstacle and inflation layers, inflation 0.6 m, factor 5, the
real footprint, subscribe_to_updates; no scans; the robot in the changed region). Each timed
update runs what move_base's costmap does from the message on: deserialise it, take it into the
static layer, one update cycle, and the ``costmap_updates`` message of the cells it recomputed:

- ``whole``: the whole /map, read as costmap_2d's StaticLayer::incomingMap does (every cell
  re-read and marked: ``set_map(..., incremental=False)``), the baseline the issue measured;
- ``window``: the map_msgs/OccupancyGridUpdate of the changed window on /map_updates
  (``subscribe_to_updates``), only its cells re-read and re-inflated;
- ``diff``: the whole /map again, compared with the current one first (ours): only the cells
  that differ are re-read.

The maps alternate between two versions, so every update changes the whole region. The SLAM
side's cost is timed too: serialising the whole map against finding the changed window and
serialising it. All in one process, medians of ``--repeat`` runs. Prints one JSON line: times
[ms], ratios (``window_100_over_10``: the issue's target is at most 2), cells.
Usage: .venv/bin/python bench/map_update.py [--repeat N]
"""
import argparse
import io
import json
import time
from pathlib import Path

import numpy as np
import rospy
import yaml

from omni_common.conversions import (
    OccupancyGridArray,
    OccupancyGridUpdateArray,
    grid_from_msg,
    grid_to_msg,
    grid_update_msg,
)
from omni_navigation.costmap import build_costmap
from omni_navigation.costmap.conversions import occupancy_update_msg, update_from_msg
from omni_slam.map_updates import MapUpdatePolicy

RES = 0.05  # [m]
REGION = 200  # [cells] the changed region: 10 x 10 m
PROFILE = Path(__file__).resolve().parents[1] / "omni_navigation" / "config" / "omni"
STAMP = rospy.Time(1)


def walls(rng, n: int, count: int) -> np.ndarray:
    """int8 map of n x n cells: unknown border, free inside, ``count`` random wall segments."""
    data = np.full((n, n), -1, dtype=np.int8)
    data[10:-10, 10:-10] = 0
    for _ in range(count):
        i, j, k = rng.integers(10, n - 10), rng.integers(10, n - 10), rng.integers(20, 120)
        if rng.random() < 0.5:
            data[i:i + 2, j:j + k] = 100
        else:
            data[i:i + k, j:j + 2] = 100
    return data


def two_maps(n: int, seed: int = 0):
    """(map a, map b differing from a in the central REGION x REGION window, window)."""
    rng = np.random.default_rng(seed)
    a = walls(rng, n, n * n // 4000)
    x0 = y0 = (n - REGION) // 2
    b = a.copy()
    b[y0:y0 + REGION, x0:x0 + REGION] = walls(rng, REGION + 20, 40)[10:-10, 10:-10]
    b[y0:y0 + REGION, [x0, x0 + REGION - 1]] = 100  # the region's border differs everywhere
    b[[y0, y0 + REGION - 1], x0:x0 + REGION] = 100
    return a, b, (x0, y0, x0 + REGION, y0 + REGION)


def costmap():
    """The global costmap's parameters as roslaunch merges the files (later keys win)."""
    params = yaml.safe_load((PROFILE / "costmap_common_params.yaml").read_text())
    for name in ("global_costmap_params.yaml", "move_base_explore.yaml"):
        for key, value in yaml.safe_load((PROFILE / name).read_text())["global_costmap"].items():
            merged = isinstance(value, dict) and isinstance(params.get(key), dict)
            params[key] = {**params[key], **value} if merged else value
    assert params["static_layer"]["subscribe_to_updates"]
    return build_costmap(params)[1]


def wire(msg) -> bytes:
    buf = io.BytesIO()
    msg.serialize(buf)
    return buf.getvalue()


def median_ms(times) -> float:
    return round(1000.0 * float(np.median(times)), 3)


def bench_size(n: int, repeat: int) -> dict:
    """Median times [ms] of the three ways of taking one map change in, for an n x n map."""
    a, b, window = two_maps(n)
    x0, y0, x1, y1 = window
    robot = ((x0 + x1) / 2 * RES, (y0 + y1) / 2 * RES, 0.0)
    maps = [wire(grid_to_msg(m, RES, (0.0, 0.0, 0.0), "map", STAMP)) for m in (a, b)]
    updates = [wire(grid_update_msg(m[y0:y1, x0:x1], x0, y0, "map", STAMP)) for m in (a, b)]
    lc = costmap()
    static = lc.layer("static_layer")
    static.set_map(a, RES, 0.0, 0.0)
    lc.update_map(*robot)

    def whole(k, incremental):
        data, res, (ox, oy, _) = grid_from_msg(OccupancyGridArray().deserialize(maps[k]))
        static.set_map(data, res, ox, oy, incremental=incremental)

    def part(k):
        static.update_region(*update_from_msg(OccupancyGridUpdateArray().deserialize(
            updates[k])))

    ways = {"whole": lambda k: whole(k, False), "window": part, "diff": lambda k: whole(k, True)}
    out = {}
    for name, take_in in ways.items():
        times = []
        for i in range(repeat):
            start = time.perf_counter()
            take_in((i + 1) % 2)  # a -> b, b -> a, ...
            lc.update_map(*robot)
            occupancy_update_msg(lc.master, lc.last_bounds, "map", STAMP)
            times.append(time.perf_counter() - start)
        if repeat % 2:  # back to map a for the next way
            take_in(0)
            lc.update_map(*robot)
        out[name] = median_ms(times)
    out["slam_whole"], out["slam_window"] = bench_slam(a, b, repeat)
    return out


def bench_slam(a, b, repeat):
    """slam_gmapping's side: serialising the whole map, against finding the changed window
    (MapUpdatePolicy) and serialising it; median [ms] of each."""
    whole, part = [], []
    policy = MapUpdatePolicy(full_every=1000)
    policy.next(a, (0.0, 0.0, 0.0))
    for i in range(repeat):
        m = (b, a)[i % 2]
        start = time.perf_counter()
        wire(grid_to_msg(m, RES, (0.0, 0.0, 0.0), "map", STAMP))
        whole.append(time.perf_counter() - start)
        start = time.perf_counter()
        x0, y0, x1, y1 = policy.next(m, (0.0, 0.0, 0.0)).window
        wire(grid_update_msg(m[y0:y1, x0:x1], x0, y0, "map", STAMP))
        part.append(time.perf_counter() - start)
    return median_ms(whole), median_ms(part)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="runs of each way (median)")
    args = parser.parse_args()
    small, big = bench_size(REGION, args.repeat), bench_size(10 * REGION, args.repeat)
    result = {f"{way}_{size}_ms": t[way] for size, t in (("10m", small), ("100m", big))
              for way in t}
    result.update({
        "window_100_over_10": round(big["window"] / small["window"], 2),
        "diff_100_over_10": round(big["diff"] / small["diff"], 2),
        "whole_100_over_window_100": round(big["whole"] / big["window"], 1),
        "whole_100_over_diff_100": round(big["whole"] / big["diff"], 1),
        "slam_whole_over_window_100": round(big["slam_whole"] / big["slam_window"], 1),
        "target_window_100_over_10_max": 2.0,
        "cells_10m": REGION ** 2, "cells_100m": (10 * REGION) ** 2,
        "region_cells": REGION ** 2, "repeat": args.repeat})
    print(json.dumps(result))


if __name__ == "__main__":
    main()
