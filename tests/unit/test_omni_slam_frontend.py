"""Scan-matched odometry: drift removed, degenerate corridors, coarse search, untrusted scans."""

import numpy as np
import pytest
from omni_slam_room import ray_cast

from omni_common.se2 import compose, relative, wrap_angle
from omni_slam.frontend import correlative, icp
from omni_slam.frontend.scan_odometry import MIN_STD, ScanOdometry, scan_odometry
from omni_slam.io.carmen import LaserReading
from omni_slam.params import GMappingParams

ANGLES = np.radians(np.arange(-180, 180, 1.0))
PARAMS = GMappingParams()


def front_end(params: GMappingParams, max_urange: float) -> ScanOdometry:
    return ScanOdometry(params.frontend, params.filter.motion_model(), ANGLES, max_urange)


def odometry_of(readings, params: GMappingParams, max_urange: float):
    return scan_odometry(readings, ANGLES, params.frontend, params.filter.motion_model(),
                         max_urange)


def path(n=80):
    """A loop in the room (omni_slam_room.ROOM): 3.8 m, 2 pi of turn."""
    t = np.linspace(0, 2 * np.pi, n)
    return np.stack([1.0 + 2.0 * np.cos(t), 0.5 + 1.2 * np.sin(t), t + np.pi / 2], axis=1)


def wheel_odometry(truth, rng, heading_drift=0.02, scale=1.02):
    """Increments with a heading error of ``heading_drift`` [rad] per step and a scale error."""
    odom = [truth[0].copy()]
    for a, b in zip(truth[:-1], truth[1:], strict=True):
        d = relative(a, b) * [scale, scale, 1.0] + [0.0, 0.0, heading_drift]
        odom.append(compose(odom[-1], d + rng.normal(0, [0.002, 0.002, 0.002])))
    return np.array(odom)


def readings_of(truth, odom, rng, cast=ray_cast):
    return [LaserReading(float(k), ANGLES, cast(t, ANGLES, 0.01, rng), o)
            for k, (t, o) in enumerate(zip(truth, odom, strict=True))]


def relative_errors(poses, truth, k):
    i = np.arange(0, len(truth) - k)
    e = relative(poses[i], poses[i + k]) - relative(truth[i], truth[i + k])
    return np.hypot(e[:, 0], e[:, 1]), np.abs(wrap_angle(e[:, 2]))


def test_removes_the_heading_drift_of_wheel_odometry():
    rng = np.random.default_rng(0)
    truth = path()
    odom = wheel_odometry(truth, rng)
    poses, front = odometry_of(readings_of(truth, odom, rng), PARAMS, 8.0)
    # the wheel odometry ends 79 x 0.02 rad = 1.58 rad off; the scan-matched one within 1 deg
    end_wheel = relative(truth[0], truth[-1])[2] - relative(odom[0], odom[-1])[2]
    end_front = relative(truth[0], truth[-1])[2] - relative(poses[0], poses[-1])[2]
    assert abs(wrap_angle(end_wheel)) > 1.5
    assert abs(wrap_angle(end_front)) < np.radians(1.0)
    # relative poses 10 readings apart: centimetres, where the wheel odometry is decimetres off
    err_front, _ = relative_errors(poses, truth, 10)
    err_wheel, _ = relative_errors(odom, truth, 10)
    assert err_front.mean() < 0.02 < 0.05 < err_wheel.mean()
    assert front.trusted == len(truth) - 1 and front.untrusted == 0
    np.testing.assert_array_equal(poses[0], odom[0])


def test_coarse_search_recovers_degrees_at_a_long_step():
    # 1 m steps with 6 degrees of heading error each: beyond the fine matcher's basin
    rng = np.random.default_rng(3)
    truth = np.array([[-1.5 + 0.5 * k, 0.3 * np.sin(k), 0.1 * k] for k in range(8)])
    odom = wheel_odometry(truth, rng, heading_drift=np.radians(6.0), scale=1.0)
    params = PARAMS.replace(srr=0.1, srt=0.2)
    poses, front = odometry_of(readings_of(truth, odom, rng), params, 8.0)
    _, rot = relative_errors(poses, truth, 1)
    assert front.coarse == len(truth) - 1
    assert np.degrees(rot.max()) < 0.5, np.degrees(rot)


def corridor_cast(pose, angles, noise=0.0, rng=None):
    """A straight corridor along x, walls at y = -1 and y = +1, no feature along it."""
    a = pose[2] + np.asarray(angles)
    s = np.sin(a)
    with np.errstate(divide="ignore"):
        r = np.where(s > 0, (1.0 - pose[1]) / s, (-1.0 - pose[1]) / s)
    r = np.where(np.abs(s) > 1e-3, r, np.inf)
    r = np.where(r < 20.0, r, np.inf)
    return r + (rng.normal(0.0, noise, r.shape) if noise else 0.0)


