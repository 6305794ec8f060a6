"""Offline replay of a laser log through the SLAM pipeline, as GMapping's ``replay`` tool.

``replay`` runs :class:`omni_slam.pipeline.SlamPipeline` (the scan-matched odometry front end,
the particle filter, loop closure: the live node's pipeline) over every reading and returns a
pose for EVERY reading: the final best particle's smoothed trajectory at the updated readings
and, for the readings in between, that trajectory's previous pose moved by the (scan-matched)
odometry since it. ``write_outputs`` writes DIR/trajectory.txt (``timestamp x y theta``),
DIR/map.pgm/.yaml/.png, DIR/trajectory.png (the map with the trajectory in red) and
DIR/stats.json (the counts, the sensor profile, every parameter).

The replay defaults, one set for every log (``REPLAY_PARAMS``), are slam_gmapping's ROS
defaults (30 particles, linearUpdate 1.0 m, angularUpdate 0.5 rad, delta 0.05 m, srr/srt/str/stt,
which the front end takes as the wheel odometry's error model, ...) and the front end's and loop
closure's own defaults (:mod:`omni_slam.params`), except:

- ``sigma`` 0.002 instead of 0.05: GMapping divides d^2 by sigma directly, so 0.05 is a Gaussian
  of std 0.16 m, far too flat to place a scan to centimetres;
- ``linearOdometryReliability`` 3 (GMapping's internal odometry gain, 0 there): in a featureless
  corridor the hill climber otherwise drifts towards the better-mapped region behind the robot,
  shrinking the corridor;
- no proposal sampling (``llsamplerange`` = ``lasamplerange`` = 0, i.e. the optimum, as ROS
  gmapping does): the sampled poses add millimetres of noise to every update;
- ``trace_free``: particle maps count the beams crossing a cell, so moving people are cleared;
- ``clear_no_return``: a no-return beam marks free cells up to maxUrange (slam_gmapping drops it),
  as the development suite's figures were measured.

What derives from the log's own laser (:mod:`omni_slam.io.sensor`): maxRange (the no-return
threshold, or range_max - 0.01 where the log declares range_max, as the node does), maxUrange
(capped at ``USABLE_RANGE``), lskip at least the profile's ``match_skip``, the no-return code
and dead beams. What each choice measured is in docs/slam.md ("How the replay defaults were
chosen", "Readings with no return").
"""
from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from omni_common.grid import GridGeometry
from omni_common.se2 import beam_endpoints, compose, relative
from omni_slam.filter.grid import CountGrid
from omni_slam.filter.rbpf import GridSlamProcessor
from omni_slam.io.carmen import LaserReading
from omni_slam.io.map_files import save_map, save_png, save_trajectory_png
from omni_slam.io.sensor import SensorProfile, sensor_profile
from omni_slam.params import GMappingParams
from omni_slam.pipeline import SlamPipeline

REPLAY_PARAMS = GMappingParams.flat(sigma=0.002, linearOdometryReliability=3.0,
                                    llsamplerange=0.0, lasamplerange=0.0, trace_free=True,
                                    clear_no_return=True)
USABLE_RANGE = 30.0  # [m] maxUrange at most (omni_slam.io.sensor: far beams add time, not position)


@dataclass
class ReplayResult:
    stamps: np.ndarray          # [s] (M,)
    poses: np.ndarray           # (M, 3) laser poses in the map frame
    odometry: np.ndarray        # (M, 3) the odometry the filter used (scan-matched or the log's)
    slam: SlamPipeline
    stats: dict

    @property
    def processor(self) -> GridSlamProcessor:
        return self.slam.filter


def replay(readings: list[LaserReading], params: GMappingParams = REPLAY_PARAMS,
           progress: bool = False, as_node: bool = False) -> ReplayResult:
    """Run the pipeline over ``readings``; pose of every reading.

    maxRange / maxUrange, unless set in ``params``, come from the log's sensor profile
    (:mod:`omni_slam.io.sensor`), whose cleaning (no-return code, dead beams) is applied first;
    lskip is at least the profile's ``match_skip``.
    ``as_node``: ``params`` as slam_gmapping takes them (a rosbag of a live run replays to the
    live node's map): lskip as given, maxRange / maxUrange from the first reading's range_max
    where the log declares it, no dead beams dropped; only readings beyond the no-return
    threshold become +inf, as the node's scan conversion makes those beyond range_max.
    Readings may differ in beam count and angles (each carries its own).
    """
    if not readings:
        raise ValueError("the log has no laser readings")
    angles = readings[0].angles
    sensor = sensor_profile(readings, USABLE_RANGE)
    params, sensor = (node_params(readings, params, sensor) if as_node
                      else profile_params(params, sensor))
    t0 = time.perf_counter()
    slam = SlamPipeline(params, angles, np.random.default_rng(params.filter.seed))
    last_update = np.empty(len(readings), dtype=np.int64)
    odometry = np.empty((len(readings), 3))
    for i, r in enumerate(_progress(readings, progress, "slam")):
        own = None if r.angles is angles else r.angles
        report = slam.process(r.odom, sensor.clean(r.ranges), r.stamp, own)
        last_update[i] = report.update - 1
        odometry[i] = slam.corrected
    wall = time.perf_counter() - t0
    poses = place_readings(slam.best_trajectory()[1], odometry, last_update)
    stamps = np.array([r.stamp for r in readings])
    stats: dict = {"wall_s": wall, "data_s": float(stamps.max() - stamps.min()),
                   "readings": len(readings), "particles": params.filter.particles,
                   **slam.stats(), "sensor": sensor.as_dict(),
                   "params": params.values()}
    return ReplayResult(stamps, poses, odometry, slam, stats)


