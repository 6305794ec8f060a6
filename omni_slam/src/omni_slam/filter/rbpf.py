"""GMapping's GridSlamProcessor: the Rao-Blackwellised particle filter over laser poses.

Each particle holds a laser pose, an endpoint map (:class:`omni_slam.filter.tiles.TileMaps`) and a
trajectory (nodes with parent pointers, shared between particles after resampling). A scan
(laser pose from odometry in the odom frame, ranges) is processed as in GMapping:

1. every particle moves by the odometry increment with motion noise
   (:mod:`omni_slam.filter.motion`);
2. the filter updates only after ``linearUpdate`` [m] or ``angularUpdate`` [rad] of odometry
   since the last update, or ``temporalUpdate`` [s] (if >= 0), and always on the first scan;
3. on update each particle is scan-matched in its own map (:mod:`omni_slam.filter.scanmatcher`).
   With
   ``llsamplerange`` or ``lasamplerange`` > 0 the new pose is drawn from the improved proposal of
   Grisetti et al. 2007: the Gaussian fitted to likelihood x motion model evaluated on the grid of
   poses around the optimum, the weight grows by log of its normaliser. With both ranges 0 the
   pose is the optimum and the weight grows by its likelihood (the ROS gmapping behaviour);
4. weights are normalised with the gain 1 / (ogain N); when Neff < resampleThreshold N the
   particles are resampled (systematic resampling, :mod:`omni_common.resample`) and their
   weights reset; the scan is added to the maps.

The map of the best particle (largest accumulated likelihood) is rebuilt from its trajectory with
full ray tracing by :meth:`GridSlamProcessor.best_map`.
"""
from __future__ import annotations

import numpy as np

from omni_common.resample import effective_sample_size, systematic_resample
from omni_common.se2 import relative, wrap_angle
from omni_slam.filter.grid import CountGrid
from omni_slam.filter.params import FilterParams
from omni_slam.filter.scanmatcher import ScanMatcher, mapping_beams, usable_beams
from omni_slam.filter.tiles import TileMaps

MIN_MOTION_STD = (1e-3, 1e-3, 1e-3)  # [m, m, rad] floor of the proposal's motion model


class Trajectories:
    """Trajectory nodes of all particles: pose, parent node, index of the scan registered there,
    and the covariance of the odometry from the parent's scan to this one (its frame)."""

    def __init__(self, capacity: int = 1024):
        self.pose = np.zeros((capacity, 3))
        self.parent = np.full(capacity, -1, dtype=np.int64)
        self.reading = np.full(capacity, -1, dtype=np.int64)
        self.cov = np.zeros((capacity, 3, 3))
        self.size = 0

    def add(self, poses: np.ndarray, parents: np.ndarray, reading: int,
            cov: np.ndarray | None = None) -> np.ndarray:
        n = len(poses)
        if self.size + n > len(self.parent):
            cap = 2 * (self.size + n)
            self.pose = np.resize(self.pose, (cap, 3))
            self.parent = np.resize(self.parent, cap)
            self.reading = np.resize(self.reading, cap)
            self.cov = np.resize(self.cov, (cap, 3, 3))
        ids = np.arange(self.size, self.size + n)
        self.pose[ids], self.parent[ids], self.reading[ids] = poses, parents, reading
        self.cov[ids] = np.eye(3) if cov is None else cov
        self.size += n
        return ids

    def chain(self, node: int) -> np.ndarray:
        """Node ids from the root to ``node``."""
        out = []
        while node >= 0:
            out.append(node)
            node = self.parent[node]
        return np.array(out[::-1], dtype=np.int64)


def normalized_weights(log_w: np.ndarray, ogain: float) -> np.ndarray:
    """exp(gain (l - max l)) normalised, gain = 1 / (ogain N), as GMapping's normalize()."""
    gain = 1.0 / (ogain * len(log_w))
    w = np.exp(gain * (log_w - log_w.max()))
    return w / w.sum()


