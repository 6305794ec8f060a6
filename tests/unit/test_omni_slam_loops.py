"""Loop closure and the pose graph: a ring corridor driven twice, the odometry jumping between."""
import dataclasses

import numpy as np
import pytest
from omni_slam_room import _box_hits

from omni_common.se2 import compose, relative, wrap_angle
from omni_slam import posegraph
from omni_slam.carmen import LaserReading
from omni_slam.params import GMappingParams
from omni_slam.replay import replay

ANGLES = np.radians(np.arange(-90.0, 90.0, 1.0))
# a square ring corridor, 2 m wide, 28 m a side: featureless sides (the front end keeps the
# odometry along them) and a few boxes at the corners
OUTER = (-15.0, -15.0, 15.0, 15.0)
INNER = (-13.0, -13.0, 13.0, 13.0)
BOXES = [(-15.0, -15.0, -14.5, -14.2), (-14.0, -15.0, -13.6, -14.7), (14.3, -15.0, 15.0, -14.6),
         (14.6, -14.0, 15.0, -13.5), (14.4, 14.5, 15.0, 15.0), (13.4, 14.7, 13.9, 15.0),
         (-15.0, 14.2, -14.6, 15.0), (-14.3, 14.6, -13.7, 15.0)]


def ring_cast(pose, angles):
    x, y, th = pose
    a = th + np.asarray(angles)
    c, s = np.cos(a), np.sin(a)
    r = np.minimum(_box_hits(x, y, c, s, OUTER), _box_hits(x, y, c, s, INNER))
    for box in BOXES:
        r = np.minimum(r, _box_hits(x, y, c, s, box))
    return r


def ring_path(laps=2, step=0.8):
    """Along the corridor's middle (|x| or |y| = 14), anticlockwise, from (-14, -14)."""
    corners = np.array([[-14.0, -14.0], [14.0, -14.0], [14.0, 14.0], [-14.0, 14.0]])
    poses = []
    for _ in range(laps):
        for k in range(4):
            a, b = corners[k], corners[(k + 1) % 4]
            n = int(round(np.hypot(*(b - a)) / step))
            heading = np.arctan2(*(b - a)[::-1])
            for t in np.arange(n) / n:
                poses.append([*(a + t * (b - a)), heading])
    return np.array(poses)


JUMP = (0.5, -0.3, np.radians(3.0))  # [m, m, rad]


def jumped(truth, jump=JUMP):
    """Exact odometry that jumps by ``jump`` (a wheel slip on a threshold) as lap 2 begins."""
    odom = truth.copy()
    half = len(truth) // 2
    odom[half:] = compose(compose(truth[half], jump), relative(truth[half], truth[half:]))
    return odom


def run(loop_closure: bool, seed=0):
    rng = np.random.default_rng(seed)
    truth = ring_path()
    odom = jumped(truth)
    readings = [LaserReading(float(k), ANGLES, ring_cast(t, ANGLES) + rng.normal(0, 0.01, 180), o)
                for k, (t, o) in enumerate(zip(truth, odom, strict=True))]
    # the log's odometry as it is (no front end to absorb the jump), little motion noise but
    # srr 0.05: the loop closer searches (and accepts) only corrections within 3 std of the
    # drift the odometry model allows since the old pose (0.43 m along 112 m of lap)
    params = GMappingParams(particles=5, sigma=0.002, llsamplerange=0.0, lasamplerange=0.0,
                            maxRange=30.0, maxUrange=20.0, xmin=-5, xmax=5, ymin=-5, ymax=5,
                            srr=0.05, srt=0.01, str=0.01, stt=0.01, frontend=False,
                            linearOdometryReliability=3.0, loop_closure=loop_closure)
    return replay(readings, params), truth


def loop_errors(poses, truth):
    """Relative pose errors between each reading of lap 2 and the same place in lap 1."""
    half = len(truth) // 2
    i, j = np.arange(half), np.arange(half) + half
    e = relative(poses[i], poses[j]) - relative(truth[i], truth[j])
    return np.hypot(e[:, 0], e[:, 1]), np.abs(wrap_angle(e[:, 2]))


