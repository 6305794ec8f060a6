"""Benchmark of one DWA control cycle, omni profile (every sample of its 9 x 9 x 11 window).

The local costmap is the omni profile's rolling 3 x 3 m window (obstacle + inflation layers,
the real footprint) around a robot in a 0.9 m wide corridor, filled from a simulated 360-beam
scan; the robot moves at (0.3, 0.1, 0.2) so the dynamic window is full; the plan runs down the
corridor and turns right through an opening in its wall. Prints one JSON line: median / p90
[ms] of compute_velocity (target median <= 20 ms; wall time, and CPU time, which other load
on the machine disturbs less), the samples per cycle and how many survived the critics.
Usage: .venv/bin/python bench/dwa.py [--repeat N]
"""
import argparse
import json
import time
from pathlib import Path

import numpy as np
import yaml

from omni_navigation.costmap import Observation, build_costmap
from omni_navigation.costmap.config import from_mapping
from omni_navigation.dwa import ALIASES, DWAParams, DWAPlanner

REPO = Path(__file__).resolve().parents[1]
PROFILE = REPO / "omni_navigation" / "config" / "omni"


def local_costmap():
    common = yaml.safe_load((PROFILE / "costmap_common_params.yaml").read_text())
    local = yaml.safe_load((PROFILE / "local_costmap_params.yaml").read_text())["local_costmap"]
    params, lc = build_costmap({**common, **local})
    # corridor walls at y = +-0.45, the right one open for x in 0.6 .. 1.5; an end wall at
    # x = 1.5: scan points in odom from a sensor at the origin
    ang = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r_side = np.where(np.abs(dirs[:, 1]) > 1e-9, 0.45 / np.abs(dirs[:, 1]), np.inf)
        x_side = r_side * dirs[:, 0]
        r_side = np.where((dirs[:, 1] < 0) & (x_side > 0.6) & (x_side < 1.5), np.inf, r_side)
        r_end = np.where(dirs[:, 0] > 1e-9, 1.5 / dirs[:, 0], np.inf)
    r = np.minimum(np.minimum(r_side, r_end), 5.0)
    pts = dirs * r[:, None]
    lc.layer("obstacle_layer").add_observation("scan", Observation(
        (0.0, 0.0), pts[r < 5.0], clear_points=pts, obstacle_range=2.5, raytrace_range=3.0,
        marking=True, clearing=True))
    lc.update_map(0.0, 0.0, 0.0)
    return lc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=50)
    args = ap.parse_args()
    lc = local_costmap()
    dwa_dict = yaml.safe_load((PROFILE / "dwa_local_planner_params.yaml").read_text())
    params = from_mapping(DWAParams, dwa_dict["DWAPlannerROS"], aliases=ALIASES)
    dwa = DWAPlanner(params)
    plan = np.stack([np.linspace(0, 1.0, 21), np.zeros(21), np.zeros(21)], axis=1)
    plan = np.vstack([plan, np.stack([np.full(30, 1.05), np.linspace(-0.05, -1.5, 30),
                                      np.full(30, -1.57)], axis=1)])
    dwa.set_plan(plan)
    circ = int(lc.layer("inflation_layer").cost_for_distance(lc.circumscribed_radius))
    pose, vel = (0.0, 0.0, 0.0), (0.3, 0.1, 0.2)
    res = dwa.compute_velocity(lc.master, lc.footprint, circ, pose, vel)  # warm-up (numba)
    times, cpu = [], []
    for _ in range(args.repeat):
        t, c = time.perf_counter(), time.process_time()
        res = dwa.compute_velocity(lc.master, lc.footprint, circ, pose, vel)
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    ms = 1000 * np.array(times)
    print(json.dumps({"median_ms": round(float(np.median(ms)), 2),
                      "p90_ms": round(float(np.percentile(ms, 90)), 2),
                      "cpu_median_ms": round(1000 * float(np.median(cpu)), 2),
                      "samples": int(len(res.costs)), "valid": int((res.costs >= 0).sum()),
                      "reason": res.reason,
                      "twist": [round(float(v), 3) for v in res.twist]}))


if __name__ == "__main__":
    main()
