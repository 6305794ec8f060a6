"""AMCL parameters: ROS defaults, validation messages, and the two profiles' YAML files."""
import math
from pathlib import Path

import pytest
import yaml

from omni_navigation.amcl.params import AmclParams

CONFIG = Path(__file__).resolve().parents[2] / "omni_navigation" / "config"


def test_ros_defaults():
    p = AmclParams().validate()
    assert (p.min_particles, p.max_particles, p.kld_err, p.kld_z) == (100, 5000, 0.01, 0.99)
    assert p.update_min_a == pytest.approx(math.pi / 6) and p.resample_interval == 2
    assert p.initial_cov_aa == pytest.approx((math.pi / 12) ** 2)
    assert (p.laser_max_beams, p.laser_z_hit, p.laser_model_type) == (30, 0.95,
                                                                       "likelihood_field")
    assert (p.odom_model_type, p.base_frame_id, p.global_frame_id) == ("diff", "base_link", "map")


@pytest.mark.parametrize("field,value,needle", [
    ("min_particles", 0, "min_particles"),
    ("max_particles", 50, "max_particles"),
    ("kld_err", 0.0, "kld_err"),
    ("laser_z_hit", 1.5, "laser_z_hit"),
    ("laser_sigma_hit", 0.0, "laser_sigma_hit"),
    ("odom_model_type", "tank", "odom_model_type"),
    ("laser_model_type", "sonar", "laser_model_type"),
    ("resample_interval", 0, "resample_interval"),
    ("odom_alpha5", -0.1, "odom_alpha5"),
    ("base_frame_id", "", "base_frame_id"),
])
def test_validate_names_the_bad_parameter(field, value, needle):
    with pytest.raises(ValueError, match=needle):
        AmclParams(**{field: value}).validate()


def _load(profile):
    with open(CONFIG / profile / "amcl_params.yaml") as f:
        return yaml.safe_load(f)


def test_report_profile_values():
    raw = _load("report")
    assert set(raw) <= {f for f in AmclParams.__dataclass_fields__}  # ROS names only
    p = AmclParams.from_dict(raw).validate()
    assert (p.min_particles, p.max_particles, p.kld_err) == (500, 3000, 0.02)
    assert (p.update_min_d, p.update_min_a, p.resample_interval) == (0.2, 0.2, 1)
    assert (p.transform_tolerance, p.laser_max_range, p.laser_max_beams) == (0.5, 3.5, 180)
    assert (p.laser_z_hit, p.laser_z_rand, p.laser_sigma_hit) == (0.5, 0.5, 0.2)
    assert p.odom_model_type == "diff" and p.alphas[:4] == (0.3, 0.3, 0.3, 0.3)


def test_omni_profile_uses_the_omni_model():
    raw = _load("omni")
    assert set(raw) <= {f for f in AmclParams.__dataclass_fields__}
    p = AmclParams.from_dict(raw).validate()
    assert p.odom_model_type == "omni-corrected" and p.base_frame_id == "base_footprint"
    assert isinstance(p.initial_pose_x, float) and isinstance(p.max_particles, int)
