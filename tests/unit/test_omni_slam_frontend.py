"""Scan-matched odometry: heading drift of the wheel odometry removed, untrusted scans skipped."""
import numpy as np
import pytest
from omni_slam_room import ray_cast

from omni_common.se2 import compose, relative, wrap_angle
from omni_slam.carmen import LaserReading
from omni_slam.frontend import ScanOdometry, ScanOdometryParams, scan_odometry
from omni_slam.tiles import TileMaps

ANGLES = np.radians(np.arange(-180, 180, 1.0))


def path(n=80):
    """A loop in the room (omni_slam_room.ROOM): 3.8 m, 2 pi of turn."""
    t = np.linspace(0, 2 * np.pi, n)
    return np.stack([1.0 + 2.0 * np.cos(t), 0.5 + 1.2 * np.sin(t), t + np.pi / 2], axis=1)


def wheel_odometry(truth, rng, heading_drift=0.02):
    """Increments with a heading error of ``heading_drift`` [rad] per step and a 2 % scale."""
    odom = [truth[0].copy()]
    for a, b in zip(truth[:-1], truth[1:], strict=True):
        d = relative(a, b) * [1.02, 1.0, 1.0] + [0.0, 0.0, heading_drift]
        odom.append(compose(odom[-1], d + rng.normal(0, [0.002, 0.002, 0.002])))
    return np.array(odom)


def readings_of(truth, odom, rng):
    return [LaserReading(float(k), ANGLES, ray_cast(t, ANGLES, 0.01, rng), o)
            for k, (t, o) in enumerate(zip(truth, odom, strict=True))]


def test_removes_the_heading_drift_of_wheel_odometry():
    rng = np.random.default_rng(0)
    truth = path()
    odom = wheel_odometry(truth, rng)
    poses, front = scan_odometry(readings_of(truth, odom, rng), ANGLES, ScanOdometryParams(),
                                 8.0, 8.0)
    # the wheel odometry ends 79 x 0.02 rad = 1.58 rad off; the scan-matched one within 2 deg
    end_wheel = relative(truth[0], truth[-1])[2] - relative(odom[0], odom[-1])[2]
    end_front = relative(truth[0], truth[-1])[2] - relative(poses[0], poses[-1])[2]
    assert abs(wrap_angle(end_wheel)) > 1.5
    assert abs(wrap_angle(end_front)) < np.radians(2.0)
    # relative poses 10 readings apart: centimetres, where the wheel odometry is decimetres off
    i = np.arange(0, len(truth) - 10)
    err_front = np.hypot(*(relative(poses[i], poses[i + 10]) - relative(truth[i], truth[i + 10]))
                         [:, :2].T)
    err_wheel = np.hypot(*(relative(odom[i], odom[i + 10]) - relative(truth[i], truth[i + 10]))
                         [:, :2].T)
    assert err_front.mean() < 0.02 < 0.05 < err_wheel.mean()
    assert front.trusted == len(truth) - 1 and front.untrusted == 0
    np.testing.assert_array_equal(poses[0], odom[0])


def test_blocked_scan_keeps_the_odometry_increment():
    rng = np.random.default_rng(1)
    truth = path(20)
    odom = wheel_odometry(truth, rng, heading_drift=0.0)
    front = ScanOdometry(ScanOdometryParams(), ANGLES, 8.0, 8.0)
    for k in range(10):
        front.process(odom[k], ray_cast(truth[k], ANGLES, 0.01, rng))
    before = front.pose.copy()
    blocked = np.full(len(ANGLES), 0.3)  # a person right in front of the laser, all around
    pose = front.process(odom[10], blocked)
    np.testing.assert_allclose(pose, compose(before, relative(odom[9], odom[10])), atol=1e-12)
    assert front.untrusted == 1
    no_return = np.full(len(ANGLES), np.inf)  # nothing usable at all
    pose = front.process(odom[11], no_return)
    np.testing.assert_allclose(pose, compose(before, relative(odom[9], odom[11])), atol=1e-12)
    assert front.untrusted == 2


def test_key_scans_and_window():
    rng = np.random.default_rng(2)
    truth = path(40)
    params = ScanOdometryParams(window=3, key_distance=0.2, key_angle=10.0)
    front = ScanOdometry(params, ANGLES, 8.0, 8.0)
    keys = 0
    last_key = None
    for t in truth:
        front.process(t, ray_cast(t, ANGLES, 0.0, rng))
        if last_key is None or np.hypot(*relative(last_key, front.pose)[:2]) >= 0.2:
            keys += 1
            last_key = front.pose.copy()
        np.testing.assert_allclose(front.key_pose, last_key)
    assert len(front.keys) == 3 and keys > 3


@pytest.mark.parametrize("name,value", [("window", 0), ("sigma", 0.0), ("key_distance", -1.0),
                                        ("delta", float("nan")), ("iterations", 31)])
def test_bad_parameter_is_named(name, value):
    with pytest.raises(ValueError, match=name):
        ScanOdometryParams(**{name: value}).validate()


def test_tile_maps_clear_frees_every_tile():
    maps = TileMaps(2, -5, -5, 5, 5, 0.05, capacity=8)
    ranges = np.full(36, 2.0)
    a = np.radians(np.arange(0, 360, 10.0))
    maps.register(np.zeros((2, 3)), np.cos(a), np.sin(a), ranges)
    assert maps.tiles_in_use() > 0 and maps.counts(0).sum() == 36
    maps.clear()
    assert maps.tiles_in_use() == 0 and maps.counts(0).sum() == 0
    maps.register(np.zeros((2, 3)), np.cos(a), np.sin(a), ranges)
    assert maps.counts(1).sum() == 36