def test_corridor_keeps_the_odometry_along_it_and_corrects_across():
    rng = np.random.default_rng(4)
    truth = np.array([[0.5 * k, 0.2 * np.sin(0.3 * k), 0.05 * np.sin(0.5 * k)]
                      for k in range(30)])
    # the wheels: 10 % too long along the corridor, drifting sideways and in heading
    odom = [truth[0]]
    for a, b in zip(truth[:-1], truth[1:], strict=True):
        d = relative(a, b) * [1.1, 1.0, 1.0] + [0.0, 0.02, 0.01]
        odom.append(compose(odom[-1], d))
    odom = np.array(odom)
    poses, front = odometry_of(readings_of(truth, odom, rng, corridor_cast), PARAMS,
                                 20.0)
    assert front.degenerate >= len(truth) - 2
    # along the corridor: the odometry's distance (10 % long), not a guess of the matcher
    np.testing.assert_allclose(poses[-1, 0] - poses[0, 0], 1.1 * (truth[-1, 0] - truth[0, 0]),
                               rtol=0.005)
    # across it and in heading: the walls' (the odometry drifted 0.6 m and 17 degrees)
    assert np.abs(poses[:, 1] - truth[:, 1]).max() < 0.03
    assert np.degrees(np.abs(wrap_angle(poses[:, 2] - truth[:, 2])).max()) < 0.5
    assert abs(odom[-1, 1] - truth[-1, 1]) > 0.5


def test_weak_direction_is_given_in_the_odometry_frame():
    # the robot faces 0.6 rad off the corridor (along x): the weak direction is still x
    rng = np.random.default_rng(5)
    truth = np.array([[0.3 * k, 0.1, 0.6] for k in range(6)])
    front = front_end(PARAMS, 20.0)
    steps = [front.process(t, corridor_cast(t, ANGLES, 0.005, rng)) for t in truth]
    assert steps[0].weak is None
    for step in steps[1:]:
        assert step.degenerate
        assert abs(step.weak[0]) == pytest.approx(1.0, abs=1e-3), step.weak


def test_blocked_scan_keeps_the_odometry_increment():
    rng = np.random.default_rng(1)
    truth = path(40)
    odom = wheel_odometry(truth, rng, heading_drift=0.0)
    front = front_end(PARAMS, 8.0)
    for k in range(30):
        front.process(odom[k], ray_cast(truth[k], ANGLES, 0.01, rng))
    before = front.pose.copy()
    no_return = np.full(len(ANGLES), np.inf)  # nothing in range at all
    step = front.process(odom[30], no_return)
    np.testing.assert_allclose(step.pose, compose(before, relative(odom[29], odom[30])),
                               atol=1e-12)
    assert front.untrusted == 1 and not step.trusted
    # its covariance is the odometry's error as the innovations taught it: this odometry is
    # better than slam_gmapping's defaults (srr..stt) say, so narrower than their model ...
    inc = relative(odom[29], odom[30])
    std = np.sqrt(np.diag(step.cov))
    model = PARAMS.filter.stt * abs(inc[2]) + PARAMS.filter.srt * np.hypot(*inc[:2])
    assert front.odometry_fit[2] < 0.5
    assert std[2] == pytest.approx(max(model * np.sqrt(front.odometry_fit[2]), MIN_STD[2]))
    assert std[2] < 0.75 * model
    # ... while the prior of the matches keeps the model, not narrowed
    assert front.odometry_ratio[2] == 1.0


def test_key_scans_and_window():
    rng = np.random.default_rng(2)
    truth = path(40)
    params = PARAMS.replace(frontend_window=3, frontend_key_distance=0.2,
                                 frontend_key_angle=10.0)
    front = front_end(params, 8.0)
    keys = 0
    last_key = None
    for t in truth:
        front.process(t, ray_cast(t, ANGLES, 0.0, rng))
        if last_key is None or np.hypot(*relative(last_key, front.pose)[:2]) >= 0.2:
            keys += 1
            last_key = front.pose.copy()
        np.testing.assert_allclose(front.key_pose, last_key)
    assert len(front.keys) == 3 and keys > 3


@pytest.mark.parametrize("name,value", [("frontend_window", 0), ("frontend_degeneracy", 2.0),
                                        ("frontend_key_distance", -1.0),
                                        ("frontend_match_scale", 0.0),
                                        ("frontend_min_inliers", float("nan"))])
def test_bad_parameter_is_named(name, value):
    with pytest.raises(ValueError, match=name):
        PARAMS.replace(**{name: value}).validate()


