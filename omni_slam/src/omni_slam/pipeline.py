"""The SLAM pipeline shared by ``slam_gmapping`` and ``slam_replay``: front end, then the filter.

Each reading's wheel odometry (the laser pose in the odom frame) goes through the scan-matched
odometry front end (:mod:`omni_slam.frontend.scan_odometry`, unless ``frontend`` is false),
and the particle filter (:mod:`omni_slam.filter.rbpf`) works on the corrected odometry, moving
its particles with the front end's covariance scaled by ``frontend_noise``. After each filter
update the loop closer (:mod:`omni_slam.loops.closer`) reads the best trajectory
(:class:`omni_slam.loops.closer.BestTrajectory`) and the filter adopts the correction it finds;
:meth:`SlamPipeline.process` says what it did in a :class:`StepReport`. ``map -> odom`` is
computed against the raw odometry, as slam_gmapping's: the best particle's laser pose composed
with the inverse of the raw odometry pose of the same reading, so that odom -> base (from the
wheels) followed by map -> odom puts the robot where the filter does.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import compose, inverse
from omni_common.timing import clock, elapsed
from omni_slam.filter.grid import TrajectoryMap, extent_geometry
from omni_slam.filter.rbpf import GridSlamProcessor
from omni_slam.frontend.scan_odometry import ScanOdometry
from omni_slam.loops.closer import BestTrajectory, LoopCloser
from omni_slam.params import GMappingParams


@dataclass(frozen=True)
class StepReport:
    """What :meth:`SlamPipeline.process` did with one reading."""

    updated: bool           # the filter took the scan (moved, turned or waited enough)
    update: int             # filter updates so far
    loop_closed: bool       # a loop closure corrected the best trajectory (the map moved)
    correction: tuple[float, float] = (0.0, 0.0)  # [m, rad] that correction's size, if one
    closures: int = 0       # loop closures so far
    loop_edges: int = 0     # loop edges kept so far
    entropy: float = 0.0    # [nats] of the particle weights after the update (0 if none)
    wall_s: float = 0.0     # [s] the step's wall time
    cpu_s: float = 0.0      # [s] ... its CPU time (this thread)


class SlamPipeline:
    def __init__(self, params: GMappingParams, angles: np.ndarray, rng: np.random.Generator):
        self.params = params
        f = params.filter
        self.filter = GridSlamProcessor(f, angles, rng)
        self.front = (ScanOdometry(params.frontend, f.motion_model(), angles, f.maxUrange)
                      if params.frontend.frontend else None)
        self.loops = (LoopCloser(params.loops, f.maxUrange, params.frontend.frontend_degeneracy)
                      if params.loops.loop_closure else None)
        self.corrected: np.ndarray | None = None   # the odometry the filter got, last reading
        self.map_to_odom = np.zeros(3)
        self.kept: TrajectoryMap | None = None  # the published map, kept (map_data)

    def reconfigure(self, params: GMappingParams) -> None:
        """Parameters from the next reading on (dynamic_reconfigure): the filter's, the front
        end's odometry model (srr..stt) and its thresholds, the loop closer's; what the
        components were built on (particles, map extent, the front end's window) stays."""
        self.params = params
        self.filter.reconfigure(params.filter)
        if self.front is not None:
            self.front.params = params.frontend
            self.front.odometry_model = params.filter.motion_model()
        if self.loops is not None:
            self.loops.params = params.loops
        self.kept = None  # the ranges or occ_thresh may have changed

    def process(self, odom_pose, ranges: np.ndarray, stamp: float,
                angles: np.ndarray | None = None) -> StepReport:
        """One reading: raw laser pose in the odom frame, ranges [m], time [s].

        ``angles``: the reading's beam angles when they are not the pipeline's (see
        :meth:`omni_slam.filter.rbpf.GridSlamProcessor.process`).
        """
        start = clock()
        odom_pose = np.asarray(odom_pose, dtype=np.float64)
        corrected, cov, weak = self._front_end(odom_pose, ranges, angles)
        self.corrected = corrected
        updated = self.filter.process(corrected, ranges, stamp, motion_cov=cov, angles=angles,
                                      weak=weak)
        if not updated:
            return StepReport(False, self.filter.count, False, *self._loop_counts(),
                              0.0, *elapsed(start))
        closed = self._close_loop()
        best = self.filter.poses[self.filter.best_index()]
        self.map_to_odom = compose(best, inverse(odom_pose))
        correction = tuple(float(c) for c in self.loops.last_correction) if closed else (0.0, 0.0)
        return StepReport(True, self.filter.count, closed, correction, *self._loop_counts(),
                          self.filter.entropy(), *elapsed(start))

    def _front_end(self, odom_pose: np.ndarray, ranges: np.ndarray, angles):
        """(odometry for the filter, its motion covariance or None, weak direction or None)."""
        if self.front is None:
            return odom_pose, None, None
        step = self.front.process(odom_pose, ranges, angles)
        cov = step.cov * self.params.frontend.frontend_noise ** 2
        return step.pose, cov, step.weak if self.params.frontend.frontend_hold_degenerate else None

    def _close_loop(self) -> bool:
        """After a filter update: a loop closure found on the best trajectory, adopted by every
        particle (:meth:`omni_slam.filter.rbpf.GridSlamProcessor.adopt`)."""
        if self.loops is None:
            return False
        best = self.best_view()
        corrected = self.loops.after_update(best)
        if corrected is None:
            return False
        self.filter.adopt(best.nodes, corrected)
        return True

    def _loop_counts(self) -> tuple[int, int]:
        return (0, 0) if self.loops is None else (self.loops.closures, len(self.loops.edges))

    def best_view(self) -> BestTrajectory:
        """The best particle's trajectory as the loop closer reads it (arrays read-only)."""
        f = self.filter
        tr = f.trajectories
        nodes = tr.chain(int(f.node[f.best_index()]))
        arrays = [nodes, tr.pose[nodes], tr.reading[nodes], tr.cov[nodes]]
        for a in arrays:
            a.flags.writeable = False
        return BestTrajectory(*arrays, f.readings, f.reading_angles, f.reading_odometry, f.count)

    def best_trajectory(self) -> tuple[np.ndarray, np.ndarray]:
        """(scan indices into the filter's readings, laser poses (K, 3)) of the best particle,
        smoothed with the loop closures found
        (:meth:`omni_slam.loops.closer.LoopCloser.smoothed`)."""
        if self.loops is None:
            return self.filter.best_trajectory()
        best = self.best_view()
        return best.scans.copy(), self.loops.smoothed(best)

    def best_map(self, grid=None):
        """The map of :meth:`best_trajectory` (see GridSlamProcessor.best_map)."""
        return self.filter.best_map(grid, self.best_trajectory())

    def map_data(self) -> tuple[np.ndarray, tuple[float, float]]:
        """(ternary data (ny, nx) int8, (xmin, ymin) [m]) of :meth:`best_map`'s grid at
        ``occ_thresh``, kept from the last call and traced again where it changed only
        (:class:`omni_slam.filter.grid.TrajectoryMap`; the same cells as
        ``best_map().to_ternary``). The data is the kept array: copy it to keep it."""
        f, p = self.filter, self.params.filter
        if self.kept is None:
            self.kept = TrajectoryMap(p.maxRange, p.maxUrange, p.clear_no_return,
                                      self.params.node.occ_thresh)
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
