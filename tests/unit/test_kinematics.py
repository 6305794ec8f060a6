"""omni_kinematics core: the report's closed form, FK by pseudo-inverse, saturation, mapping."""
import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from omni_kinematics.ik import ChangeSender, IkParams, WheelCommander
from omni_kinematics.kinematics import JointMapping, OmniKinematics, default_drive, from_geometry

R, r = 0.156, 0.0375
# URDF position angle of each rim joint (original_repo.md), by name
URDF_ANGLE = {'front_left': 45.0, 'rear_left': 135.0, 'rear_right': 225.0, 'front_right': 315.0}


def report_wheel_speed(i, n, gamma, R, r, vx, vy, wz):
    """The report's eq.: w_i = (sin((i-1)th+g) vx - cos((i-1)th+g) vy - R wz) / r, i = 1..n."""
    a = (i - 1) * 2.0 * math.pi / n + gamma
    return (math.sin(a) * vx - math.cos(a) * vy - R * wz) / r


@pytest.mark.parametrize('n, gamma', [(3, 0.0), (3, math.radians(30.0)), (4, math.pi / 4),
                                      (4, 0.0), (6, 0.2)])
def test_inverse_matches_report_closed_form(n, gamma):
    kin = OmniKinematics(n, gamma, R, r)
    rng = np.random.default_rng(1)
    for vx, vy, wz in rng.uniform(-1.0, 1.0, size=(20, 3)):
        expected = [report_wheel_speed(i, n, gamma, R, r, vx, vy, wz) for i in range(1, n + 1)]
        np.testing.assert_allclose(kin.inverse(vx, vy, wz), expected, rtol=0, atol=1e-12)


def test_inverse_vectorised_over_twists():
    kin = OmniKinematics(4, math.pi / 4, R, r)
    twists = np.random.default_rng(2).uniform(-1, 1, size=(50, 3))
    rows = np.array([kin.inverse(*t) for t in twists])
    np.testing.assert_allclose(kin.inverse_twist(twists), rows, atol=1e-12)
    np.testing.assert_allclose(kin.inverse(twists[:, 0], twists[:, 1], twists[:, 2]), rows,
                               atol=1e-12)
    assert kin.inverse(twists[:, 0], 0.0, 0.0).shape == (50, 4)


@pytest.mark.parametrize('n', [3, 4, 5])
def test_forward_inverts_inverse(n):
    kin = OmniKinematics(n, 0.4, R, r)
    twists = np.random.default_rng(3).uniform(-2, 2, size=(100, 3))
    np.testing.assert_allclose(kin.forward(kin.inverse_twist(twists)), twists, atol=1e-12)


def test_forward_is_least_squares_fit_for_inconsistent_wheels():
    kin = OmniKinematics(4, math.pi / 4, R, r)
    w = np.random.default_rng(4).uniform(-10, 10, size=4)     # not a rigid motion in general
    expected, *_ = np.linalg.lstsq(kin.jacobian, w, rcond=None)
    np.testing.assert_allclose(kin.forward(w), expected, atol=1e-12)
    # the report's form r * A'^+ with A' = r A (rows without the 1/r)
    np.testing.assert_allclose(kin.forward(w), r * np.linalg.pinv(kin.jacobian * r) @ w,
                               atol=1e-12)


def test_three_wheels_forward_is_the_exact_inverse():
    kin = OmniKinematics(3, 0.0, R, r)
    np.testing.assert_allclose(kin.forward_matrix, np.linalg.inv(kin.jacobian), atol=1e-12)


def test_four_wheel_closed_form_numbers():
    """Forward 0.3 m/s: |w| = 0.3 sin45 / r = 5.657 rad/s; rotation 1 rad/s: -R/r each."""
    kin = OmniKinematics(4, math.pi / 4, R, r)
    s = 0.3 * math.sqrt(0.5) / r
    np.testing.assert_allclose(kin.inverse(0.3, 0, 0), [s, s, -s, -s], atol=1e-12)
    np.testing.assert_allclose(kin.inverse(0, 0, 1.0), [-R / r] * 4, atol=1e-12)


def test_saturation_keeps_direction_and_limit():
    kin = OmniKinematics(4, math.pi / 4, R, r)
    twists = np.array([[2.0, 1.0, 0.5], [0.1, 0.0, 0.0], [-1.0, 3.0, -2.0], [0.0, 0.0, 0.0]])
    w = kin.inverse_twist(twists)
    ws = kin.saturate(w, 20.0)
    peaks = np.abs(ws).max(axis=1)
    assert peaks[0] == pytest.approx(20.0) and peaks[2] == pytest.approx(20.0)
    np.testing.assert_array_equal(ws[1], w[1])           # already within the limit
    np.testing.assert_array_equal(ws[3], 0.0)            # zero stays zero, no division error
    t_sat = kin.forward(ws)
    for t, ts in zip(twists[:3], t_sat[:3], strict=True):
        scale = np.dot(ts, t) / np.dot(t, t)
        assert 0 < scale <= 1.0
        np.testing.assert_allclose(ts, scale * t, atol=1e-12)   # parallel: same direction


