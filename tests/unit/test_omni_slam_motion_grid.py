"""Motion model statistics, ray tracing against brute force, endpoint tiles and copy-on-write."""
import numpy as np
import pytest

from omni_common.se2 import compose, relative
from omni_slam.filter.grid import CountGrid
from omni_slam.filter.motion import MotionModel
from omni_slam.filter.tiles import TileMaps


def test_motion_noise_std_formula():
    m = MotionModel(srr=0.1, srt=0.2, str=0.3, stt=0.4)
    std = m.noise_std(np.array([0.3, -0.4, 0.5]))
    sxy = 0.03
    np.testing.assert_allclose(std, [0.1 * 0.3 + 0.3 * 0.5 + sxy * 0.4,
                                     0.1 * 0.4 + 0.3 * 0.5 + sxy * 0.3,
                                     0.4 * 0.5 + 0.2 * 0.5])


def test_motion_samples_have_the_model_mean_and_spread():
    m = MotionModel()
    old, new = np.array([1.0, 2.0, 0.3]), np.array([1.5, 2.2, 0.5])
    start = np.tile([0.0, -1.0, 1.0], (40000, 1))
    out = m.sample(start, old, new, np.random.default_rng(5))
    body = relative(start, out)  # the noisy increment each particle took
    delta = relative(old, new)
    np.testing.assert_allclose(body.mean(axis=0), delta, atol=3e-3)
    np.testing.assert_allclose(body.std(axis=0), m.noise_std(delta), rtol=0.03)
    np.testing.assert_allclose(m.predict(start[:1], old, new)[0], compose(start[0], delta))


def test_motion_without_motion_adds_no_noise_and_is_seeded():
    m = MotionModel()
    p = np.array([[1.0, 1.0, 0.5]] * 3)
    np.testing.assert_allclose(m.sample(p, [2, 2, 0], [2, 2, 0], np.random.default_rng(1)), p)
    a = m.sample(p, [2, 2, 0], [3, 2, 0.4], np.random.default_rng(7))
    b = m.sample(p, [2, 2, 0], [3, 2, 0.4], np.random.default_rng(7))
    np.testing.assert_array_equal(a, b)


def brute_force_ray(grid: CountGrid, pose, angle, r):
    """Cells crossed by a ray, by dense sampling (reference for Bresenham's cells)."""
    t = np.linspace(0.0, r, 20000)
    ix, iy = grid.world_to_cell(pose[0] + t * np.cos(angle), pose[1] + t * np.sin(angle))
    return set(zip(ix.tolist(), iy.tolist(), strict=True))


def test_ray_tracing_marks_free_cells_and_the_hit():
    # one beam along +x from the centre of cell (2, 1), hitting at 0.5 m: ASCII picture
    # row y=1:  . . F F F F F F F F F F H   (F visited, H hit)
    grid = CountGrid(0.0, 0.0, 16, 3, 0.05)
    grid.add_scan((0.125, 0.075, 0.0), np.array([0.0]), np.array([0.5]), 4.0, 3.0)
    expected_visits = np.zeros((3, 16), int)
    expected_visits[1, 2:13] = 1
    expected_hits = np.zeros((3, 16), int)
    expected_hits[1, 12] = 1
    np.testing.assert_array_equal(grid.visits, expected_visits, err_msg=str(grid.visits))
    np.testing.assert_array_equal(grid.hits, expected_hits)
    assert grid.to_ternary()[1].tolist() == [-1, -1] + [0] * 10 + [100] + [-1] * 3