def scan_points(pose, cast=ray_cast):
    pts, _ = icp.endpoints(ANGLES, cast(pose, ANGLES), 20.0)
    return pts


def test_point_to_line_icp_recovers_an_offset():
    rng = np.random.default_rng(5)
    ref = scan_points(np.array([0.5, 0.2, 0.3]))
    r = np.hypot(ref[:, 0], ref[:, 1])
    normals, valid = icp.surface_normals(ref, 0.1 + 3 * r * np.radians(1.0))
    assert valid.mean() > 0.8
    pmap = icp.PointMap(ref[valid], normals[valid])
    offset = np.array([0.12, -0.08, np.radians(4.0)])
    # the same place seen from the offset pose: its endpoints in its own frame
    scan = scan_points(compose(np.array([0.5, 0.2, 0.3]), offset))
    scan = scan + rng.normal(0, 0.005, scan.shape)
    m = icp.match(pmap, scan, np.zeros(3), np.zeros(3), np.zeros((3, 3)))
    assert np.hypot(*(m.pose[:2] - offset[:2])) < 0.005
    assert abs(m.pose[2] - offset[2]) < np.radians(0.2)
    assert m.inliers > 0.9 * len(scan)
    assert icp.degenerate_direction(m.hessian, 0.05) is None


def test_degenerate_direction_of_a_corridor_is_its_axis():
    ref = scan_points(np.array([0.0, 0.0, 0.0]), corridor_cast)
    r = np.hypot(ref[:, 0], ref[:, 1])
    normals, valid = icp.surface_normals(ref, 0.1 + 3 * r * np.radians(1.0))
    m = icp.match(icp.PointMap(ref[valid], normals[valid]), ref, np.zeros(3), np.zeros(3),
                  np.zeros((3, 3)) + np.eye(3) * 1e-6)
    weak = icp.degenerate_direction(m.hessian, 0.02)
    assert weak is not None and abs(weak[0]) > 0.999
    # the Schur complement against a direct formula
    h = np.array([[4.0, 1.0, 2.0], [1.0, 3.0, 0.5], [2.0, 0.5, 2.0]])
    expected = h[:2, :2] - np.outer(h[:2, 2], h[2, :2]) / h[2, 2]
    np.testing.assert_allclose(icp.marginal_xy(h), expected)


def test_correlative_search_finds_the_pose_on_its_grid():
    ref = scan_points(np.array([0.3, 0.1, 0.0]))
    lg = correlative.likelihood_grid(ref, 0.1, 1.0)
    true = np.array([0.3, -0.2, np.radians(7.0)])
    scan = scan_points(compose(np.zeros(3), true) + [0.3, 0.1, 0.0])
    scan_in_ref = scan  # seen from ref + true, expressed in its own frame
    best, score = correlative.search(lg, scan_in_ref, np.zeros(3), 0.5, np.radians(10.0),
                                     np.radians(0.5))
    np.testing.assert_allclose(best[:2], true[:2], atol=0.1)
    assert abs(best[2] - true[2]) <= np.radians(0.5)
    _, at_zero = correlative.search(lg, scan_in_ref, np.zeros(3), 0.0, 0.0, np.radians(0.5))
    assert score > 0.8 > at_zero


def test_a_gyro_bias_after_a_stretch_of_good_odometry_is_learnt():
    """Standing still (the odometry exact), then driving with 5 % slip
    and a heading bias the srr..stt model does not expect: the front end must learn the bias
    from the match's own offset, not from its estimate pulled towards the prediction (which
    kept the ratio down and followed the gyro)."""
    params = GMappingParams.flat(srr=0.01, srt=0.01, str=0.01, stt=0.01)
    rng = np.random.default_rng(1)
    loop = path(120)
    truth = np.concatenate([np.repeat(loop[:1], 40, axis=0), loop])
    odom = [truth[0].copy()]
    for a, b in zip(truth[:-1], truth[1:], strict=True):
        d = relative(a, b)
        moving = np.hypot(d[0], d[1]) > 1e-9
        odom.append(compose(odom[-1], d * [1.05, 1.05, 1.0] + [0.0, 0.0, 0.004 * moving]))
    odom = np.array(odom)
    poses, front = odometry_of(readings_of(truth, odom, rng), params, 8.0)
    end = relative(truth[0], truth[-1])
    wheel = abs(wrap_angle(end[2] - relative(odom[0], odom[-1])[2]))
    scan = abs(wrap_angle(end[2] - relative(poses[0], poses[-1])[2]))
    assert wheel > np.radians(25.0) and scan < np.radians(10.0), np.degrees([wheel, scan])
    assert front.odometry_ratio[2] > 2.0, front.odometry_ratio
    err, _ = relative_errors(poses, truth, 10)
    assert err.mean() < 0.02
