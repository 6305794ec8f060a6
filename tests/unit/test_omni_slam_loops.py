"""Loop closure and the pose graph: a ring corridor driven twice, the odometry jumping between."""

import numpy as np
import pytest
from omni_slam_room import _box_hits

from omni_common.se2 import compose, relative, wrap_angle
from omni_slam.io.carmen import LaserReading
from omni_slam.loops import posegraph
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
    params = GMappingParams.flat(particles=5, sigma=0.002, llsamplerange=0.0,
                                 lasamplerange=0.0, maxRange=30.0, maxUrange=20.0, xmin=-5,
                                 xmax=5, ymin=-5, ymax=5, srr=0.05, srt=0.01, str=0.01,
                                 stt=0.01, frontend=False, linearOdometryReliability=3.0,
                                 loop_closure=loop_closure)
    return replay(readings, params), truth


def loop_errors(poses, truth):
    """Relative pose errors between each reading of lap 2 and the same place in lap 1."""
    half = len(truth) // 2
    i, j = np.arange(half), np.arange(half) + half
    e = relative(poses[i], poses[j]) - relative(truth[i], truth[j])
    return np.hypot(e[:, 0], e[:, 1]), np.abs(wrap_angle(e[:, 2]))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_second_lap_closes_on_the_first(seed):
    res, truth = run(True, seed)
    trans, rot = loop_errors(res.poses, truth)
    loops = res.stats["loops"]
    assert loops["closures"] >= 1 and loops["edges"] >= 2
    assert trans.mean() < 0.1, trans.mean()
    # the closure (confirmed within a few updates of the jump) sets the heading and the offset
    # across the corridor at once; the offset along it only shows where the corridor has
    # features, at the next corner (lap 2's reading 35): from there on, centimetres
    assert np.degrees(rot[12:].max()) < 1.0, np.degrees(rot[12:].max())
    corner = slice(35, None)
    assert trans[corner].mean() < 0.05 and trans[corner].max() < 0.35, (
        trans[corner].mean(), trans[corner].max())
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
        GMappingParams().replace(**{name: value}).validate()


def test_a_correction_beyond_the_drift_is_no_loop():
    """A look-alike place 2.5 m off (the maze on bad odometry folded so) is refused when the
    trajectory since the old pose can have drifted by decimetres; across a corridor only the
    offset across it counts."""
    from omni_slam.loops.closer import LoopCloser
    drift = np.diag([0.1 ** 2, 0.1 ** 2, np.radians(1.0) ** 2])
    now = np.array([3.0, 4.0, 0.5])
    assert LoopCloser._implausible(now + [2.5, 0.0, 0.0], now, drift, None)
    assert LoopCloser._implausible(now + [0.0, 0.0, np.radians(8.0)], now, drift, None)
    assert not LoopCloser._implausible(now + [0.25, -0.2, np.radians(2.0)], now, drift, None)
    along = np.array([1.0, 0.0])
    assert not LoopCloser._implausible(now + [2.5, 0.1, 0.0], now, drift, along)
    assert LoopCloser._implausible(now + [0.0, 2.5, 0.0], now, drift, along)


def _square_chain(n=40, noise=0.0):
    """Poses of a 10 x 10 m square driven in 1 m steps, and its chain edges' z and information
    (each step's covariance diag(0.02 m, 0.02 m, 0.5 deg)^2)."""
    poses = [np.zeros(3)]
    for k in range(n):
        poses.append(compose(poses[-1], [1.0, 0.0, np.pi / 2 if k % 10 == 9 else 0.0]))
    poses = np.array(poses)
    i, j = np.arange(n), np.arange(1, n + 1)
    step_cov = np.diag([0.02 ** 2, 0.02 ** 2, np.radians(0.5) ** 2])
    info = np.tile(np.linalg.inv(step_cov), (n, 1, 1))
    return poses, i, j, relative(poses[i], poses[j]), info, step_cov


