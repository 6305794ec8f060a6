"""omni_odometry heading fusion: across the +-pi wrap, no IMU, IMU late, IMU stops, noise."""
import math

import numpy as np
import pytest

from omni_common.se2 import wrap_angle
from omni_kinematics.kinematics import default_drive
from omni_odometry.heading import GyroBuffer, HeadingFilter
from omni_odometry.odometry import WheelOdometry
from omni_odometry.params import OdometryParams

DT = 0.01


def spin(duration, wz, imu=lambda t: True, imu_yaw0=3.0, enc_scale=1.0, noise=0.0, seed=0,
         vx=0.0, params=None, imu_lag=0):
    """Rotate at ``wz`` (optionally while driving ``vx``) with IMU and joints at 100 Hz.

    The encoders see ``enc_scale`` times the true yaw rate (a wrong R, slip); the IMU's
    orientation yaw starts at ``imu_yaw0`` (its world frame) and is wrapped like a real one;
    ``wz`` may be a function of t; IMU messages arrive ``imu_lag`` joint messages late.
    Returns the odometry and the array of (t, true odom yaw, filter yaw) per estimate.
    """
    rng = np.random.default_rng(seed)
    kin, mapping = default_drive()
    odo = WheelOdometry(kin, mapping, params or OdometryParams(mode='encoders_imu'))
    rate_of = wz if callable(wz) else (lambda t: wz)
    n = int(round(duration / DT)) + 1
    true_yaw = np.concatenate(([0.0], np.cumsum([rate_of((k + 0.5) * DT) * DT
                                                 for k in range(n - 1)])))
    q = np.outer(true_yaw * enc_scale, mapping.to_joints(kin.inverse(0.0, 0.0, 1.0)))
    q += np.outer(np.arange(n) * DT, mapping.to_joints(kin.inverse(vx, 0.0, 0.0)))
    imu_queue, estimates = [], []
    for k in range(n):
        t = k * DT
        if imu(t):
            imu_queue.append((t, rate_of(t) + noise * rng.standard_normal(),
                              wrap_angle(imu_yaw0 + true_yaw[k] + noise * rng.standard_normal()),
                              max(noise, 1e-3) ** 2))
        while imu_queue and imu_queue[0][0] <= t - imu_lag * DT:
            estimates += odo.add_imu(*imu_queue.pop(0))
        estimates += odo.add_joints(t, q[k], None)
    for sample in imu_queue:                                  # the late IMU messages arrive
        estimates += odo.add_imu(*sample)
    by_time = dict(zip(np.arange(n) * DT, true_yaw, strict=True))
    out = [(e.stamp, by_time[e.stamp], e.pose[2]) for e in estimates]
    return odo, np.array(out)


def heading_error(track):
    return np.abs(wrap_angle(track[:, 2] - track[:, 1]))


def test_heading_across_the_wrap_over_many_turns():
    _, track = spin(10 * 2 * math.pi / 2.0, 2.0, enc_scale=1.05)   # 10 turns, encoders 5 % off
    assert heading_error(track).max() < 1e-6
    assert np.all(track[:, 2] >= -math.pi) and np.all(track[:, 2] < math.pi)
    crossings = np.sum(np.abs(np.diff(track[:, 2])) > math.pi)
    assert crossings == 10                                          # it did wrap, each turn


def test_heading_with_noisy_imu_many_turns():
    _, track = spin(10 * 2 * math.pi, -1.0, noise=0.01, seed=3, enc_scale=0.95)
    assert math.degrees(heading_error(track).max()) < 0.5
    assert math.degrees(heading_error(track)[-1]) < 0.3


def test_before_the_first_imu_uses_encoders_then_no_jump():
    _, track = spin(6.0, 0.5, imu=lambda t: t >= 3.0, enc_scale=1.02)
    before = track[track[:, 0] < 3.0]
    np.testing.assert_allclose(before[:, 2], wrap_angle(before[:, 1] * 1.02), atol=1e-9)
    steps = np.abs(wrap_angle(np.diff(track[:, 2])))
    assert steps.max() < 0.5 * DT * 1.1                      # smooth: no jump when the IMU starts
    after = track[track[:, 0] > 3.2]
    err_at_start = abs(before[-1, 2] - before[-1, 1])        # encoder error stays, not grows
    np.testing.assert_allclose(heading_error(after), err_at_start, atol=2e-3)