def test_saturation_rejects_bad_limit():
    with pytest.raises(ValueError, match='w_max'):
        OmniKinematics.saturate(np.ones(4), 0.0)


def test_default_drive_uses_shared_geometry():
    kin, mapping = default_drive()
    assert kin.n == 4
    assert kin.R == pytest.approx(0.156, abs=2e-4)
    assert kin.r == pytest.approx(0.0375)
    np.testing.assert_allclose(np.degrees(kin.wheel_angles), [45, 135, 225, 315], atol=1e-9)
    assert mapping.joint_names == ('front_left', 'front_right', 'rear_left', 'rear_right')
    assert mapping.rim_joint_names[1] == 'front_right_rim_joint'


def urdf_joint_speed(name, vx, vy, wz):
    """Positive rim spin drives the hub along (-sin g, cos g): (-sin g vx + cos g vy + R wz)/r."""
    g = math.radians(URDF_ANGLE[name])
    return (-math.sin(g) * vx + math.cos(g) * vy + R * wz) / r


@pytest.mark.parametrize('twist, signs', [
    ((0.3, 0.0, 0.0), [-1, 1, -1, 1]),     # forward: FL -, FR +, RL -, RR +
    ((0.0, 0.3, 0.0), [1, 1, -1, -1]),     # strafe left
    ((0.0, 0.0, 1.0), [1, 1, 1, 1]),       # turn left: every rim spins positive
])
def test_joint_mapping_signs(twist, signs):
    kin, mapping = default_drive()
    joints = mapping.to_joints(kin.inverse(*twist))
    np.testing.assert_array_equal(np.sign(joints), signs)
    expected = [urdf_joint_speed(name, *twist) for name in mapping.joint_names]
    np.testing.assert_allclose(joints, expected, rtol=2e-3)  # R 0.15601 vs 0.156


def test_joint_mapping_round_trip_and_forward():
    kin, mapping = default_drive()
    twists = np.random.default_rng(5).uniform(-1, 1, size=(10, 3))
    joints = mapping.to_joints(kin.inverse_twist(twists))
    np.testing.assert_allclose(kin.forward(mapping.from_joints(joints)), twists, atol=1e-12)


def test_mapping_rejects_mismatched_names():
    with pytest.raises(ValueError, match='do not match'):
        JointMapping.for_wheels(['a', 'b', 'c', 'd'])


def test_from_geometry_rejects_uneven_wheels():
    geo = SimpleNamespace(contact_radius=R, wheel_radius=r,
                          wheel_names=['front_left', 'rear_left', 'rear_right', 'front_right'],
                          wheel_angles=np.radians([45, 135, 200, 315]))
    with pytest.raises(ValueError, match='evenly'):
        from_geometry(geo)


def test_wheel_commander_timeout_nan_and_time_jump():
    kin, mapping = default_drive()
    cmd = WheelCommander(kin, mapping, IkParams(max_wheel_speed=20.0, cmd_timeout=0.5))
    np.testing.assert_array_equal(cmd.joint_velocities(0.0), 0.0)    # nothing received yet
    assert cmd.set_command(10.0, (0.3, 0.0, 0.0)) is None
    expected = mapping.to_joints(kin.inverse(0.3, 0, 0))
    np.testing.assert_allclose(cmd.joint_velocities(10.4), expected)
    np.testing.assert_array_equal(cmd.joint_velocities(10.6), 0.0)   # timed out
    assert 'NaN or inf' in cmd.set_command(11.0, (math.nan, 0.0, 0.0))
    assert 'NaN or inf' in cmd.set_command(11.0, (0.1, math.inf, 0.0))
    assert cmd.set_command(12.0, (5.0, 0.0, 0.0)) is None            # saturated
    assert cmd.saturation() == pytest.approx(20.0 / np.abs(kin.inverse(5.0, 0, 0)).max())
    assert np.abs(cmd.joint_velocities(12.0)).max() == pytest.approx(20.0)
    np.testing.assert_array_equal(cmd.joint_velocities(3.0), 0.0)    # clock jumped back


