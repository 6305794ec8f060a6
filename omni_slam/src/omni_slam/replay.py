"""Offline replay of a laser log through the particle filter, as GMapping's ``replay`` tool.

``replay`` first turns the log's wheel odometry into scan-matched odometry
(:mod:`omni_slam.frontend`, on by default), then runs :class:`omni_slam.rbpf.GridSlamProcessor`
over every reading and returns a pose for EVERY reading: the final best particle's trajectory at
the updated readings and, for the readings in between, that trajectory's previous pose moved by
the (scan-matched) odometry since it. ``write_outputs`` writes DIR/trajectory.txt
(``timestamp x y theta``), DIR/map.pgm/.yaml/.png, DIR/trajectory.png (the map with the
trajectory in red) and DIR/stats.json.

The replay defaults, one set for every log, are slam_gmapping's ROS defaults (30 particles,
linearUpdate 1.0 m, angularUpdate 0.5 rad, delta 0.05 m, srr/srt/str/stt, ...) except:

- scan-matched odometry (``REPLAY_FRONTEND``): wheel odometry places every reading between two
  filter updates, and its heading error between readings is larger than the scan matcher's;
  matching each reading against its last key scans removes most of it. Its pull towards the
  wheel odometry (``linearOdometryReliability``) keeps it from sliding along featureless
  corridors, where a scan constrains the pose across the corridor only;
- ``sigma`` 0.002 instead of 0.05: GMapping divides d^2 by sigma directly, so 0.05 is a Gaussian
  of std 0.16 m, far too flat to place a scan to centimetres;
- ``linearOdometryReliability`` 3 (GMapping's internal odometry gain, 0 there): in a featureless
  corridor the hill climber otherwise drifts towards the better-mapped region behind the robot,
  shrinking the corridor;
- no proposal sampling (``llsamplerange`` = ``lasamplerange`` = 0, i.e. the optimum, as ROS
  gmapping does): the sampled poses add millimetres of noise to every update;
- ``trace_free``: particle maps count the beams crossing a cell, so moving people are cleared.

maxRange/maxUrange come from the log (largest range minus 1 cm), as the node's come from
``range_max``. What each choice measured on the Intel log is in the README ("SLAM").
"""
from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from omni_common.se2 import compose, relative
from omni_slam.carmen import LaserReading
from omni_slam.frontend import ScanOdometryParams, scan_odometry
from omni_slam.grid import CountGrid
from omni_slam.map_io import save_map, save_png, save_trajectory_png
from omni_slam.params import GMappingParams
from omni_slam.rbpf import GridSlamProcessor

REPLAY_PARAMS = GMappingParams(sigma=0.002, linearOdometryReliability=3.0, llsamplerange=0.0,
                               lasamplerange=0.0, trace_free=True)
REPLAY_FRONTEND = ScanOdometryParams(linearOdometryReliability=100.0)


@dataclass
class ReplayResult:
    stamps: np.ndarray          # [s] (M,)
    poses: np.ndarray           # (M, 3) laser poses in the map frame
    odometry: np.ndarray        # (M, 3) the odometry the filter used (scan-matched or the log's)
    processor: GridSlamProcessor
    stats: dict


