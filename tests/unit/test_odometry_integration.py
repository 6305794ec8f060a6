"""omni_odometry: exact SE(2) integration against the closed-form arc, encoder mode end to end."""
import math

import numpy as np
import pytest

from omni_common.se2 import wrap_angle
from omni_kinematics.kinematics import default_drive
from omni_odometry.odometry import StampMonitor, WheelOdometry, integrate
from omni_odometry.params import OdometryParams


def arc(vx, vy, wz, t):
    """Closed form: pose after moving with the constant body twist (vx, vy, wz) for t from 0."""
    th = wz * t
    x = (vx * math.sin(th) + vy * (math.cos(th) - 1.0)) / wz
    y = (vx * (1.0 - math.cos(th)) + vy * math.sin(th)) / wz
    return np.array([x, y, wrap_angle(th)])


@pytest.mark.parametrize('dt', [0.01, 0.5, 3.0])
def test_integration_is_exact_on_an_arc(dt):
    vx, vy, wz, T = 0.3, 0.1, 0.5, 12.0
    pose = np.zeros(3)
    for _ in range(int(round(T / dt))):
        pose = integrate(pose, (vx * dt, vy * dt, wz * dt))
    np.testing.assert_allclose(pose, arc(vx, vy, wz, T), atol=1e-9)


def test_euler_would_not_be_exact():
    """The reference itself discriminates: the report's Euler steps miss the arc by centimetres."""
    vx, vy, wz, dt, T = 0.3, 0.1, 0.5, 0.5, 12.0
    pose = np.zeros(3)
    for _ in range(int(T / dt)):
        c, s = math.cos(pose[2]), math.sin(pose[2])
        pose = pose + [(vx * c - vy * s) * dt, (vx * s + vy * c) * dt, wz * dt]
    assert np.hypot(*(pose[:2] - arc(vx, vy, wz, T)[:2])) > 0.02


def test_straight_line_limit():
    pose = integrate(np.array([1.0, 2.0, math.pi / 2]), (0.5, 0.0, 0.0))
    np.testing.assert_allclose(pose, [1.0, 2.5, math.pi / 2], atol=1e-12)


def joint_track(twist, times):
    """Rim joint positions [rad] (joint order, URDF sign) for a constant twist, from t = 0."""
    kin, mapping = default_drive()
    rates = mapping.to_joints(kin.inverse(*twist))
    return np.outer(times, rates), np.tile(rates, (len(times), 1))


def run_encoders(twist, times, params=None, wrap=False, velocities=True):
    kin, mapping = default_drive()
    odo = WheelOdometry(kin, mapping, params or OdometryParams(mode='encoders'))
    q, v = joint_track(twist, times)
    if wrap:
        q = wrap_angle(q)
    est = None
    for t, qi, vi in zip(times, q, v, strict=True):
        est = (odo.add_joints(t, qi, vi if velocities else None) or [est])[-1]
    return odo, est


def test_encoder_mode_follows_the_arc():
    twist, times = (0.2, -0.15, 0.8), np.arange(0, 1001) * 0.01
    odo, est = run_encoders(twist, times)
    np.testing.assert_allclose(est.pose, arc(*twist, 10.0), atol=1e-9)
    np.testing.assert_allclose(est.twist, twist, atol=1e-9)
    assert est.stamp == pytest.approx(10.0)
    assert odo.distance == pytest.approx(10.0 * math.hypot(0.2, 0.15), rel=1e-9)


def test_dropped_messages_lose_nothing():
    twist = (0.2, -0.15, 0.8)
    times = np.arange(0, 1001) * 0.01
    keep = np.ones(len(times), bool)
    keep[100:160] = False                                   # a 0.6 s gap (wheels turn > pi)
    keep[300::3] = False
    _, est = run_encoders(twist, times[keep])
    np.testing.assert_allclose(est.pose, arc(*twist, 10.0), atol=1e-9)


@pytest.mark.parametrize('velocities', [True, False])
def test_wrapped_joint_positions_give_the_same_odometry(velocities):
    twist, times = (0.5, 0.0, 1.0), np.arange(0, 501) * 0.01
    _, est = run_encoders(twist, times, wrap=True, velocities=velocities)
    np.testing.assert_allclose(est.pose, arc(*twist, 5.0), atol=1e-9)