class GridSlamProcessor:
    def __init__(self, params: FilterParams, angles: np.ndarray, rng: np.random.Generator):
        if params.maxRange is None or params.maxUrange is None:
            raise ValueError("parameter maxRange/maxUrange: resolve them first (resolve_ranges)")
        self.angles = np.asarray(angles, dtype=np.float64)
        self.rng = rng
        self.reconfigure(params)
        p = self.params
        self.maps = TileMaps(p.particles, p.xmin, p.ymin, p.xmax, p.ymax, p.delta)
        self.trajectories = Trajectories()
        n = p.particles
        self.poses = np.zeros((n, 3))
        self.log_w = np.zeros(n)
        self.weight_sum = np.zeros(n)
        self.node = np.full(n, -1, dtype=np.int64)
        self.readings: list[np.ndarray] = []     # ranges of every update, float32
        self.reading_odometry: list[np.ndarray] = []  # the odometry pose of every update
        self.reading_angles: list[np.ndarray] = []  # their beam angles (shared arrays)
        self.odo_pose: np.ndarray | None = None
        self.odom_at_update: np.ndarray | None = None
        self.linear = self.angular = 0.0
        self.last_update_time = -np.inf
        self.count = 0
        self.neff = float(n)
        self.resamples = 0
        self.motion_cov = np.zeros((3, 3))  # of the odometry since the last update (its frame)

    def reconfigure(self, params: FilterParams) -> None:
        """Parameters for the next scan on (also dynamic_reconfigure's): the motion model, the
        scan matcher, update gating, resampling and proposal sampling; the particle count, the
        map extent and resolution are those the filter was built with."""
        self.params = p = params.validate()
        self.motion = p.motion_model()
        self.matcher = ScanMatcher(p.sigma, p.kernelSize, p.lstep, p.astep, p.iterations,
                                   p.lsigma, p.minimumScore, p.linearOdometryReliability,
                                   p.angularOdometryReliability)
        self._offsets = _proposal_offsets(p)

    # --- the filter ---
    def process(self, odom_pose, ranges: np.ndarray, stamp: float,
                motion_cov: np.ndarray | None = None, angles: np.ndarray | None = None,
                weak: np.ndarray | None = None) -> bool:
        """Process one scan: laser pose in the odom frame, ranges [m], time [s]. True if updated.

        ``motion_cov`` (3, 3): the covariance of the odometry increment since the previous scan
        (frame of the previous pose) when the odometry knows it; else the srr..stt model.
        ``angles``: this scan's beam angles when they differ from the filter's (a log whose
        scans vary in beam count).
        ``weak``: unit xy direction in the odom frame along which this scan fixes nothing (a
        corridor, from the front end): the scan match leaves the particles' predicted poses
        unchanged along it (:meth:`hold_along`).
        """
        odom_pose = np.asarray(odom_pose, dtype=np.float64)
        if self.odo_pose is None:
            self.odo_pose = odom_pose.copy()
            self.poses[:] = odom_pose
        self.poses = self.motion.sample(self.poses, self.odo_pose, odom_pose, self.rng,
                                        motion_cov)
        self.accumulate_covariance(odom_pose, motion_cov)
        self.accumulate_motion(odom_pose)
        if not self.should_update(stamp):
            return False
        self.last_update_time = stamp
        self.update_filter(odom_pose, np.asarray(ranges, dtype=np.float64),
                           self.angles if angles is None else np.asarray(angles, np.float64),
                           weak)
        self.linear = self.angular = 0.0
        self.odom_at_update = odom_pose.copy()
        self.motion_cov = np.zeros((3, 3))
        self.count += 1
        return True

    def accumulate_covariance(self, odom_pose: np.ndarray, cov: np.ndarray | None) -> None:
        """Add the increment's covariance, turned into the frame of the last update's pose."""
        if cov is None:
            cov = np.diag(self.motion.noise_std(relative(self.odo_pose, odom_pose)) ** 2)
        if self.odom_at_update is not None:
            th = self.odo_pose[2] - self.odom_at_update[2]
            c, s = np.cos(th), np.sin(th)
            rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            cov = rot @ cov @ rot.T
        self.motion_cov = self.motion_cov + cov

    def accumulate_motion(self, odom_pose: np.ndarray) -> None:
        move = odom_pose - self.odo_pose
        self.linear += float(np.hypot(move[0], move[1]))
        self.angular += abs(float(wrap_angle(move[2])))
        self.odo_pose = odom_pose.copy()

    def should_update(self, stamp: float) -> bool:
        p = self.params
        return (self.count == 0 or self.linear >= p.linearUpdate or self.angular >= p.angularUpdate
                or (p.temporalUpdate >= 0.0 and stamp - self.last_update_time > p.temporalUpdate))

    def update_filter(self, odom_pose: np.ndarray, ranges: np.ndarray,
                      angles: np.ndarray, weak: np.ndarray | None = None) -> None:
        p = self.params
        self.readings.append(ranges.astype(np.float32))
        self.reading_odometry.append(odom_pose.copy())
        self.reading_angles.append(angles)
        hits = mapping_beams(angles, ranges, p.maxRange, p.maxUrange, p.clear_no_return)
        if self.count > 0:
            beams = usable_beams(angles, ranges, p.maxRange, p.maxUrange, p.lskip)
            self.poses, gain = self.scan_match(beams, odom_pose, weak)
            self.log_w += gain
            self.weight_sum += gain
            w = normalized_weights(self.log_w, p.ogain)
            self.neff = effective_sample_size(w)
            if self.neff < p.resampleThreshold * p.particles:
                self.resample(w, hits)
                return
        self.register(self.poses, hits)
        self.node = self.trajectories.add(self.poses, self.node, len(self.readings) - 1,
                                          self.motion_cov)

    def scan_match(self, beams, odom_pose: np.ndarray, weak: np.ndarray | None = None):
        """New poses (P, 3) and log-weight increments (P,)."""
        optimum, _, like = self.matcher.match(self.maps, self.poses, beams)
        if weak is not None:
            optimum, like = self.hold_along(optimum, beams, odom_pose, weak)
        if len(self._offsets) <= 1:
            return optimum, like
        return self.sample_proposal(optimum, beams, odom_pose)

    def hold_along(self, optimum: np.ndarray, beams, odom_pose: np.ndarray, weak: np.ndarray):
        """The match's move along the scan's weak direction ``weak`` (unit xy, odom frame) taken
        back to the predicted poses ``self.poses``, and the likelihood there: along a featureless
        corridor the hill climber otherwise slides towards wherever the map scores a little
        better (decimetres in kitchen1's corridors), though only the odometry knows that
        direction. Each particle's frame is turned from the odom frame by its heading minus the
        odometry's."""
        turn = optimum[:, 2] - odom_pose[2]
        c, s = np.cos(turn), np.sin(turn)
        wx = c * weak[0] - s * weak[1]
        wy = s * weak[0] + c * weak[1]
        along = wx * (optimum[:, 0] - self.poses[:, 0]) + wy * (optimum[:, 1] - self.poses[:, 1])
        held = optimum.copy()
        held[:, 0] -= along * wx
        held[:, 1] -= along * wy
        like = self.matcher.likelihoods(self.maps, held, np.zeros((1, 3)), beams)[:, 0]
        return held, like

    def sample_proposal(self, optimum: np.ndarray, beams, odom_pose: np.ndarray):
        """Draw from the Gaussian approximation of the improved proposal around ``optimum``."""
        likes = self.matcher.likelihoods(self.maps, optimum, self._offsets, beams)
        samples = optimum[:, None, :] + self._offsets[None]
        delta = relative(self.odom_at_update, odom_pose)
        prev = self.trajectories.pose[self.node]
        predicted = self.motion.predict(prev, self.odom_at_update, odom_pose)
        std = np.maximum(self.motion.noise_std(delta), MIN_MOTION_STD)
        err = samples - predicted[:, None, :]
        err[..., 2] = wrap_angle(err[..., 2])
        c, s = np.cos(prev[:, 2])[:, None], np.sin(prev[:, 2])[:, None]
        body = np.stack([c * err[..., 0] + s * err[..., 1], -s * err[..., 0] + c * err[..., 1],
                         err[..., 2]], axis=-1)
        log_tau = likes - 0.5 * np.sum((body / std) ** 2, axis=-1)
        top = log_tau.max(axis=1, keepdims=True)
        tau = np.exp(log_tau - top)
        eta = tau.sum(axis=1)
        mu = np.einsum("pk,pkd->pd", tau, samples) / eta[:, None]
        dev = samples - mu[:, None, :]
        cov = np.einsum("pk,pki,pkj->pij", tau, dev, dev) / eta[:, None, None]
        cov += np.eye(3) * 1e-12
        new = mu + np.einsum("pij,pj->pi", np.linalg.cholesky(cov),
                             self.rng.standard_normal(mu.shape))
        new[:, 2] = wrap_angle(new[:, 2])
        return new, top[:, 0] + np.log(eta)

    def register(self, poses: np.ndarray, hits) -> None:
        beams, hit = hits
        self.maps.register(poses, beams.cos, beams.sin, beams.ranges, hit, self.params.trace_free)

    def resample(self, weights: np.ndarray, hits) -> None:
        """Systematic resampling; the scan goes into the survivors' maps before copying."""
        idx = systematic_resample(weights, len(weights), self.rng)
        keep = np.unique(idx)
        self.register(self.poses[keep], hits)
        keep_nodes = self.trajectories.add(self.poses[keep], self.node[keep],
                                           len(self.readings) - 1, self.motion_cov)
        node_of = np.full(len(weights), -1, dtype=np.int64)
        node_of[keep] = keep_nodes
        self.maps.resample(idx)
        self.poses = self.poses[idx]
        self.node = node_of[idx]
        self.weight_sum = self.weight_sum[idx]
        self.log_w = np.zeros(len(weights))
        self.resamples += 1

    def adopt(self, chain: np.ndarray, poses: np.ndarray) -> None:
        """Every particle becomes the trajectory ``chain`` (node ids) at corrected ``poses``.

        The nodes' poses are overwritten, the map is rebuilt from the chain's scans at those
        poses (the particles share it), the weights are reset. Used after a loop closure.
        """
        p = self.params
        self.trajectories.pose[chain] = poses
        self.maps.clear()
        for node, pose in zip(chain, poses, strict=True):
            k = int(self.trajectories.reading[node])
            beams, hit = mapping_beams(self.reading_angles[k], self.readings[k], p.maxRange,
                                       p.maxUrange, p.clear_no_return)
            self.maps.register(pose[None], beams.cos, beams.sin, beams.ranges, hit,
                               p.trace_free)
        self.maps.resample(np.zeros(len(self.poses), dtype=np.int64))
        self.poses[:] = poses[-1]
        self.node[:] = chain[-1]
        self.log_w[:] = 0.0
        self.weight_sum[:] = self.weight_sum.max()

    # --- results ---
    def best_index(self) -> int:
        return int(np.argmax(self.weight_sum))

    def entropy(self) -> float:
        """Entropy [nats] of the normalised particle weights."""
        w = normalized_weights(self.log_w, self.params.ogain)
        w = w[w > 0]
        return float(-np.sum(w * np.log(w)))

    def best_trajectory(self) -> tuple[np.ndarray, np.ndarray]:
        """(scan indices into ``readings``, laser poses (K, 3)) of the best particle."""
        chain = self.trajectories.chain(int(self.node[self.best_index()]))
        return self.trajectories.reading[chain], self.trajectories.pose[chain]

    def best_map(self, grid: CountGrid | None = None, trajectory=None) -> CountGrid:
        """Ray-trace every scan of the best trajectory (or of ``trajectory``: (scan indices,
        poses)) into ``grid``.

        The default grid is the particle maps' extent: ``xmin..xmax`` x ``ymin..ymax``, grown to
        whatever the scans reached (as slam_gmapping's published map grows).
        """
        p = self.params
        if grid is None:
            grid = CountGrid.from_extent(*self.maps.extent, p.delta)
        for k, pose in zip(*(trajectory or self.best_trajectory()), strict=True):
            grid.add_scan(pose, self.reading_angles[k], self.readings[k], p.maxRange,
                          p.maxUrange, p.clear_no_return)
        return grid


def _proposal_offsets(p: FilterParams) -> np.ndarray:
    """Pose offsets (K, 3) of the proposal's sample grid; one zero offset if sampling is off."""
    def axis(rng, step):
        if rng <= 0.0:
            return np.zeros(1)
        k = int(np.floor(rng / step + 1e-9))
        return np.arange(-k, k + 1) * step
    lin, ang = axis(p.llsamplerange, p.llsamplestep), axis(p.lasamplerange, p.lasamplestep)
    gx, gy, gt = np.meshgrid(lin, lin, ang, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel(), gt.ravel()], axis=1)