def replay(readings: list[LaserReading], params: GMappingParams = REPLAY_PARAMS,
           progress: bool = False,
           frontend: ScanOdometryParams | None = REPLAY_FRONTEND) -> ReplayResult:
    """Run the filter over ``readings`` (one laser geometry); pose of every reading.

    With ``frontend`` (None: off) the filter works on scan-matched odometry instead of the log's.
    """
    if not readings:
        raise ValueError("the log has no laser readings")
    angles = readings[0].angles
    for i, r in enumerate(readings):
        if len(r.ranges) != len(angles):
            raise ValueError(f"reading {i} has {len(r.ranges)} beams, the first had {len(angles)}")
    if params.maxRange is None:
        params = params.resolve_ranges(_largest_range(readings))
    t0 = time.perf_counter()
    stats: dict = {}
    if frontend is not None:
        odom, front = scan_odometry(_progress(readings, progress, "scan odometry"), angles,
                                    frontend, params.maxRange, params.maxUrange)
        readings = [dataclasses.replace(r, odom=o) for r, o in zip(readings, odom, strict=True)]
        stats["frontend"] = {"wall_s": time.perf_counter() - t0, "trusted": front.trusted,
                             "untrusted": front.untrusted, **dataclasses.asdict(frontend)}
    gsp = GridSlamProcessor(params, angles, np.random.default_rng(params.seed))
    last_update = np.empty(len(readings), dtype=np.int64)
    for i, r in enumerate(_progress(readings, progress, "particle filter")):
        gsp.process(r.odom, r.ranges, r.stamp)
        last_update[i] = gsp.count - 1
    wall = time.perf_counter() - t0
    poses = place_readings(gsp, readings, last_update)
    stamps = np.array([r.stamp for r in readings])
    stats.update({"wall_s": wall, "data_s": float(stamps[-1] - stamps[0]),
                  "readings": len(readings), "updates": gsp.count,
                  "particles": params.particles, "resamples": gsp.resamples,
                  "params": dataclasses.asdict(params)})
    odometry = np.array([r.odom for r in readings])
    return ReplayResult(stamps, poses, odometry, gsp, stats)


def place_readings(gsp: GridSlamProcessor, readings: list[LaserReading],
                   last_update: np.ndarray) -> np.ndarray:
    """Poses of all readings: best trajectory at updates, odometry from it in between."""
    _, traj = gsp.best_trajectory()
    odom = np.array([r.odom for r in readings])  # the odometry the filter was given
    update_reading = np.flatnonzero(np.diff(np.concatenate([[-1], last_update])) > 0)
    k = np.maximum(last_update, 0)
    base = traj[k]
    odom_at = odom[update_reading[k]]
    return compose(base, relative(odom_at, odom))


def best_map_cropped(gsp: GridSlamProcessor, margin: float = 1.0) -> CountGrid:
    """The best particle's map on the bounding box of what its trajectory saw (+ margin [m])."""
    p = gsp.params
    idx, traj = gsp.best_trajectory()
    lo, hi = traj[:, :2].min(axis=0), traj[:, :2].max(axis=0)
    for k, pose in zip(idx, traj, strict=True):
        r = np.minimum(gsp.readings[k], p.maxUrange)
        ok = np.isfinite(r) & (r > 0) & (gsp.readings[k] <= p.maxRange)
        a = pose[2] + gsp.angles[ok]
        pts = pose[:2] + r[ok, None] * np.stack([np.cos(a), np.sin(a)], axis=1)
        if len(pts):
            lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
    lo = np.maximum(lo - margin, (p.xmin, p.ymin))
    hi = np.minimum(hi + margin, (p.xmax, p.ymax))
    start = np.floor((lo - (p.xmin, p.ymin)) / p.delta) * p.delta + (p.xmin, p.ymin)
    n = np.ceil((hi - start) / p.delta).astype(int)
    return gsp.best_map(CountGrid(start[0], start[1], n[0], n[1], p.delta))


def write_outputs(result: ReplayResult, out_dir) -> Path:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with (out / "trajectory.txt").open("w") as f:
        for t, (x, y, th) in zip(result.stamps, result.poses, strict=True):
            f.write(f"{t:.6f} {x:.6f} {y:.6f} {th:.6f}\n")
    grid = best_map_cropped(result.processor)
    data = grid.to_ternary(result.processor.params.occ_thresh)
    save_map(out / "map", data, grid.delta, (grid.xmin, grid.ymin, 0.0))
    save_png(out / "map.png", data)
    save_trajectory_png(out / "trajectory.png", data, grid.delta, (grid.xmin, grid.ymin),
                        result.poses[:, :2])  # log order: the Intel log's stamps go back 631 times
    (out / "stats.json").write_text(json.dumps(result.stats, indent=1) + "\n")
    return out


def _largest_range(readings: list[LaserReading]) -> float:
    """The log's range_max stand-in: its largest finite range [m]."""
    return max(float(np.max(r.ranges[np.isfinite(r.ranges)], initial=0.0)) for r in readings)


def _progress(items, enabled: bool, desc: str):
    if not enabled:
        return items
    from tqdm import tqdm
    return tqdm(items, desc=desc, unit="scan", mininterval=1.0)
