"""AMCL without ROS: the update policy of ROS amcl's laser callback, in named steps.

``Localizer.process_scan(odom_pose, scan)`` does what ROS amcl does per scan: decide whether the
robot moved enough (``should_update``: |dx| or |dy| > update_min_d or |dtheta| > update_min_a in
the odom frame, or a requested no-motion update), apply the motion model for the odometry since
the last filter update, weigh with the laser model, resample every ``resample_interval`` updates
(or, with selective_resampling, only when N_eff < N / 2), and report the estimate (the heaviest
cluster's mean and covariance) and map->odom. Poses are (x [m], y [m], theta [rad]) arrays:
``odom_pose`` is base in the odom frame, estimates are base in the map frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import compose, inverse, relative, wrap_angle

from .map_model import OccupancyMap
from .motion_models import make_motion_model
from .params import AmclParams
from .pf import Cluster, ParticleFilter
from .sensor_models import Scan, make_laser_model, prepare_scan


@dataclass(frozen=True)
class Estimate:
    """The pose estimate after a filter update."""

    pose: np.ndarray  # (3,) base in the map frame
    cov: np.ndarray  # (3, 3) [m^2, rad^2]
    map_to_odom: np.ndarray  # (3,) odom frame in the map frame
    resampled: bool
    n_particles: int


class Localizer:
    """The filter, its models and ROS amcl's update bookkeeping."""

    def __init__(self, params: AmclParams, occ_map: OccupancyMap | None,
                 rng: np.random.Generator):
        self.params = params
        self.rng = rng
        self.motion_model = make_motion_model(params.odom_model_type, params.alphas)
        self.pf = ParticleFilter(params.min_particles, params.max_particles, params.kld_err,
                                 params.kld_z, rng, alpha_slow=params.recovery_alpha_slow,
                                 alpha_fast=params.recovery_alpha_fast)
        self.occ_map = None
        self.laser_model = None
        self.last_odom: np.ndarray | None = None  # odom pose at the last filter update
        self.force_update = False
        self.resample_count = 0
        self.last_estimate: Estimate | None = None
        if occ_map is not None:
            self.set_map(occ_map)
        p = params
        self.init_pose((p.initial_pose_x, p.initial_pose_y, p.initial_pose_a),
                       np.diag([p.initial_cov_xx, p.initial_cov_yy, p.initial_cov_aa]))

    def reconfigure(self, params: AmclParams) -> None:
        """New parameters (dynamic_reconfigure), used from the next scan on: new motion and
        laser models and filter limits; the particles and the update bookkeeping stay."""
        self.params = params
        self.motion_model = make_motion_model(params.odom_model_type, params.alphas)
        pf = self.pf
        pf.min_particles, pf.max_particles = params.min_particles, params.max_particles
        pf.kld_err, pf.kld_z = params.kld_err, params.kld_z
        pf.alpha_slow, pf.alpha_fast = params.recovery_alpha_slow, params.recovery_alpha_fast
        if self.occ_map is not None:
            self.laser_model = make_laser_model(params, self.occ_map)

    # --- inputs that reset the filter ---
    def set_map(self, occ_map: OccupancyMap) -> None:
        self.occ_map = occ_map
        self.laser_model = make_laser_model(self.params, occ_map)
        self.pf.random_pose = occ_map.sample_free_poses

    def init_pose(self, mean, cov) -> None:
        """Reset to a Gaussian cloud (``/initialpose``, initial_pose_*); next scan updates."""
        self.pf.init_gaussian(mean, cov)
        self._restart()

    def global_localization(self) -> None:
        """Spread the particles uniformly over the free space; next scan updates."""
        self.pf.init_uniform()
        self._restart()

    def request_nomotion_update(self) -> None:
        self.force_update = True

    def odometry_restarted(self, odom_pose) -> None:
        """The odometry started again (time went back: a simulator reset, a restarted bag).

        Every particle is carried rigidly by the jump of the odometry since the last filter
        update, so map -> odom is kept (an odometry that restarts where it started maps to the
        same place), and the next scan updates the filter without applying the jump as motion
        (it is no motion the models know)."""
        if self.last_odom is not None:
            jump = relative(self.last_odom, np.asarray(odom_pose, dtype=float))
            poses = compose(self.pf.poses, jump)
            poses[:, 2] = wrap_angle(poses[:, 2])
            self.pf.poses = poses
        self.last_odom = None

    def _restart(self) -> None:
        self.last_odom = None
        self.resample_count = 0

    # --- the per-scan steps ---
    def should_update(self, odom_pose: np.ndarray) -> bool:
        if self.last_odom is None or self.force_update:
            return True
        d = odom_pose - self.last_odom
        p = self.params
        return bool(abs(d[0]) > p.update_min_d or abs(d[1]) > p.update_min_d
                    or abs(wrap_angle(d[2])) > p.update_min_a)

    def update_filter(self, odom_pose: np.ndarray, scan: Scan) -> bool:
        """Motion, sensor update and (maybe) resampling; returns whether it resampled."""
        if self.last_odom is not None:
            self.pf.predict(self.motion_model, self.last_odom, odom_pose)
        beams = prepare_scan(self._clamp_ranges(scan), self.params.laser_max_beams)
        self.pf.update_weights(self.laser_model.log_likelihood(self.pf.poses, beams))
        self.last_odom = np.asarray(odom_pose, dtype=float).copy()
        self.force_update = False
        self.resample_count += 1
        if self.resample_count % self.params.resample_interval:
            return False
        if self.params.selective_resampling and \
                self.pf.effective_sample_size() >= 0.5 * len(self.pf):
            return False
        self.pf.resample()
        return True

    def _clamp_ranges(self, scan: Scan) -> Scan:
        """Apply laser_min_range / laser_max_range (-1 = the scan's own limits)."""
        p = self.params
        r_min = max(scan.range_min, p.laser_min_range) if p.laser_min_range > 0 \
            else scan.range_min
        r_max = min(scan.range_max, p.laser_max_range) if p.laser_max_range > 0 \
            else scan.range_max
        return Scan(scan.ranges, scan.angles, r_min, r_max, scan.laser_pose)

    def estimate(self, odom_pose: np.ndarray, resampled: bool) -> Estimate:
        best: Cluster = self.pf.best_cluster()
        map_to_odom = compose(best.mean, inverse(np.asarray(odom_pose, dtype=float)))
        est = Estimate(best.mean, best.cov, map_to_odom, resampled, len(self.pf))
        self.last_estimate = est
        return est

    def process_scan(self, odom_pose, scan: Scan) -> Estimate | None:
        """One scan: returns the new estimate if the filter updated, else None."""
        if self.laser_model is None:
            return None
        odom_pose = np.asarray(odom_pose, dtype=float)
        if not self.should_update(odom_pose):
            return None
        resampled = self.update_filter(odom_pose, scan)
        return self.estimate(odom_pose, resampled)
