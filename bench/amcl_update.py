"""Benchmark of the AMCL hot path: likelihood-field weighting of 3,000 particles x 180 beams.

Prints one JSON line: median / p90 [ms] of the laser update (the target is a median <= 10 ms),
and medians of the motion update, the KLD resampling, a whole filter update (motion, laser,
resampling, clusters) and of the beam model's update (ray casting, for comparison), on a
400 x 400 map (0.05 m) with maze-like walls and a full-circle 360-beam scan (inf for no return
on the beams not selected). Wall times depend on the machine's load (run it on a quiet
machine); cpu_median_ms is the process's CPU time for the laser update (all threads).
Usage: .venv/bin/python bench/amcl_update.py [--repeat N]
"""
import argparse
import json
import time

import numpy as np

from omni_navigation.amcl.localizer import Localizer
from omni_navigation.amcl.map_model import OccupancyMap
from omni_navigation.amcl.params import AmclParams
from omni_navigation.amcl.sensor_models import BeamModel, Scan, prepare_scan


def maze_map(size=400, res=0.05):
    data = np.zeros((size, size), dtype=np.int8)
    data[[0, -1], :] = data[:, [0, -1]] = 100
    rng = np.random.default_rng(0)
    for _ in range(25):  # wall segments 1.5 - 4 m long, axis aligned
        i, j, n = rng.integers(10, size - 10), rng.integers(10, size - 10), rng.integers(30, 80)
        if rng.random() < 0.5:
            data[i, j:j + n] = 100
        else:
            data[i:i + n, j] = 100
    return OccupancyMap(data, res, -size * res / 2, -size * res / 2)


def timed(fn, repeat):
    """(median, p90) wall time and median CPU time of this process [ms]."""
    wall, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(1e3 * (time.perf_counter() - t))
        cpu.append(1e3 * (time.process_time() - c))
    return float(np.median(wall)), float(np.percentile(wall, 90)), float(np.median(cpu))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=50)
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    params = AmclParams(min_particles=3000, max_particles=3000, laser_max_beams=180,
                        update_min_d=0.1,
                        laser_max_range=5.0, odom_model_type="omni-corrected",
                        resample_interval=1).validate()
    loc = Localizer(params, maze_map(), np.random.default_rng(2))
    loc.init_pose((0.0, 0.0, 0.0), np.diag([4.0, 4.0, 1.0]))
    ranges = rng.uniform(0.3, 4.9, 360)
    ranges[1::2] = np.inf  # the beams not selected: no return
    scan = Scan(ranges, -np.pi + np.arange(360) * np.pi / 180, 0.12, 5.0, (-0.007, 0.0, 0.0))
    beams = prepare_scan(scan, 180)
    poses = loc.pf.poses.copy()
    model = loc.laser_model
    model.log_likelihood(poses, beams)  # tables built once per map
    laser = timed(lambda: model.log_likelihood(poses, beams), args.repeat)
    motion = timed(lambda: loc.motion_model.sample(poses, (0, 0, 0), (0.1, 0.05, 0.1), rng),
                   args.repeat)

    def resample():
        loc.pf.poses, loc.pf.weights = poses.copy(), np.full(3000, 1 / 3000)
        loc.pf.resample()

    resampling = timed(resample, args.repeat)
    odom = [np.zeros(3)]

    def full_update():
        odom[0] = odom[0] + (0.15, 0.0, 0.0)
        loc.pf.poses, loc.pf.weights = poses.copy(), np.full(3000, 1 / 3000)
        loc.process_scan(odom[0], scan)

    full = timed(full_update, args.repeat)
    beam_model = BeamModel(loc.occ_map)
    beam = timed(lambda: beam_model.log_likelihood(poses, beams), 3)
    print(json.dumps({
        "median_ms": round(laser[0], 2), "p90_ms": round(laser[1], 2),
        "cpu_median_ms": round(laser[2], 2),
        "particles": len(poses), "beams": int((beams.ranges < beams.range_max).sum()),
        "target_ms": 10.0, "motion_median_ms": round(motion[0], 2),
        "resample_median_ms": round(resampling[0], 2),
        "full_update_median_ms": round(full[0], 2), "beam_model_median_ms": round(beam[0], 1),
    }))


if __name__ == "__main__":
    main()
