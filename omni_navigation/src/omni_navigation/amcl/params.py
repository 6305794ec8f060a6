"""Parameters of the amcl node: every ROS 1 amcl parameter, its default, unit and accepted range.

The one source of truth for the node's parameters. Names are those of the ROS amcl wiki
(http://wiki.ros.org/amcl), so a YAML file written for ROS amcl loads unchanged; defaults are
the ROS defaults. ``kld_z`` is used as ROS uses it: the value itself is the standard-normal
quantile z in the Wilson-Hilferty formula (0.99, not the quantile *of* 0.99).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from omni_common.params import Params, frame, from_mapping, param

ODOM_MODEL_TYPES = ("diff", "omni", "diff-corrected", "omni-corrected")
LASER_MODEL_TYPES = ("likelihood_field", "beam", "likelihood_field_prob")


U01 = dict(ge=0.0, le=1.0)


@dataclass(frozen=True)
class AmclParams(Params):
    """ROS amcl parameters (private namespace ``~``), with ROS's defaults."""

    # --- overall filter ---
    min_particles: int = param(100, ge=1)
    max_particles: int = param(5000, ge=1)
    kld_err: float = param(0.01, gt=0.0, lt=1.0)  # max KL divergence true / sampled posterior
    kld_z: float = param(0.99, gt=0.0)  # upper standard normal quantile used in the KLD bound
    update_min_d: float = param(0.2, ge=0.0, unit="m")  # translation before a filter update
    update_min_a: float = param(math.pi / 6.0, ge=0.0, unit="rad")  # rotation before an update
    resample_interval: int = param(2, ge=1)  # [filter updates] between resamplings
    transform_tolerance: float = param(0.1, ge=0.0, unit="s")  # map->odom tf post-dated by it
    recovery_alpha_slow: float = param(0.0, **U01)  # slow average-weight filter rate (0 = off)
    recovery_alpha_fast: float = param(0.0, **U01)  # fast average-weight filter rate (0 = off)
    initial_pose_x: float = param(0.0, unit="m")  # in global_frame_id
    initial_pose_y: float = param(0.0, unit="m")
    initial_pose_a: float = param(0.0, unit="rad")
    initial_cov_xx: float = param(0.5 * 0.5, ge=0.0, unit="m^2")
    initial_cov_yy: float = param(0.5 * 0.5, ge=0.0, unit="m^2")
    initial_cov_aa: float = param((math.pi / 12.0) * (math.pi / 12.0), ge=0.0, unit="rad^2")
    gui_publish_rate: float = -1.0  # [Hz] max rate of ~particlecloud (-1 = every update)
    save_pose_rate: float = 0.5  # [Hz] storing the pose into ~initial_pose_* (-1 = never)
    use_map_topic: bool = False  # subscribe to /map instead of calling static_map
    first_map_only: bool = False  # ignore maps after the first one
    selective_resampling: bool = False  # resample only when N_eff < N / 2
    # --- laser model ---
    laser_min_range: float = -1.0  # [m] (-1 = the scan's range_min)
    laser_max_range: float = -1.0  # [m] (-1 = the scan's range_max)
    laser_max_beams: int = param(30, ge=2)  # beams used per update
    laser_z_hit: float = param(0.95, **U01)
    laser_z_short: float = param(0.1, **U01)  # (beam model)
    laser_z_max: float = param(0.05, **U01)  # (beam model)
    laser_z_rand: float = param(0.05, **U01)
    laser_sigma_hit: float = param(0.2, gt=0.0, unit="m")
    laser_lambda_short: float = param(0.1, gt=0.0, unit="1/m")  # (beam model)
    # distance field cap (likelihood field)
    laser_likelihood_max_dist: float = param(2.0, gt=0.0, unit="m")
    laser_model_type: str = param("likelihood_field", choices=LASER_MODEL_TYPES)
    do_beamskip: bool = False  # (likelihood_field_prob only)
    beam_skip_distance: float = param(0.5, gt=0.0, unit="m")
    beam_skip_threshold: float = param(0.3, **U01)  # fraction of particles agreeing with a beam
    # fraction of skipped beams forcing a full update
    beam_skip_error_threshold: float = param(0.9, **U01)
    # --- odometry model ---
    odom_model_type: str = param("diff", choices=ODOM_MODEL_TYPES)
    odom_alpha1: float = param(0.2, ge=0.0)  # rotation noise from rotation
    odom_alpha2: float = param(0.2, ge=0.0)  # rotation noise from translation
    odom_alpha3: float = param(0.2, ge=0.0)  # translation noise from translation
    odom_alpha4: float = param(0.2, ge=0.0)  # translation noise from rotation
    odom_alpha5: float = param(0.2, ge=0.0)  # strafe noise from translation (omni models only)
    odom_frame_id: str = frame("odom")
    base_frame_id: str = frame("base_link")
    global_frame_id: str = frame("map")
    tf_broadcast: bool = True
    # --- this implementation ---
    seed: int = -1  # random seed (-1 = from the OS entropy)

    @classmethod
    def from_dict(cls, values: dict) -> "AmclParams":
        """Build from a {name: value} dict (unknown names ignored), each value checked against
        its field's type (the reader every node uses: omni_common.params)."""
        return from_mapping(cls, values)

    def rules(self):
        yield (self.min_particles <= self.max_particles, "max_particles",
               f">= min_particles ({self.min_particles})")
        yield (self.laser_max_range < 0 or self.laser_max_range > max(self.laser_min_range, 0),
               "laser_max_range", "-1 or > laser_min_range")
        yield (self.laser_z_hit + self.laser_z_rand > 0.0, "laser_z_hit",
               "laser_z_hit + laser_z_rand > 0")

    @property
    def alphas(self) -> tuple[float, float, float, float, float]:
        return (self.odom_alpha1, self.odom_alpha2, self.odom_alpha3, self.odom_alpha4,
                self.odom_alpha5)

