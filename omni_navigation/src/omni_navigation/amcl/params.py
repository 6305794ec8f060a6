"""Parameters of the amcl node: every ROS 1 amcl parameter, its default, unit and accepted range.

The one source of truth for the node's parameters. Names are those of the ROS amcl wiki
(http://wiki.ros.org/amcl), so a YAML file written for ROS amcl loads unchanged; defaults are
the ROS defaults. ``kld_z`` is used as ROS uses it: the value itself is the standard-normal
quantile z in the Wilson-Hilferty formula (0.99, not the quantile *of* 0.99).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from omni_kinematics.ros_params import from_mapping

ODOM_MODEL_TYPES = ("diff", "omni", "diff-corrected", "omni-corrected")
LASER_MODEL_TYPES = ("likelihood_field", "beam", "likelihood_field_prob")


@dataclass(frozen=True)
class AmclParams:
    """ROS amcl parameters (private namespace ``~``), with ROS's defaults."""

    # --- overall filter ---
    min_particles: int = 100  # [-]
    max_particles: int = 5000  # [-]
    kld_err: float = 0.01  # [-] max KL divergence between the true and the sampled posterior
    kld_z: float = 0.99  # [-] upper standard normal quantile used in the KLD bound
    update_min_d: float = 0.2  # [m] translation before a filter update
    update_min_a: float = math.pi / 6.0  # [rad] rotation before a filter update
    resample_interval: int = 2  # [filter updates] between resamplings
    transform_tolerance: float = 0.1  # [s] the map->odom tf is post-dated by this
    recovery_alpha_slow: float = 0.0  # [-] slow average-weight filter rate (0 = off)
    recovery_alpha_fast: float = 0.0  # [-] fast average-weight filter rate (0 = off)
    initial_pose_x: float = 0.0  # [m] in global_frame_id
    initial_pose_y: float = 0.0  # [m]
    initial_pose_a: float = 0.0  # [rad]
    initial_cov_xx: float = 0.5 * 0.5  # [m^2]
    initial_cov_yy: float = 0.5 * 0.5  # [m^2]
    initial_cov_aa: float = (math.pi / 12.0) * (math.pi / 12.0)  # [rad^2]
    gui_publish_rate: float = -1.0  # [Hz] max rate of ~particlecloud (-1 = every update)
    save_pose_rate: float = 0.5  # [Hz] storing the pose into ~initial_pose_* (-1 = never)
    use_map_topic: bool = False  # subscribe to /map instead of calling static_map
    first_map_only: bool = False  # ignore maps after the first one
    selective_resampling: bool = False  # resample only when N_eff < N / 2
    # --- laser model ---
    laser_min_range: float = -1.0  # [m] (-1 = the scan's range_min)
    laser_max_range: float = -1.0  # [m] (-1 = the scan's range_max)
    laser_max_beams: int = 30  # [-] beams used per update
    laser_z_hit: float = 0.95  # [-]
    laser_z_short: float = 0.1  # [-] (beam model)
    laser_z_max: float = 0.05  # [-] (beam model)
    laser_z_rand: float = 0.05  # [-]
    laser_sigma_hit: float = 0.2  # [m]
    laser_lambda_short: float = 0.1  # [1/m] (beam model)
    laser_likelihood_max_dist: float = 2.0  # [m] distance field cap (likelihood field)
    laser_model_type: str = "likelihood_field"  # one of LASER_MODEL_TYPES
    do_beamskip: bool = False  # (likelihood_field_prob only)
    beam_skip_distance: float = 0.5  # [m]
    beam_skip_threshold: float = 0.3  # [-] fraction of particles agreeing with a beam
    beam_skip_error_threshold: float = 0.9  # [-] fraction of skipped beams forcing a full update
    # --- odometry model ---
    odom_model_type: str = "diff"  # one of ODOM_MODEL_TYPES
    odom_alpha1: float = 0.2  # [-] rotation noise from rotation
    odom_alpha2: float = 0.2  # [-] rotation noise from translation
    odom_alpha3: float = 0.2  # [-] translation noise from translation
    odom_alpha4: float = 0.2  # [-] translation noise from rotation
    odom_alpha5: float = 0.2  # [-] strafe noise from translation (omni models only)
    odom_frame_id: str = "odom"
    base_frame_id: str = "base_link"
    global_frame_id: str = "map"
    tf_broadcast: bool = True
    # --- this implementation ---
    seed: int = -1  # random seed (-1 = from the OS entropy)

    @classmethod
    def from_dict(cls, values: dict) -> "AmclParams":
        """Build from a {name: value} dict (unknown names ignored), each value checked against
        its field's type (the reader every node uses: omni_kinematics.ros_params)."""
        return from_mapping(cls, values)

    def validate(self) -> "AmclParams":
        """Raise ValueError naming the first bad parameter and its accepted range; return self."""
        _check(1 <= self.min_particles, "min_particles", self.min_particles, ">= 1")
        _check(self.min_particles <= self.max_particles, "max_particles", self.max_particles,
               f">= min_particles ({self.min_particles})")
        _check(0.0 < self.kld_err < 1.0, "kld_err", self.kld_err, "(0, 1)")
        _check(0.0 < self.kld_z, "kld_z", self.kld_z, "> 0")
        _check(0.0 <= self.update_min_d, "update_min_d", self.update_min_d, ">= 0 m")
        _check(0.0 <= self.update_min_a, "update_min_a", self.update_min_a, ">= 0 rad")
        _check(1 <= self.resample_interval, "resample_interval", self.resample_interval, ">= 1")
        _check(0.0 <= self.transform_tolerance, "transform_tolerance",
               self.transform_tolerance, ">= 0 s")
        for name in ("recovery_alpha_slow", "recovery_alpha_fast"):
            _check(0.0 <= getattr(self, name) <= 1.0, name, getattr(self, name), "[0, 1]")
        for name in ("initial_cov_xx", "initial_cov_yy", "initial_cov_aa"):
            _check(0.0 <= getattr(self, name), name, getattr(self, name), ">= 0")
        for name in ("initial_pose_x", "initial_pose_y", "initial_pose_a"):
            _check(math.isfinite(getattr(self, name)), name, getattr(self, name), "finite")
        _check(2 <= self.laser_max_beams, "laser_max_beams", self.laser_max_beams, ">= 2")
        _check(self.laser_max_range < 0 or self.laser_max_range > max(self.laser_min_range, 0),
               "laser_max_range", self.laser_max_range, "-1 or > laser_min_range")
        for name in ("laser_z_hit", "laser_z_short", "laser_z_max", "laser_z_rand"):
            _check(0.0 <= getattr(self, name) <= 1.0, name, getattr(self, name), "[0, 1]")
        _check(self.laser_z_hit + self.laser_z_rand > 0.0, "laser_z_hit", self.laser_z_hit,
               "laser_z_hit + laser_z_rand > 0")
        _check(0.0 < self.laser_sigma_hit, "laser_sigma_hit", self.laser_sigma_hit, "> 0 m")
        _check(0.0 < self.laser_lambda_short, "laser_lambda_short", self.laser_lambda_short,
               "> 0 1/m")
        _check(0.0 < self.laser_likelihood_max_dist, "laser_likelihood_max_dist",
               self.laser_likelihood_max_dist, "> 0 m")
        _check(self.laser_model_type in LASER_MODEL_TYPES, "laser_model_type",
               self.laser_model_type, "one of " + ", ".join(LASER_MODEL_TYPES))
        _check(0.0 < self.beam_skip_distance, "beam_skip_distance", self.beam_skip_distance,
               "> 0 m")
        for name in ("beam_skip_threshold", "beam_skip_error_threshold"):
            _check(0.0 <= getattr(self, name) <= 1.0, name, getattr(self, name), "[0, 1]")
        _check(self.odom_model_type in ODOM_MODEL_TYPES, "odom_model_type",
               self.odom_model_type, "one of " + ", ".join(ODOM_MODEL_TYPES))
        for i in range(1, 6):
            name = f"odom_alpha{i}"
            _check(0.0 <= getattr(self, name), name, getattr(self, name), ">= 0")
        for name in ("odom_frame_id", "base_frame_id", "global_frame_id"):
            _check(bool(getattr(self, name).strip("/")), name, getattr(self, name),
                   "a non-empty frame name")
        return self

    @property
    def alphas(self) -> tuple[float, float, float, float, float]:
        return (self.odom_alpha1, self.odom_alpha2, self.odom_alpha3, self.odom_alpha4,
                self.odom_alpha5)


def _check(ok: bool, name: str, value, accepted: str) -> None:
    if not ok:
        raise ValueError(f"parameter ~{name} = {value!r} is out of range: accepted {accepted}")