def test_bresenham_cells_follow_the_ray():
    grid = CountGrid(-2.0, -2.0, 80, 80, 0.05)
    rng = np.random.default_rng(2)
    for _ in range(20):
        pose = np.array([*rng.uniform(-0.5, 0.5, 2), 0.0])
        a, r = rng.uniform(-np.pi, np.pi), rng.uniform(0.3, 1.4)
        g = CountGrid(-2.0, -2.0, 80, 80, 0.05)
        g.add_scan(pose, np.array([a]), np.array([r]), 4.0, 3.0)
        marked = {(int(x), int(y)) for y, x in zip(*np.nonzero(g.visits), strict=True)}
        exact = brute_force_ray(grid, pose, a, r)
        assert marked <= exact | {(x + dx, y + dy) for x, y in exact for dx in (-1, 0, 1)
                                  for dy in (-1, 0, 1)}
        (x0, x1), (y0, y1) = grid.world_to_cell([pose[0], pose[0] + r * np.cos(a)],
                                                [pose[1], pose[1] + r * np.sin(a)])
        assert len(marked) == max(abs(x1 - x0), abs(y1 - y0)) + 1  # Bresenham + the hit


def test_no_return_beams_are_dropped_unless_cleared_and_bad_beams_dropped():
    angles = np.zeros(4)
    bad = np.array([np.inf, np.nan, 9.0, 0.0])   # maxRange 8 m, maxUrange 2 m
    grid = CountGrid(-1.0, -1.0, 200, 40, 0.05)
    grid.add_scan((0.0, 0.0, 0.0), angles, bad, 8.0, 2.0)   # GMapping: every one skipped
    assert grid.hits.sum() == 0 and grid.visits.sum() == 0
    grid.add_scan((0.0, 0.0, 0.0), angles, bad, 8.0, 2.0, clear_no_return=True)
    assert grid.hits.sum() == 0
    row = grid.visits[20]
    assert row[20:60].tolist() == [1] * 40 and row[60:].sum() == 0  # 2.0 m of free cells
    for r in (2.5, 8.0):  # maxUrange <= r <= maxRange: cropped, no hit, with or without clearing
        g2 = CountGrid(-1.0, -1.0, 200, 40, 0.05)
        g2.add_scan((0.0, 0.0, 0.0), angles[:1], np.array([r]), 8.0, 2.0)
        np.testing.assert_array_equal(g2.visits, grid.visits)
        assert g2.hits.sum() == 0


def test_occupancy_thresholds():
    grid = CountGrid(0.0, 0.0, 4, 1, 0.1)
    grid.hits[0] = [0, 1, 1, 0]
    grid.visits[0] = [3, 4, 3, 0]
    np.testing.assert_allclose(grid.occupancy()[0], [0.0, 0.25, 1 / 3, -1.0])
    assert grid.to_ternary(0.25)[0].tolist() == [0, 0, 100, -1]


def test_tiles_count_endpoints_like_a_histogram():
    maps = TileMaps(2, -2.0, -2.0, 3.0, 2.0, 0.05, capacity=2)
    rng = np.random.default_rng(4)
    ang = rng.uniform(-np.pi, np.pi, 500)
    r = rng.uniform(0.1, 1.8, 500)
    poses = np.array([[0.2, 0.1, 0.3], [0.0, 0.0, 0.0]])
    maps.register(poses, np.cos(ang), np.sin(ang), r)
    for p in range(2):
        a = poses[p, 2] + ang
        hx, hy = poses[p, 0] + r * np.cos(a), poses[p, 1] + r * np.sin(a)
        xmin, ymin, xmax, ymax = maps.extent  # -2 .. 3 x -2 .. 2, rounded up to whole tiles
        assert (xmin, ymin) == (-2.0, -2.0) and xmax >= 3.0 and ymax >= 2.0
        ref, _, _ = np.histogram2d(hy, hx, bins=[maps.ny, maps.nx],
                                   range=[[ymin, ymax], [xmin, xmax]])
        np.testing.assert_array_equal(maps.counts(p), ref)


def test_resampled_maps_share_tiles_and_copy_on_write():
    maps = TileMaps(3, -2.0, -2.0, 2.0, 2.0, 0.05, capacity=4)
    one = np.array([1.0]), np.array([0.0]), np.array([1.0])
    maps.register(np.zeros((3, 3)), *one)
    used = maps.tiles_in_use()
    maps.resample(np.array([0, 0, 0]))
    assert maps.tiles_in_use() == 1 and used == 3
    assert maps.refcount[maps.tables[0][maps.tables[0] >= 0]].tolist() == [3]
    maps.register(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.pi], [0.0, 0.0, 0.0]]), *one)
    c = [maps.counts(p) for p in range(3)]
    assert c[0].sum() == 2 and c[1].sum() == 2 and c[2].sum() == 2
    np.testing.assert_array_equal(c[0], c[2])
    assert c[1][40, 20] == 1 and c[0][40, 20] == 0  # particle 1's own write, at x = -1 m
    live = maps.tables[maps.tables >= 0]
    np.testing.assert_array_equal(np.bincount(live, minlength=len(maps.refcount)),
                                  maps.refcount)


