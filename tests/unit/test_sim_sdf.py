"""omni_sim.sdf_world: SDF parsing (poses against the worlds README table), errors, and the
2-D ground truth (distances and ray casts against brute force and the README clearances)."""
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from omni_sim.sdf_world import (
    Circle,
    Rect,
    SdfError,
    distance_to_walls,
    load_world,
    parse_world,
    rasterize,
    raycast_2d,
    world_footprints,
)

WORLDS = Path(__file__).resolve().parents[2] / 'worlds'

# reference/worlds/README.md, maze.world: link, centre x y z, size (length thickness height), yaw
MAZE_TABLE = """
Wall_26  0.9173 -0.8571 1.25  10   0.15 2.5   0
Wall_27  5.8423  3.8179 1.25  9.5  0.15 2.5   1.5708
Wall_28  0.9173  8.493  1.25  10   0.15 2.5   3.1416
Wall_29 -4.0077  3.8179 1.25  9.5  0.15 2.5  -1.5708
Wall_36 -2.5812  3.4198 1.25  3    0.15 2.5   0
Wall_38 -2.5788  0.7693 1.25  3    0.15 2.5   0
Wall_39 -1.1538  1.5693 1.25  1.75 0.15 2.5   1.5708
Wall_43 -1.1322  6.4499 1.25  4.25 0.15 2.5   1.5708
Wall_45 -3.0725  6.2991 1.25  2    0.15 2.5   0
Wall_47  1.0147  5.6965 1.25  2.5  0.15 2.5  -1.5708
Wall_48  1.6897  4.5215 1.25  1.5  0.15 2.5   0
Wall_50  2.5647  6.8715 1.25  3.25 0.15 2.5   0
Wall_51  4.1147  5.6965 1.25  2.5  0.15 2.5  -1.5708
Wall_53  1.0377  1.3185 1.25  4.5  0.15 2.5   1.5708
Wall_55  2.5877  1.6275 1.25  3.25 0.15 2.5   0
"""
KITCHEN_ROWS = """
Wall_26  4.3738 -2.3951 1.25  4.75 0.15 2.5   1.0472
Wall_27  6.6113 -2.2869 1.25  4.5  0.15 2.5  -1.0472
Wall_10 -0.5663  3.1605 1.25  19   0.15 2.5   3.1416
"""


def _rows(table):
    for line in table.strip().splitlines():
        name, *vals = line.split()
        yield name, np.array([float(v) for v in vals])


@pytest.mark.parametrize('world, table', [('maze.world', MAZE_TABLE),
                                          ('kitchen1.world', KITCHEN_ROWS)],
                         ids=['maze', 'kitchen1'])
def test_wall_poses_match_readme(world, table):
    w = load_world(WORLDS / world)
    for name, (x, y, z, sx, sy, sz, yaw) in _rows(table):
        (c,) = w.find(name)
        assert c.kind == 'box' and c.static
        np.testing.assert_allclose(c.position, [x, y, z], atol=1e-4, err_msg=name)
        np.testing.assert_allclose(c.size, [sx, sy, sz], atol=1e-9, err_msg=name)
        assert abs(np.angle(np.exp(1j * (c.yaw - yaw)))) < 1e-4, name


def test_maze_has_walls_and_ground():
    w = load_world(WORLDS / 'maze.world')
    assert w.name == 'default'
    assert len(w.collisions) == 16
    (plane,) = [c for c in w.collisions if c.kind == 'plane']
    assert plane.size[:3] == (0.0, 0.0, 1.0) and plane.friction == 100.0


def _sdf(model_pose, link_pose, col_pose, geometry='<box><size>1 2 3</size></box>'):
    return f"""<sdf version="1.6"><world name="w"><model name="m"><static>1</static>
      <pose>{model_pose}</pose><link name="l"><pose>{link_pose}</pose>
      <collision name="c"><pose>{col_pose}</pose><geometry>{geometry}</geometry></collision>
      </link></model></world></sdf>"""


