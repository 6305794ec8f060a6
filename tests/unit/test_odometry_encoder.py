"""omni_odometry encoder FK against the kinematics and an independent URDF-convention solve."""
import math

import numpy as np
import pytest

from omni_kinematics.kinematics import default_drive
from omni_odometry.encoder import EncoderOdometry, joint_deltas

R, r = 0.15601224131375216, 0.0375
URDF_ANGLE = {'front_left': 45.0, 'front_right': 315.0, 'rear_left': 135.0, 'rear_right': 225.0}


def urdf_matrix(names):
    """Rows (-sin g, cos g, R)/r: joint velocity per body twist in the URDF sign (by name)."""
    g = np.radians([URDF_ANGLE[n] for n in names])
    return np.column_stack([-np.sin(g), np.cos(g), np.full(len(g), R)]) / r


def test_fk_matches_independent_least_squares():
    kin, mapping = default_drive()
    enc = EncoderOdometry(kin, mapping)
    H = urdf_matrix(mapping.joint_names)
    rng = np.random.default_rng(7)
    for dq in rng.uniform(-0.5, 0.5, size=(20, 4)):
        expected, *_ = np.linalg.lstsq(H, dq, rcond=None)
        np.testing.assert_allclose(enc.displacement(dq), expected, atol=1e-12)


def test_fk_of_ik_is_identity():
    kin, mapping = default_drive()
    enc = EncoderOdometry(kin, mapping)
    for twist in [(0.3, 0, 0), (0, 0.3, 0), (0.2, 0.2, 0), (0, 0, 1.0), (0.1, -0.3, 0.7)]:
        dq = mapping.to_joints(kin.inverse(*twist)) * 0.01
        np.testing.assert_allclose(enc.displacement(dq), np.array(twist) * 0.01, atol=1e-14)


def test_single_wheel_gives_the_least_squares_share():
    """One wheel turning alone: a quarter of its motion (4 wheels, orthogonal columns)."""
    kin, mapping = default_drive()
    enc = EncoderOdometry(kin, mapping)
    d = enc.displacement([1.0, 0.0, 0.0, 0.0])              # front_left joint +1 rad
    g = math.radians(45.0)
    # columns of H are orthogonal with norms^2 = 2/r^2, 2/r^2, 4R^2/r^2
    np.testing.assert_allclose(d, [-math.sin(g) * r / 2, math.cos(g) * r / 2, r / (4 * R)],
                               atol=1e-12)


def test_joint_deltas_unbounded_wrapped_and_long_gaps():
    q0 = np.array([0.0, 3.1, -3.1, 100.0])
    q1 = np.array([0.2, -3.1, 3.1, 100.3])                  # wheels 2, 3 crossed +-pi
    np.testing.assert_allclose(joint_deltas(q0, q1, 0.01),
                               [0.2, 2 * math.pi - 6.2, 6.2 - 2 * math.pi, 0.3], atol=1e-12)
    # with velocities a 4 rad turn between samples (a 0.2 s gap at 20 rad/s) stays 4 rad,
    # both from unbounded and from wrapped positions
    v = np.full(4, 20.0)
    q_a, q_b = np.full(4, 1.0), np.full(4, 5.0)
    np.testing.assert_allclose(joint_deltas(q_a, q_b, 0.2, v, v), 4.0, atol=1e-12)
    wrapped_b = (q_b + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(joint_deltas(q_a, wrapped_b, 0.2, v, v), 4.0, atol=1e-12)


@pytest.mark.parametrize('rate', [5.0, -18.0])
def test_encoder_update_over_wraps(rate):
    kin, mapping = default_drive()
    enc = EncoderOdometry(kin, mapping)
    total = np.zeros(3)
    for k in range(201):
        t = k * 0.01
        q = (np.full(4, rate * t) + math.pi) % (2 * math.pi) - math.pi
        step = enc.update(t, q, np.full(4, rate))
        if step is not None:
            total += step[1]
    np.testing.assert_allclose(total, enc.displacement(np.full(4, rate * 2.0)), atol=1e-9)