def test_graph_covariance_along_a_chain_is_the_propagated_drift():
    poses, i, j, z, info, step_cov = _square_chain()
    # the drift propagated by hand from node 5 to node 33 (world frame)
    cov = np.zeros((3, 3))
    for k in range(5, 33):
        d = poses[k + 1, :2] - poses[k, :2]
        jac = np.array([[1.0, 0.0, -d[1]], [0.0, 1.0, d[0]], [0.0, 0.0, 1.0]])
        c, s = np.cos(poses[k, 2]), np.sin(poses[k, 2])
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        cov = jac @ cov @ jac.T + rot @ step_cov @ rot.T
    got = posegraph.covariance(poses, i, j, z, info, fixed=5, of=33)
    np.testing.assert_allclose(got, cov, rtol=1e-6, atol=1e-12)
    # held at the other end, the same relative uncertainty seen from there: position spread
    # is not the same matrix (the frame moves), the heading's is
    back = posegraph.covariance(poses, i, j, z, info, fixed=33, of=5)
    assert back[2, 2] == pytest.approx(cov[2, 2], rel=1e-6)
    assert posegraph.covariance(poses, i, j, z, info, fixed=7, of=7).max() == 0.0


def test_a_loop_edge_shrinks_the_drift_between_its_ends():
    poses, i, j, z, info, _ = _square_chain()
    chain_only = posegraph.covariance(poses, i, j, z, info, fixed=2, of=40)
    # a closure between node 0 and node 40 (the same place): node 2 to node 40 is now two
    # metres of driving away through the loop edge, not 38
    li, lj = np.r_[i, 0], np.r_[j, 40]
    lz = np.r_[z, [relative(poses[0], poses[40])]]
    linfo = np.r_[info, [np.diag([1e4, 1e4, 1e4])]]
    looped = posegraph.covariance(poses, li, lj, lz, linfo, fixed=2, of=40)
    assert np.trace(looped[:2, :2]) < 0.05 * np.trace(chain_only[:2, :2])
    assert looped[2, 2] < 0.1 * chain_only[2, 2]
    # what hangs before the held node adds nothing when no edge reaches past it: the answer
    # is the same as the chain cut at it (the nodes left out are exact, not approximate)
    cut = posegraph.covariance(poses[10:], i[10:] - 10, j[10:] - 10, z[10:], info[10:],
                               fixed=2, of=25)
    np.testing.assert_allclose(posegraph.covariance(poses, i, j, z, info, fixed=12, of=35), cut,
                               rtol=1e-9, atol=1e-15)


def test_a_loop_edge_found_on_a_particle_that_died_out_holds_on_the_survivor():
    """The loop edges are kept by scan: every particle has a node for each scan,
    so an edge found while particle A was best still constrains B's trajectory once A's line
    is gone (by node id it was dropped, and the loop search fell back to the drift since the
    nearest old pose)."""
    from types import SimpleNamespace

    from omni_slam.filter.rbpf import Trajectories
    from omni_slam.loops.closer import LoopCloser
    from omni_slam.loops.params import LoopParams
    traj = Trajectories()
    node = traj.add(np.zeros((1, 3)), np.array([-1]), 0)          # scan 0, shared root
    for scan in range(1, 6):                                       # scans 1..5: two lines
        poses = np.array([[scan, 0.0, 0.0], [scan, 0.1, 0.0]])
        parents = np.repeat(node, 2) if len(node) == 1 else node
        node = traj.add(poses, parents, scan)
    line_a, line_b = traj.chain(int(node[0])), traj.chain(int(node[1]))
    assert not set(line_a[1:]) & set(line_b[1:])
    closer = LoopCloser(LoopParams(), 20.0, 0.02)
    info = np.eye(3)
    # found while A was best: from scan 1 to scan 4, in scan numbers
    closer.edges.append((int(traj.reading[line_a[1]]), int(traj.reading[line_a[4]]),
                         np.array([3.0, 0.0, 0.0]), info))
    li, lj, _, _ = closer._loop_edges(SimpleNamespace(scans=traj.reading[line_b]))
    assert (li, lj) == ([1], [4])