def test_second_lap_closes_on_the_first():
    res, truth = run(True)
    trans, rot = loop_errors(res.poses, truth)
    loops = res.stats["loops"]
    assert loops["closures"] >= 1 and loops["edges"] >= 2
    assert trans.mean() < 0.05, trans.mean()
    # after the closure (confirmed within a few updates of the jump): centimetres everywhere
    settled = slice(12, None)
    assert trans[settled].max() < 0.2 and np.degrees(rot[settled].max()) < 1.0, (
        trans[settled].max(), np.degrees(rot[settled].max()))
    # the map grew beyond the initial -5 .. 5 m extent to hold the 30 m ring
    xmin, ymin, xmax, ymax = res.processor.maps.extent
    assert xmin <= -15.0 and xmax >= 15.0 and ymin <= -15.0 and ymax >= 15.0


def test_without_loop_closure_the_laps_disagree():
    res, truth = run(False)
    trans, _ = loop_errors(res.poses, truth)
    assert trans.mean() > 0.5  # the jump this test closes above stays in the map without it


def test_pose_graph_spreads_a_loop_over_the_chain():
    # a square of 40 steps whose odometry turns 0.01 rad too much each step, closed by one edge
    truth = [np.zeros(3)]
    for k in range(40):
        truth.append(compose(truth[-1], [1.0, 0.0, np.pi / 2 if k % 10 == 9 else 0.0]))
    truth = np.array(truth)
    odom = [truth[0]]
    for a, b in zip(truth[:-1], truth[1:], strict=True):
        odom.append(compose(odom[-1], relative(a, b) + [0.0, 0.0, 0.01]))
    odom = np.array(odom)
    i, j = np.arange(40), np.arange(1, 41)
    z = relative(odom[i], odom[j])
    info = np.tile(np.diag([1e4, 1e4, 1e3]), (40, 1, 1))
    i, j = np.r_[i, 0], np.r_[j, 40]
    z = np.r_[z, [np.zeros(3)]]                        # the end is where the start was
    info = np.r_[info, [np.diag([1e6, 1e6, 1e6])]]
    out = posegraph.optimize(odom, i, j, z, info)
    assert np.hypot(*(odom[-1, :2] - truth[-1, :2])) > 2.0
    assert np.hypot(*(out[-1, :2] - truth[-1, :2])) < 0.01
    assert np.abs(out[:, :2] - truth[:, :2]).max() < 0.2
    np.testing.assert_array_equal(out[0], odom[0])      # node 0 held fixed
    # the Jacobians against finite differences
    x = np.array([[0.3, -0.2, 0.4], [1.1, 0.5, -0.7]])
    zz = np.array([[0.5, 0.2, 0.1]])
    a, b = posegraph._jacobians(x, np.array([0]), np.array([1]), zz)
    for node, jac in ((0, a[0]), (1, b[0])):
        num = np.zeros((3, 3))
        for k in range(3):
            d = np.zeros((2, 3))
            d[node, k] = 1e-6
            num[:, k] = (posegraph.edge_errors(x + d, [0], [1], zz)[0]
                         - posegraph.edge_errors(x - d, [0], [1], zz)[0]) / 2e-6
        np.testing.assert_allclose(jac, num, atol=1e-6)


@pytest.mark.parametrize("name,value", [("loop_min_path", 0.0), ("loop_window", -0.1),
                                        ("loop_min_inliers", 1.5)])
def test_bad_loop_parameter_is_named(name, value):
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(GMappingParams(), **{name: value}).validate()


def test_a_correction_beyond_the_drift_is_no_loop():
    """A look-alike place 2.5 m off (the maze on bad odometry folded so) is refused when the
    trajectory since the old pose can have drifted by decimetres; across a corridor only the
    offset across it counts."""
    from omni_slam.loops import LoopCloser
    drift = np.diag([0.1 ** 2, 0.1 ** 2, np.radians(1.0) ** 2])
    now = np.array([3.0, 4.0, 0.5])
    assert LoopCloser._implausible(now + [2.5, 0.0, 0.0], now, drift, None)
    assert LoopCloser._implausible(now + [0.0, 0.0, np.radians(8.0)], now, drift, None)
    assert not LoopCloser._implausible(now + [0.25, -0.2, np.radians(2.0)], now, drift, None)
    along = np.array([1.0, 0.0])
    assert not LoopCloser._implausible(now + [2.5, 0.1, 0.0], now, drift, along)
    assert LoopCloser._implausible(now + [0.0, 2.5, 0.0], now, drift, along)