def profile_params(params: GMappingParams, sensor: SensorProfile) -> tuple:
    """(params, sensor): the ranges the params leave open from the log's profile, lskip at
    least its match_skip."""
    params = _profile_ranges(params, sensor)
    return params.replace(lskip=max(params.filter.lskip, sensor.match_skip)), sensor


def node_params(readings: list[LaserReading], params: GMappingParams,
                sensor: SensorProfile) -> tuple:
    """(params, sensor) as slam_gmapping resolves them from its first scan (``replay``'s
    ``as_node``); a log that declares no range_max keeps the profile's ranges."""
    range_max = getattr(readings[0], "range_max", None)
    params = (params.resolve_ranges(float(range_max)) if range_max
              else _profile_ranges(params, sensor))
    return params, dataclasses.replace(sensor, dead_beams=())


def _profile_ranges(params: GMappingParams, sensor: SensorProfile) -> GMappingParams:
    """maxRange / maxUrange from the log's profile where ``params`` leave them open."""
    f = params.filter
    return params.replace(
        maxRange=f.maxRange if f.maxRange is not None else sensor.max_range_param,
        maxUrange=f.maxUrange if f.maxUrange is not None else sensor.usable_range)


def place_readings(traj: np.ndarray, odom: np.ndarray, last_update: np.ndarray) -> np.ndarray:
    """Poses of all readings: the best trajectory ``traj`` (one pose per update) at updates,
    odometry from it in between.

    ``odom`` (M, 3): the odometry the filter was given, at every reading; ``last_update`` (M,):
    the index of the last update at or before each reading.
    """
    update_reading = np.flatnonzero(np.diff(np.concatenate([[-1], last_update])) > 0)
    k = np.maximum(last_update, 0)
    base = traj[k]
    odom_at = odom[update_reading[k]]
    return compose(base, relative(odom_at, odom))


def best_map_cropped(slam: SlamPipeline, margin: float = 1.0) -> CountGrid:
    """The best particle's map on the bounding box of what its trajectory saw (+ margin [m])."""
    gsp = slam.filter
    p = gsp.params
    idx, traj = slam.best_trajectory()
    lo, hi = traj[:, :2].min(axis=0), traj[:, :2].max(axis=0)
    for k, pose in zip(idx, traj, strict=True):
        r = np.minimum(gsp.readings[k], p.maxUrange)
        ok = np.isfinite(r) & (r > 0) & (gsp.readings[k] <= p.maxRange)
        pts = beam_endpoints(pose, gsp.reading_angles[k][ok], r[ok])
        if len(pts):
            lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
    lo, hi = lo - margin, hi + margin
    cells = GridGeometry(*gsp.maps.extent[:2], p.delta, 0, 0)  # aligned with the particle maps'
    start = np.array(cells.grid_to_world(*cells.world_to_cell(lo[0], lo[1])))
    n = np.maximum(np.ceil((hi - start) / p.delta).astype(int), 1)
    return slam.best_map(CountGrid(start[0], start[1], n[0], n[1], p.delta))


def write_outputs(result: ReplayResult, out_dir) -> Path:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with (out / "trajectory.txt").open("w") as f:
        for t, (x, y, th) in zip(result.stamps, result.poses, strict=True):
            f.write(f"{t:.6f} {x:.6f} {y:.6f} {th:.6f}\n")
    grid = best_map_cropped(result.slam)
    data = grid.to_ternary(result.slam.params.node.occ_thresh)
    save_map(out / "map", data, grid.delta, (grid.xmin, grid.ymin, 0.0))
    save_png(out / "map.png", data)
    save_trajectory_png(out / "trajectory.png", data, grid.delta, (grid.xmin, grid.ymin),
                        result.poses[:, :2])  # log order: the Intel log's stamps go back 631 times
    (out / "stats.json").write_text(json.dumps(result.stats, indent=1) + "\n")
    return out


def _progress(items, enabled: bool, desc: str):
    if not enabled:
        return items
    from tqdm import tqdm
    return tqdm(items, desc=desc, unit="scan", mininterval=1.0)