@pytest.mark.parametrize('twist', [(1e308, 1e308, 0.0), (1e300, 0.0, 0.0), (0.0, 0.0, -1e5)])
def test_wheel_commander_drops_huge_commands_and_keeps_the_last_good_one(twist):
    """A command overflowing the IK (NaN wheels before) or 1000x over the limit is dropped."""
    kin, mapping = default_drive()
    cmd = WheelCommander(kin, mapping, IkParams(max_wheel_speed=20.0, cmd_timeout=0.5))
    cmd.set_command(1.0, (0.2, 0.1, 0.0))
    good = cmd.joint_velocities(1.1)
    assert 'max_wheel_speed' in cmd.set_command(1.2, twist)
    np.testing.assert_array_equal(cmd.joint_velocities(1.3), good)
    np.testing.assert_array_equal(cmd.joint_velocities(1.6), 0.0)   # the good one expires
    # just under the limit: accepted and saturated, every wheel finite
    assert cmd.set_command(2.0, (0.999 * 1000 * 20.0 * r, 0.0, 0.0)) is None
    assert np.all(np.isfinite(cmd.joint_velocities(2.0)))


@pytest.mark.parametrize('field, value', [('max_wheel_speed', 0.0), ('cmd_timeout', -1.0),
                                          ('rate', 0.0), ('rate', math.nan)])
def test_ik_params_validate(field, value):
    with pytest.raises(ValueError, match=field):
        IkParams(**{field: value}).validate()


def test_wheel_commander_ramps_at_max_wheel_acceleration():
    """With max_wheel_acceleration the wheels reach a command, and stop at its timeout, at that
    rate at most, all by one factor (the body keeps its direction); 0 gives every step at once."""
    kin, mapping = default_drive()
    params = IkParams(max_wheel_speed=20.0, cmd_timeout=0.5, max_wheel_acceleration=50.0)
    cmd = WheelCommander(kin, mapping, params)
    full = mapping.to_joints(kin.inverse(0.3, 0.1, 0.0))
    np.testing.assert_array_equal(cmd.joint_velocities(0.0), 0.0)
    assert cmd.set_command(0.0, (0.3, 0.1, 0.0)) is None
    outputs, t = [], 0.0
    while t < 0.45:
        t += 0.02
        outputs.append(cmd.joint_velocities(t))
    outputs = np.array(outputs)
    steps = np.abs(np.diff(np.vstack([np.zeros(4), outputs]), axis=0)).max(axis=1)
    assert steps.max() <= 50.0 * 0.02 + 1e-9
    for w in outputs:                     # every output is the command scaled down
        k = float(w @ full / (full @ full))
        np.testing.assert_allclose(w, k * full, atol=1e-9)
    np.testing.assert_allclose(outputs[-1], full)   # reached within |full| / 50 s
    assert np.abs(full).max() / 50.0 < 0.45
    # the command expires at 0.5 s: the wheels ramp down instead of stopping at once
    after = cmd.joint_velocities(0.52)
    assert 0.0 < np.abs(after).max() < np.abs(full).max()
    np.testing.assert_array_equal(cmd.joint_velocities(2.0), 0.0)
    # the clock going back (a simulator reset) gives the new target at once
    cmd.set_command(5.0, (0.3, 0.1, 0.0))
    cmd.joint_velocities(5.0)
    np.testing.assert_array_equal(cmd.joint_velocities(1.0), 0.0)
    # 0: no ramp
    instant = WheelCommander(kin, mapping, dataclasses.replace(params, max_wheel_acceleration=0.0))
    instant.set_command(0.0, (0.3, 0.1, 0.0))
    np.testing.assert_allclose(instant.joint_velocities(0.01), full)


def test_change_sender_sends_changes_at_once_and_unchanged_commands_at_the_keepalive_rate():
    """omni_ik sends a wheel command when it changes; an unchanged one again after
    1 / keepalive_rate (the simulator holds it meanwhile), and at once after the clock went
    back; keepalive_rate 0 sends only changes."""
    send = ChangeSender(5.0)
    w, v = np.array([1.0, -1.0, 1.0, -1.0]), np.array([1.0, -1.0, 1.0, -0.5])
    assert send.due(0.0, w)
    assert [send.due(t, w) for t in (0.02, 0.1, 0.18)] == [False] * 3
    assert send.due(0.2, w)                       # keepalive
    assert send.due(0.22, v)                      # a change, at once
    assert not send.due(0.24, v)
    assert send.due(0.1, v)                       # the clock went back
    only_changes = ChangeSender(0.0)
    assert only_changes.due(0.0, w)
    assert not only_changes.due(100.0, w)
    assert only_changes.due(100.02, v)
    every_tick = ChangeSender(50.0)
    assert all(every_tick.due(0.02 * k, w) for k in range(10))