def test_slip_scales_translation_only():
    twist, times = (0.3, 0.0, 0.0), np.arange(0, 101) * 0.01
    _, est = run_encoders(twist, times, OdometryParams(mode='encoders', slip=0.9))
    np.testing.assert_allclose(est.pose, [0.27, 0.0, 0.0], atol=1e-12)
    _, est = run_encoders((0.0, 0.0, 1.0), times, OdometryParams(mode='encoders', slip=0.9))
    assert est.pose[2] == pytest.approx(1.0)


def test_covariance_grows_with_distance():
    kin, mapping = default_drive()
    odo = WheelOdometry(kin, mapping, OdometryParams(mode='encoders', position_variance=1e-3))
    q, v = joint_track((0.4, 0.0, 0.0), np.arange(0, 501) * 0.01)
    variances = [e for t, qi, vi in zip(np.arange(0, 501) * 0.01, q, v, strict=True)
                 for e in odo.add_joints(t, qi, vi)]
    xx = [e.pose_covariance[0, 0] for e in variances]
    assert np.all(np.diff(xx) > 0)
    assert xx[-1] == pytest.approx(1e-3 * 2.0)             # 2 m travelled


def test_reset_and_stamp_monitor():
    mon = StampMonitor()
    assert mon.went_back('joints', 10.0) is None
    assert mon.went_back('imu', 9.99) is None               # other streams are independent
    assert mon.went_back('joints', 10.01) is None
    assert mon.went_back('joints', 0.5) == pytest.approx(10.01)
    assert mon.went_back('imu', 0.4) is None                # forgotten at the jump
    odo, _ = run_encoders((0.3, 0.0, 0.0), np.arange(0, 101) * 0.01)
    odo.reset()
    assert odo.add_joints(0.0, np.zeros(4)) == []          # first sample after reset
    [est] = odo.add_joints(0.01, np.zeros(4), None)
    np.testing.assert_array_equal(est.pose, 0.0)


def test_encoder_jump_is_skipped_and_re_anchored():
    """A rim joint that jumps (a controller restart: positions back to 0 in one 10 ms step) is
    not integrated as motion: the pose stays that of the arc and a notice says what happened."""
    kin, mapping = default_drive()
    odo = WheelOdometry(kin, mapping, OdometryParams(mode='encoders'))
    twist, times = (0.3, 0.0, 0.5), np.arange(0, 301) * 0.01
    q, _ = joint_track(twist, times)
    q[151:] -= q[151] - q[150]                    # from sample 151 on the encoders restart
    q[151:] += np.array([500.0, 0.0, 0.0, 0.0])   # ... and one reads 500 rad off
    est = None
    for t, qi in zip(times, q, strict=True):
        est = (odo.add_joints(t, qi) or [est])[-1]
    [notice] = odo.take_notices()
    assert 'jumped' in notice and 'max_joint_speed' in notice and 't = 1.510' in notice
    assert odo.take_notices() == []
    # the skipped 10 ms step is missing; the rest of the arc is intact
    np.testing.assert_allclose(est.pose, arc(*twist, 2.99), atol=1e-9)


def test_old_or_repeated_stamp_adds_nothing():
    kin, mapping = default_drive()
    odo = WheelOdometry(kin, mapping, OdometryParams(mode='encoders'))
    odo.add_joints(1.0, np.zeros(4))
    assert odo.add_joints(1.0, np.ones(4)) == []
    assert odo.add_joints(0.9, np.ones(4)) == []


@pytest.mark.parametrize('kwargs, field', [({'mode': 'gps'}, 'mode'), ({'slip': 0.0}, 'slip'),
                                           ({'odom_frame': '/odom'}, 'odom_frame'),
                                           ({'base_frame': 'odom'}, 'differ'),
                                           ({'imu_timeout': 0.0}, 'imu_timeout'),
                                           ({'max_joint_speed': 0.0}, 'max_joint_speed'),
                                           ({'position_variance': -1.0}, 'position_variance')])
def test_params_validate(kwargs, field):
    with pytest.raises(ValueError, match=field):
        OdometryParams(**kwargs).validate()
