"""The SLAM pipeline shared by ``slam_gmapping`` and ``slam_replay``: front end, then the filter.

Each reading's wheel odometry (the laser pose in the odom frame) goes through the scan-matched
odometry front end (:mod:`omni_slam.frontend.scan_odometry`, unless ``frontend`` is false), and the
particle
filter (:mod:`omni_slam.filter.rbpf`) works on the corrected odometry, moving its particles with the
front end's covariance scaled by ``frontend_noise``. ``map -> odom`` is computed against the
raw odometry, as slam_gmapping's: the best particle's laser pose composed with the inverse of
the raw odometry pose of the same reading, so that odom -> base (from the wheels) followed by
map -> odom puts the robot where the filter does.
"""
from __future__ import annotations

import numpy as np

from omni_common.se2 import compose, inverse
from omni_slam.filter.grid import TrajectoryMap, extent_geometry
from omni_slam.filter.motion import MotionModel
from omni_slam.filter.rbpf import GridSlamProcessor
from omni_slam.frontend.scan_odometry import ScanOdometry
from omni_slam.loops.closer import LoopCloser
from omni_slam.params import GMappingParams


class SlamPipeline:
    def __init__(self, params: GMappingParams, angles: np.ndarray, rng: np.random.Generator):
        self.params = params
        self.filter = GridSlamProcessor(params, angles, rng)
        self.front = ScanOdometry(params, angles, params.maxUrange) if params.frontend else None
        self.loops = LoopCloser(params) if params.loop_closure else None
        self.corrected: np.ndarray | None = None   # the odometry the filter got, last reading
        self.map_to_odom = np.zeros(3)
        self.kept: TrajectoryMap | None = None  # the published map, kept (map_data)

    def reconfigure(self, params: GMappingParams) -> None:
        """Parameters from the next reading on (dynamic_reconfigure): the filter's, the front
        end's odometry model (srr..stt) and its thresholds, the loop closer's; what the
        components were built on (particles, map extent, the front end's window) stays."""
        self.params = params
        self.filter.reconfigure(params)
        if self.front is not None:
            self.front.params = params
            self.front.odometry_model = MotionModel(params.srr, params.srt, params.str, params.stt)
        if self.loops is not None:
            self.loops.params = params
        self.kept = None  # the ranges or occ_thresh may have changed

    def process(self, odom_pose, ranges: np.ndarray, stamp: float,
                angles: np.ndarray | None = None) -> bool:
        """One reading: raw laser pose in the odom frame, ranges [m], time [s]. True if updated.

        ``angles``: the reading's beam angles when they are not the pipeline's (see
        :meth:`omni_slam.filter.rbpf.GridSlamProcessor.process`).
        """
        odom_pose = np.asarray(odom_pose, dtype=np.float64)
        cov = weak = None
        if self.front is None:
            corrected = odom_pose
        else:
            step = self.front.process(odom_pose, ranges, angles)
            corrected = step.pose
            cov = step.cov * self.params.frontend_noise ** 2
            if self.params.frontend_hold_degenerate:
                weak = step.weak
        self.corrected = corrected
        updated = self.filter.process(corrected, ranges, stamp, motion_cov=cov, angles=angles,
                                      weak=weak)
        if updated and self.loops is not None:
            self.loops.after_update(self.filter)
        if updated:
            best = self.filter.poses[self.filter.best_index()]
            self.map_to_odom = compose(best, inverse(odom_pose))
        return updated

    def best_trajectory(self) -> tuple[np.ndarray, np.ndarray]:
        """(scan indices into the filter's readings, laser poses (K, 3)) of the best particle,
        smoothed with the loop closures found
        (:meth:`omni_slam.loops.closer.LoopCloser.smoothed`)."""
        if self.loops is None:
            return self.filter.best_trajectory()
        chain, poses = self.loops.smoothed(self.filter)
        return self.filter.trajectories.reading[chain], poses

    def best_map(self, grid=None):
        """The map of :meth:`best_trajectory` (see GridSlamProcessor.best_map)."""
        return self.filter.best_map(grid, self.best_trajectory())

    def map_data(self) -> tuple[np.ndarray, tuple[float, float]]:
        """(ternary data (ny, nx) int8, (xmin, ymin) [m]) of :meth:`best_map`'s grid at
        ``occ_thresh``, kept from the last call and traced again where it changed only
        (:class:`omni_slam.filter.grid.TrajectoryMap`; the same cells as ``best_map().to_ternary``).
        The data is the kept array: copy it to keep it."""
        f, p = self.filter, self.params
        if self.kept is None:
            self.kept = TrajectoryMap(p.maxRange, p.maxUrange, p.clear_no_return, p.occ_thresh)
        geometry = extent_geometry(*f.maps.extent, p.delta)
        readings, poses = self.best_trajectory()
        data = self.kept.update(geometry, readings, poses, lambda k: f.reading_angles[k],
                                lambda k: f.readings[k])
        return data, geometry[:2]

    def stats(self) -> dict:
        f = self.front
        out = {"updates": self.filter.count, "resamples": self.filter.resamples}
        if self.loops is not None:
            out["loops"] = self.loops.stats()
        if f is not None:
            out["frontend"] = {"trusted": f.trusted, "untrusted": f.untrusted,
                               "degenerate": f.degenerate, "coarse_searches": f.coarse}
        return out