def _ref(pose):
    t = np.eye(4)
    t[:3, :3] = Rotation.from_euler('xyz', pose[3:]).as_matrix()   # extrinsic = SDF rpy
    t[:3, 3] = pose[:3]
    return t


def test_pose_composition_model_link_collision():
    rng = np.random.default_rng(3)
    poses = [np.concatenate([rng.uniform(-2, 2, 3), rng.uniform(-1.5, 1.5, 3)])
             for _ in range(3)]
    text = _sdf(*(' '.join(map(str, p)) for p in poses))
    (c,) = parse_world(text).collisions
    np.testing.assert_allclose(c.transform, _ref(poses[0]) @ _ref(poses[1]) @ _ref(poses[2]),
                               atol=1e-12)


def test_nested_model_and_shapes():
    text = """<sdf version="1.7"><world name="w"><model name="a">
      <pose>1 0 0 0 0 1.5707963267948966</pose>
      <model name="b"><pose>1 0 0 0 0 0</pose><link name="l">
      <collision name="cyl"><geometry>
        <cylinder><radius>0.2</radius><length>1</length></cylinder></geometry></collision>
      <collision name="sph"><pose>0 0 1 0 0 0</pose>
        <geometry><sphere><radius>0.3</radius></sphere></geometry></collision>
      </link></model></model></world></sdf>"""
    w = parse_world(text)
    cyl, sph = w.collisions
    assert cyl.model == 'a::b' and cyl.kind == 'cylinder' and cyl.size == (0.2, 1.0)
    np.testing.assert_allclose(cyl.position, [1.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(sph.position, [1.0, 1.0, 1.0], atol=1e-12)
    shapes = world_footprints(w)
    assert all(isinstance(s, Circle) for s in shapes)


@pytest.mark.parametrize('text, words', [
    (_sdf('0 0 0 0 0 0', '0 0 0 0 0 0', '0 0 0 0 0 0',
          '<mesh><uri>model://x/y.dae</uri></mesh>'), ['mesh', 'model://x/y.dae',
                                                       'model[m]/link[l]/collision[c]']),
    (_sdf('0 0 0 0 0 0', '0 0 0 0 0 0', '0 0 0 0 0 0', '<heightmap/>'), ['heightmap']),
    (_sdf('0 0 0 0 0', '0 0 0 0 0 0', '0 0 0 0 0 0'), ['model[m]/pose', '6 finite']),
    (_sdf('0 0 0 0 0 0', '0 0 0 0 0 0', '0 0 0 0 0 0', '<box><size>1 0 1</size></box>'),
     ['positive']),
    ('<sdf><world name="w"><include><uri>model://ground_plane</uri></include></world></sdf>',
     ['include']),
    ('<sdf><world name="w"><model name="m"><link name="l"><pose relative_to="x">0 0 0 0 0 0'
     '</pose></link></model></world></sdf>', ['relative_to']),
    ('<sdf><world', ['not well-formed']),
    ('<robot/>', ['<sdf>']),
])
def test_errors_name_the_element(text, words):
    with pytest.raises(SdfError) as e:
        parse_world(text, 'test.world')
    msg = str(e.value)
    assert msg.startswith('test.world')
    for w in words:
        assert w in msg, msg


def test_unreadable_file(tmp_path):
    with pytest.raises(SdfError, match='cannot read'):
        load_world(tmp_path / 'missing.world')


def test_readme_clearances():
    maze = world_footprints(load_world(WORLDS / 'maze.world'))
    assert len(maze) == 15
    d = distance_to_walls(maze, [[0, 0], [2, 3], [5, 0], [5, 3]])
    np.testing.assert_allclose(d, [0.782, 0.8873, 0.7673, 0.7673], atol=1e-3)
    kitchen = world_footprints(load_world(WORLDS / 'kitchen1.world'))
    d = distance_to_walls(kitchen, [[0, 0], [5, 0], [0, -2.5], [7.5, -3]])
    np.testing.assert_allclose(d, [1.073, 0.5646, 1.0513, 0.1238], atol=1e-3)


def _dense_outline(shapes, n=4000):
    pts = []
    for s in shapes:
        if isinstance(s, Rect):
            c = s.corners()
            for a, b in zip(c, np.roll(c, -1, axis=0), strict=True):
                pts.append(a + np.linspace(0, 1, n)[:, None] * (b - a))
        else:
            t = np.linspace(0, 2 * np.pi, n)
            pts.append(np.c_[s.cx + s.radius * np.cos(t), s.cy + s.radius * np.sin(t)])
    return np.concatenate(pts)


SHAPES = [Rect(0.0, 0.0, 2.0, 0.5, 0.3), Rect(3.0, 1.0, 1.0, 1.0, -0.7), Circle(-2.0, 2.0, 0.4)]


def test_distance_against_dense_sampling():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-4, 5, (200, 2))
    outline = _dense_outline(SHAPES)
    brute = np.min(np.linalg.norm(pts[:, None] - outline[None], axis=-1), axis=1)
    got = distance_to_walls(SHAPES, pts)
    inside = got == 0.0
    np.testing.assert_allclose(got[~inside], brute[~inside], atol=2e-3)
    assert distance_to_walls(SHAPES, [[0.0, 0.0]])[0] == 0.0
    assert distance_to_walls(SHAPES, [[-2.0, 2.1]])[0] == 0.0


def test_raycast_against_marching():
    origin = np.array([-1.0, -2.0])
    angles = np.linspace(-np.pi, np.pi, 73, endpoint=False)
    got = raycast_2d(SHAPES, origin, angles, 8.0)
    steps = np.arange(0.0, 8.0, 1e-3)
    for a, g in zip(angles, got, strict=True):
        pts = origin + steps[:, None] * [np.cos(a), np.sin(a)]
        d = distance_to_walls(SHAPES, pts)
        hit = np.flatnonzero(d <= 0.0)
        want = steps[hit[0]] if len(hit) else np.inf
        if np.isinf(want):
            assert np.isinf(g)
        else:
            assert abs(g - want) < 2e-3, (a, g, want)
    assert np.isfinite(got).sum() > 5


def test_raycast_axis_aligned_closed_form():
    r = Rect(5.0, 0.0, 1.0, 4.0, 0.0)
    got = raycast_2d([r], (0.0, 0.0), [0.0, np.arctan2(1.0, 4.5), np.pi], 10.0)
    np.testing.assert_allclose(got[:2], [4.5, np.hypot(4.5, 1.0)], atol=1e-12)
    assert np.isinf(got[2])
    assert np.isinf(raycast_2d([r], (0.0, 0.0), [0.0], 4.0)[0])


def test_rasterize_draws_the_walls():
    """A 3 x 1 m box on a 0.5 m grid, drawn as ASCII art (row 0 at the bottom)."""
    shapes = [Rect(1.5, 1.0, 3.0, 1.0, 0.0)]
    grid = rasterize(shapes, (-1.1, -0.6), 0.5, 12, 6)       # cell centres off the edges
    art = '\n'.join(''.join('#' if c else '.' for c in row) for row in grid[::-1])
    want = '\n'.join(['............',
                      '..#######...',
                      '..#######...',
                      '..#######...',
                      '............',
                      '............'])
    assert art == want, '\n' + art


def test_rasterize_maze_area():
    shapes = world_footprints(load_world(WORLDS / 'maze.world'))
    res = 0.05
    grid = rasterize(shapes, (-5.0, -2.0), res, 240, 220)
    walls = sum(r.length * r.width for r in shapes)
    # half-cell dilation adds ~ perimeter * res/2 on each side; corners overlap a little
    perimeter = sum(2 * (r.length + r.width) for r in shapes)
    want = walls + perimeter * res / 2.0
    assert abs(grid.sum() * res ** 2 - want) / want < 0.1
    assert not grid[int((0.0 + 2.0) / res), int((0.0 + 5.0) / res)]      # spawn is free
