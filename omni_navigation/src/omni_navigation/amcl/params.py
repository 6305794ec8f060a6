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
    min_particles: int = param(100, ge=1, doc='fewest particles the KLD sampling keeps')
    max_particles: int = param(5000, ge=1, doc='most particles the KLD sampling keeps')
    kld_err: float = param(0.01, gt=0.0, lt=1.0,
                           doc='max KL divergence between the true and the sampled posterior')
    kld_z: float = param(0.99, gt=0.0, doc='upper standard normal quantile of the KLD bound')
    update_min_d: float = param(0.2, ge=0.0, unit="m", doc='translation before a filter update')
    update_min_a: float = param(math.pi / 6.0, ge=0.0, unit="rad",
                                doc='rotation before a filter update')
    resample_interval: int = param(2, ge=1, doc='filter updates between two resamplings')
    transform_tolerance: float = param(0.1, ge=0.0, unit="s",
                                       doc='map -> odom is post-dated by this')
    recovery_alpha_slow: float = param(0.0, **U01,
            doc='rate of the slow average-weight filter (0: no random particles)')
    recovery_alpha_fast: float = param(0.0, **U01,
            doc='rate of the fast average-weight filter (0: no random particles)')
    initial_pose_x: float = param(0.0, unit="m",
            doc='initial pose x, in global_frame_id (saved there at save_pose_rate)')
    initial_pose_y: float = param(0.0, unit="m", doc='initial pose y, in global_frame_id')
    initial_pose_a: float = param(0.0, unit="rad", doc='initial heading, in global_frame_id')
    initial_cov_xx: float = param(0.5 * 0.5, ge=0.0, unit="m^2", doc='initial x variance')
    initial_cov_yy: float = param(0.5 * 0.5, ge=0.0, unit="m^2", doc='initial y variance')
    initial_cov_aa: float = param((math.pi / 12.0) * (math.pi / 12.0), ge=0.0, unit="rad^2",
                                  doc='initial heading variance')
    gui_publish_rate: float = param(-1.0, unit='Hz',
                                    doc='max rate of particlecloud (-1: every update)')
    save_pose_rate: float = param(0.5, unit='Hz',
                                  doc='rate of storing the pose into ~initial_pose_* (-1: never)')
    use_map_topic: bool = param(False, doc='subscribe to map instead of calling static_map')
    first_map_only: bool = param(False, doc='ignore the maps after the first one')
    selective_resampling: bool = param(False, doc='resample only when N_eff < N / 2')
    # --- laser model ---
    laser_min_range: float = param(-1.0, unit='m',
                                   doc="nearest range used (-1: the scan's range_min)")
    laser_max_range: float = param(-1.0, unit='m',
                                   doc="farthest range used (-1: the scan's range_max)")
    laser_max_beams: int = param(30, ge=2, doc='beams used per update')
    laser_z_hit: float = param(0.95, **U01, doc='weight of the hit part of the sensor model')
    laser_z_short: float = param(0.1, **U01, doc='weight of the short part (beam model)')
    laser_z_max: float = param(0.05, **U01, doc='weight of the max-range part (beam model)')
    laser_z_rand: float = param(0.05, **U01, doc='weight of the random part')
    laser_sigma_hit: float = param(0.2, gt=0.0, unit="m", doc='standard deviation of the hit part')
    laser_lambda_short: float = param(0.1, gt=0.0, unit="1/m",
                                      doc='decay of the short part (beam model)')
    # distance field cap (likelihood field)
    laser_likelihood_max_dist: float = param(2.0, gt=0.0, unit="m",
                                             doc='cap of the distance field (likelihood field)')
    laser_model_type: str = param("likelihood_field", choices=LASER_MODEL_TYPES,
                                  doc='likelihood_field or beam')
    do_beamskip: bool = param(False, doc='skip beams most particles disagree with '
                              '(likelihood_field_prob only)')
    beam_skip_distance: float = param(0.5, gt=0.0, unit="m",
                                      doc='a beam farther than this from an obstacle disagrees')
    beam_skip_threshold: float = param(0.3, **U01,
                                       doc='fraction of particles that must agree with a beam')
    # fraction of skipped beams forcing a full update
    beam_skip_error_threshold: float = param(0.9, **U01,
            doc='fraction of skipped beams that forces a full update')
    # --- odometry model ---
    odom_model_type: str = param("diff", choices=ODOM_MODEL_TYPES,
                                 doc='motion model: diff, omni, diff-corrected or omni-corrected')
    odom_alpha1: float = param(0.2, ge=0.0, doc='rotation noise from rotation')
    odom_alpha2: float = param(0.2, ge=0.0, doc='rotation noise from translation')
    odom_alpha3: float = param(0.2, ge=0.0, doc='translation noise from translation')
    odom_alpha4: float = param(0.2, ge=0.0, doc='translation noise from rotation')
    odom_alpha5: float = param(0.2, ge=0.0, doc='strafe noise from translation (omni models only)')
    odom_frame_id: str = frame("odom", doc='the odometry frame')
    base_frame_id: str = frame("base_link", doc="the robot's frame")
    global_frame_id: str = frame("map", doc='the map frame (poses and the map -> odom tf)')
    tf_broadcast: bool = param(True, doc='broadcast map -> odom')
    # --- this implementation ---
    seed: int = param(-1, doc='random seed (-1: from the OS entropy)')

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