def test_imu_stops_and_resumes():
    _, track = spin(9.0, 1.0, imu=lambda t: t < 3.0 or t >= 6.0, enc_scale=1.05)
    silent = track[track[:, 0] < 6.0]
    steps = np.abs(wrap_angle(np.diff(silent[:, 2])))
    assert steps.max() < 1.05 * DT + 1e-9                   # no jump when the IMU stops
    mid = track[(track[:, 0] > 3.2) & (track[:, 0] < 6.0)]
    # encoder yaw rate 5 % fast while the IMU is silent: error ~0.05 rad/s of silence
    assert heading_error(mid)[-1] == pytest.approx(0.05 * 2.9, abs=0.01)
    # when it resumes the heading is pulled back at once (its variance grew in the silence)
    assert heading_error(track[track[:, 0] > 6.05]).max() < 0.005


def stop_and_go(t):
    """1 rad/s in bursts of 0.5 s from t = 0.25 s, with stops in between: rate steps that the
    gyro must not miss (at rest before the first, late, IMU message)."""
    return 1.0 if t >= 0.25 and ((t - 0.25) % 1.0) < 0.5 else 0.0


@pytest.mark.parametrize('lag', [0, 1, 5])
def test_gyro_lagging_the_encoders_is_integrated_over_the_right_span(lag):
    params = OdometryParams(mode='encoders_imu', use_imu_orientation=False)
    _, track = spin(20.0, stop_and_go, enc_scale=1.1, params=params, imu_lag=lag)
    assert math.degrees(heading_error(track).max()) < 0.6      # interpolation at the steps only
    assert math.degrees(heading_error(track)[-1]) < 0.05
    assert len(track) == 2000                                 # every joint sample published


def test_without_orientation_the_gyro_alone_integrates():
    params = OdometryParams(mode='encoders_imu', use_imu_orientation=False)
    _, track = spin(12.0, 1.5, enc_scale=1.1, params=params)
    assert heading_error(track).max() < 1e-9


def test_encoders_mode_ignores_the_imu():
    params = OdometryParams(mode='encoders')
    _, track = spin(4.0, 1.0, enc_scale=1.1, params=params)
    np.testing.assert_allclose(track[:, 2], wrap_angle(track[:, 1] * 1.1), atol=1e-9)


def test_yaw_variance_grows_without_imu_and_stays_small_with_it():
    odo, _ = spin(2 * math.pi, 1.0, imu=lambda t: False)
    assert odo.heading.variance == pytest.approx(2e-3 * 6.28, rel=1e-9)     # 628 steps of 0.01
    odo, _ = spin(60.0, 1.0, noise=0.01, seed=5)
    assert 0.0 < odo.heading.variance < 1e-4
    f = HeadingFilter(imu_timeout=0.1, gyro_variance_rate=1e-5, encoder_yaw_variance=2e-3)
    f.predict(0.0, 1.0, 1.0)                                  # encoders only: uncertain heading
    for k in range(100):                                      # an IMU with an unknown offset
        f.add_imu(1.0 + 0.01 * k, 0.0, 0.3, 1e-4)            # cannot make it certain again
        f.predict(1.0 + 0.01 * (k - 1), 1.0 + 0.01 * k, 0.0)
        f.correct(1.0 + 0.01 * k)
    assert f.variance > 2e-3 * 0.99
    assert f.theta == pytest.approx(1.0, abs=1e-9)


def test_gyro_buffer_integrates_a_ramp_exactly():
    buf = GyroBuffer()
    for k in range(101):
        buf.add(k * 0.01, 2.0 * k * 0.01)                   # rate = 2 t
    assert buf.integrate(0.123, 0.877) == pytest.approx(0.877 ** 2 - 0.123 ** 2, abs=1e-12)
    assert not buf.add(0.5, 0.0)                             # out of order: ignored
    assert buf.integrate(1.0, 1.1) == pytest.approx(2.0 * 0.1)   # held after the last sample


def test_gyro_bias_drifts_the_heading_without_the_orientation():
    bias = 0.01  # [rad/s]
    params = OdometryParams(mode='encoders_imu', gyro_bias=bias, use_imu_orientation=False)
    _, track = spin(20.0, 0.0, params=params)        # standing still for 20 s
    assert track[-1, 2] == pytest.approx(bias * 20.0, rel=0.01)
    _, track = spin(20.0, 0.0, params=OdometryParams(mode='encoders_imu', gyro_bias=bias))
    assert abs(track[-1, 2]) < 0.02                  # the orientation keeps correcting it
    with pytest.raises(ValueError, match='gyro_bias'):
        OdometryParams(gyro_bias=0.5).validate()