def test_pool_grows_when_needed():
    maps = TileMaps(1, -50.0, -50.0, 50.0, 50.0, 0.05, capacity=1)
    ang = np.linspace(-np.pi, np.pi, 720, endpoint=False)
    maps.register(np.zeros((1, 3)), np.cos(ang), np.sin(ang), np.full(720, 30.0))
    assert maps.counts(0).sum() == pytest.approx(720)
    assert maps.pool.shape[0] >= maps.tiles_in_use() > 100


@pytest.mark.parametrize("clear_no_return", [False, True])
def test_traced_tiles_count_visits_like_the_count_grid(clear_no_return):
    from omni_slam.filter.scanmatcher import mapping_beams
    rng = np.random.default_rng(8)
    angles = np.radians(np.arange(0, 360, 2.0))
    ranges = rng.uniform(0.2, 2.5, len(angles))
    ranges[::9] = np.inf
    ranges[::13] = np.nan
    pose = np.array([0.37, -0.21, 0.4])
    maps = TileMaps(2, -3.0, -3.0, 3.0, 3.0, 0.05, capacity=1)
    beams, hit = mapping_beams(angles, ranges, 3.0, 2.0, clear_no_return)
    maps.register(np.stack([pose, pose]), beams.cos, beams.sin, beams.ranges, hit, True)
    grid = CountGrid(-3.0, -3.0, 120, 120, 0.05)
    grid.add_scan(pose, angles, ranges, 3.0, 2.0, clear_no_return)
    dense = np.zeros((maps.ny, maps.nx, 4), np.float32)
    t = maps.tables[1]
    for ty, tx in zip(*np.nonzero(t >= 0), strict=True):
        dense[ty * 16:(ty + 1) * 16, tx * 16:(tx + 1) * 16] = maps.pool[t[ty, tx]]
    np.testing.assert_array_equal(dense[:120, :120, 3], grid.visits)
    np.testing.assert_array_equal(dense[:120, :120, 0], grid.hits)
    assert not dense[120:].any() and not dense[:, 120:].any()


def test_tiles_grow_to_cover_a_scan_beyond_the_extent():
    maps = TileMaps(2, -1.0, -1.0, 1.0, 1.0, 0.05, capacity=2)
    a = np.radians(np.arange(0, 360, 5.0))
    r = np.full(len(a), 0.5)
    maps.register(np.zeros((2, 3)), np.cos(a), np.sin(a), r)
    before = maps.counts(0).sum()
    far = np.array([[250.0, -130.0, 0.0], [250.0, -130.0, 0.0]])  # far outside -1 .. 1
    maps.register(far, np.cos(a), np.sin(a), r)
    xmin, ymin, xmax, ymax = maps.extent
    assert xmin <= -1.0 and ymin <= -130.6 and xmax >= 250.6 and ymax >= 1.0
    assert (xmin + 1.0) % 0.8 == pytest.approx(0.0, abs=1e-9)  # grown by whole tiles
    c = maps.counts(1)
    assert c.sum() == before + len(a)  # the old scan kept, the new one registered
    ix, iy = int((0.5 - xmin) / 0.05), int((0.0 - ymin) / 0.05)  # (0.5, 0): old endpoint
    assert c[iy, ix] == 1
    from omni_slam.filter.scanmatcher import ScanMatcher, usable_beams
    beams = usable_beams(a, r, 8.0, 8.0)
    score, _ = ScanMatcher(sigma=0.01).score(maps, 0, far, beams)
    assert score[0] > 0.9 * len(a)  # the matcher reads the grown map
