"""omni_common's geometry kit against independent references: point transforms against 3 x 3
homogeneous matrices in a loop, quaternions against scipy's Rotation, the grid geometry against a
brute-force search of the cell intervals, the effective sample size against its closed forms."""
import math

import numpy as np
import pytest
import rospy
from scipy.spatial.transform import Rotation

from omni_common.grid import GridGeometry
from omni_common.resample import effective_sample_size
from omni_common.se2 import (
    beam_endpoints,
    compose,
    inverse_transform_points,
    quaternion_from_yaw,
    transform_points,
    yaw_from_quaternion,
)
from omni_common.tf_ros import Buffer, tf_buffer


def matrix(pose):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([[c, -s, pose[0]], [s, c, pose[1]], [0.0, 0.0, 1.0]])


def test_transform_points_matches_homogeneous_matrices():
    rng = np.random.default_rng(3)
    pose = np.array([1.5, -2.0, 2.4])
    pts = rng.uniform(-4, 4, (50, 2))
    want = np.array([(matrix(pose) @ [x, y, 1.0])[:2] for x, y in pts])
    assert np.allclose(transform_points(pose, pts), want, atol=1e-12)
    back = np.array([(np.linalg.inv(matrix(pose)) @ [x, y, 1.0])[:2] for x, y in want])
    assert np.allclose(inverse_transform_points(pose, want), back, atol=1e-12)
    assert np.allclose(inverse_transform_points(pose, transform_points(pose, pts)), pts,
                       atol=1e-12)


def test_transform_points_broadcasts_poses_against_points():
    rng = np.random.default_rng(4)
    poses = rng.uniform(-3, 3, (20, 3))
    pts = rng.uniform(-3, 3, (20, 2))
    one = np.array([0.3, -0.1])
    for i, p in enumerate(poses):
        assert np.allclose(transform_points(poses, pts)[i], (matrix(p) @ [*pts[i], 1.0])[:2])
        assert np.allclose(transform_points(poses, one)[i], (matrix(p) @ [*one, 1.0])[:2])
        back = (np.linalg.inv(matrix(p)) @ [*pts[i], 1.0])[:2]
        assert np.allclose(inverse_transform_points(poses, pts)[i], back)
    # a point in a frame is the position of a pose composed with that point's frame
    offset = np.array([*one, 0.7])
    assert np.allclose(transform_points(poses, one), compose(poses, offset)[:, :2])


def test_beam_endpoints_match_a_loop():
    pose = np.array([0.5, 1.0, -0.8])
    angles = np.linspace(-np.pi, np.pi, 37)
    ranges = np.linspace(0.2, 5.0, 37)
    want = [(matrix(pose) @ [r * math.cos(a), r * math.sin(a), 1.0])[:2]
            for a, r in zip(angles, ranges, strict=True)]
    assert np.allclose(beam_endpoints(pose, angles, ranges), want, atol=1e-12)
    assert beam_endpoints((0.0, 0.0, 0.0), np.zeros(0), np.zeros(0)).shape == (0, 2)


def test_quaternion_from_yaw_matches_scipy():
    for yaw in np.linspace(-3.1, 3.1, 25):
        q = np.array(quaternion_from_yaw(yaw))
        ref = Rotation.from_euler('z', yaw).as_quat()  # (x, y, z, w)
        assert np.allclose(q, ref) or np.allclose(q, -ref), (yaw, q, ref)


def test_yaw_from_quaternion_matches_scipy_with_roll_and_pitch():
    rng = np.random.default_rng(5)
    for _ in range(200):
        yaw, pitch, roll = rng.uniform(-3.1, 3.1), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3)
        q = Rotation.from_euler('ZYX', [yaw, pitch, roll]).as_quat()
        assert math.isclose(yaw_from_quaternion(*q), yaw, abs_tol=1e-9)
        assert math.isclose(yaw_from_quaternion(*(-3.0 * q)), yaw, abs_tol=1e-9)


GEOMETRY = GridGeometry(origin_x=-2.3, origin_y=1.1, resolution=0.25, width=13, height=9)


def brute_force_cell(g: GridGeometry, x: float, y: float):
    """The cell whose half-open interval holds (x, y), searched over a wide range of indices."""
    ix = next(i for i in range(-100, 100)
              if g.origin_x + i * g.resolution <= x < g.origin_x + (i + 1) * g.resolution)
    iy = next(j for j in range(-100, 100)
              if g.origin_y + j * g.resolution <= y < g.origin_y + (j + 1) * g.resolution)
    return ix, iy


def test_world_to_cell_matches_a_search_of_the_cells():
    rng = np.random.default_rng(6)
    x, y = rng.uniform(-6, 4, 300), rng.uniform(-2, 5, 300)
    ix, iy = GEOMETRY.world_to_cell(x, y)
    assert ix.dtype == np.int64 and iy.dtype == np.int64
    assert [(int(a), int(b)) for a, b in zip(ix, iy, strict=True)] == \
        [brute_force_cell(GEOMETRY, a, b) for a, b in zip(x, y, strict=True)]
    inside = GEOMETRY.contains(ix, iy)
    assert inside.tolist() == [0 <= a < 13 and 0 <= b < 9 for a, b in zip(ix, iy, strict=True)]


def test_cell_to_world_gives_the_centres():
    ix, iy = np.meshgrid(np.arange(-2, 15), np.arange(-2, 11))
    wx, wy = GEOMETRY.cell_to_world(ix, iy)
    assert np.allclose(wx, -2.3 + 0.25 * ix + 0.125) and np.allclose(wy, 1.1 + 0.25 * iy + 0.125)
    back = GEOMETRY.world_to_cell(wx, wy)
    assert np.array_equal(back[0], ix) and np.array_equal(back[1], iy)
    gx, gy = GEOMETRY.world_to_grid(*GEOMETRY.grid_to_world(ix + 0.3, iy + 0.9))
    assert np.allclose(gx, ix + 0.3) and np.allclose(gy, iy + 0.9)


def test_effective_sample_size_closed_forms():
    assert effective_sample_size(np.full(40, 1 / 40)) == pytest.approx(40.0)
    assert effective_sample_size(np.eye(1, 40).ravel()) == pytest.approx(1.0)
    rng = np.random.default_rng(7)
    w = rng.random(100)
    w /= w.sum()
    assert effective_sample_size(w) == pytest.approx(1.0 / sum(v * v for v in w))
    assert 1.0 <= effective_sample_size(w) <= 100.0


def test_tf_buffer_keeps_its_cache_time():
    from geometry_msgs.msg import TransformStamped

    def at(sec):
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id, t.header.stamp = 'odom', 'base', rospy.Time(sec)
        t.transform.rotation.w = 1.0
        t.transform.translation.x = float(sec)
        return t

    for cache, kept in ((20.0, False), (60.0, True)):
        buf = tf_buffer(cache, debug=False)
        assert isinstance(buf, Buffer)
        buf.set_transform(at(1), 'test')
        buf.set_transform(at(30), 'test')
        assert bool(buf.can_transform('odom', 'base', rospy.Time(5))) is kept, cache
