#!/usr/bin/env python3
"""Replay the Intel Research Lab log with slam_replay's defaults; score against intel.relations.

Prints ONE JSON line: trans_mean [m], trans_std [m], rot_mean [deg], rot_std [deg], wall_s,
cpu_s (process CPU time, both cores), data_s, realtime_factor (data_s / wall_s), updates,
particles, load_avg (1-min load average at the end: other processes sharing the CPU),
trans_p50 [m] (median translational error).
Usage: ``.venv/bin/python bench/slam_intel.py [--scans N] [--particles N] [--seed S]
[--wheel-odometry] [--out DIR]`` (--scans N replays only the first N scans and scores the relations
inside them: quick runs; --wheel-odometry: without the scan-matched odometry front end, the
baseline of the same filter on the log's own odometry).
"""
import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from omni_eval.trajectory_metrics import metric, read_relations, relation_errors
from omni_slam.io.carmen import read_carmen
from omni_slam.replay import REPLAY_PARAMS, replay, write_outputs

DATA = Path(__file__).resolve().parent / ".." / ".." / "shared" / "data" / "radish"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scans", type=int, default=0, help="only the first N scans (0: all)")
    ap.add_argument("--particles", type=int, default=REPLAY_PARAMS.filter.particles)
    ap.add_argument("--seed", type=int, default=REPLAY_PARAMS.filter.seed)
    ap.add_argument("--wheel-odometry", action="store_true", help="no scan-matched odometry")
    ap.add_argument("--out", type=Path, default=None, help="also write slam_replay's outputs")
    ns = ap.parse_args()
    lasers, _ = read_carmen(DATA / "intel.clf")
    if ns.scans:
        lasers = lasers[:ns.scans]
    relations = read_relations(DATA / "intel.relations")
    t_end = lasers[-1].stamp
    relations = relations[(relations[:, 0] <= t_end) & (relations[:, 1] <= t_end)]
    params = REPLAY_PARAMS.replace(particles=ns.particles, seed=ns.seed,
                                   frontend=not ns.wheel_odometry)
    cpu0 = time.process_time()
    result = replay(lasers, params)
    cpu = time.process_time() - cpu0
    if ns.out:
        write_outputs(result, ns.out)
    m = metric(result.stamps, result.poses, relations)
    trans, _ = relation_errors(result.stamps, result.poses, relations)
    s = result.stats
    print(json.dumps({"trans_mean": round(m["trans_mean"], 4),
                      "trans_std": round(m["trans_std"], 4),
                      "rot_mean": round(m["rot_mean"], 3), "rot_std": round(m["rot_std"], 3),
                      "relations": m["relations"], "wall_s": round(s["wall_s"], 1),
                      "cpu_s": round(cpu, 1), "data_s": round(s["data_s"], 1),
                      "realtime_factor": round(s["data_s"] / s["wall_s"], 2),
                      "updates": s["updates"], "scans": s["readings"],
                      "particles": s["particles"], "load_avg": round(os.getloadavg()[0], 2),
                      "trans_p50": round(float(np.median(trans)), 4),
                      "seed": ns.seed}))


if __name__ == "__main__":
    main()
