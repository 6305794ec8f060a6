"""amcl's dynamic_reconfigure definition: ROS's amcl/cfg/AMCL.cfg (served at ``/amcl``)."""
from __future__ import annotations

import math

from omni_common.reconfigure import RESTORE, ReconfigureSpec, entries

from .params import AmclParams

AMCL = ReconfigureSpec("amcl", "AMCL", AmclParams, entries(
    ("min_particles", 0, 1000), ("max_particles", 0, 10000),
    ("kld_err", 0, 1), ("kld_z", 0, 1),
    ("update_min_d", 0, 5), ("update_min_a", 0, 2 * math.pi),
    ("resample_interval", 0, 20), ("transform_tolerance", 0, 2),
    ("recovery_alpha_slow", 0, 0.5), ("recovery_alpha_fast", 0, 1),
    "do_beamskip", ("beam_skip_distance", 0, 2), ("beam_skip_threshold", 0, 1),
    "tf_broadcast", ("gui_publish_rate", -1, 100), ("save_pose_rate", 0, 10),
    "use_map_topic", "first_map_only",
    ("laser_min_range", -1, 1000), ("laser_max_range", -1, 1000), ("laser_max_beams", 0, 100),
    ("laser_z_hit", 0, 10), ("laser_z_short", 0, 10), ("laser_z_max", 0, 10),
    ("laser_z_rand", 0, 10), ("laser_sigma_hit", 0, 10), ("laser_lambda_short", 0, 10),
    ("laser_likelihood_max_dist", 0, 20), "laser_model_type", "odom_model_type",
    ("odom_alpha1", 0, 10), ("odom_alpha2", 0, 10), ("odom_alpha3", 0, 10),
    ("odom_alpha4", 0, 10), ("odom_alpha5", 0, 10),
    "odom_frame_id", "base_frame_id", "global_frame_id", RESTORE), node="amcl_node")
