"""The kept map (omni_slam.filter.grid.TrajectoryMap) against tracing every scan afresh
(CountGrid.add_scan into an empty grid, what best_map does), over random trajectories whose
poses move a little (the smoothing), a lot (a loop closed), scans left out (another particle)
and new scans."""
import numpy as np

from omni_slam.filter.grid import CountGrid, TrajectoryMap, extent_geometry

GEOMETRY = extent_geometry(-6.0, -5.0, 6.0, 5.0, 0.05)
ARGS = (5.5, 4.5, True)  # maxRange, maxUrange, clear_no_return
THRESH = 0.25


def scans(rng, n: int, beams: int = 90):
    angles = [np.sort(rng.uniform(-np.pi, np.pi, beams)) for _ in range(n)]
    ranges = [rng.uniform(0.2, 6.0, beams) for _ in range(n)]
    for r in ranges:
        r[rng.random(beams) < 0.1] = np.inf
        r[rng.random(beams) < 0.05] = 0.0
    return angles, ranges


def fresh(readings, poses, angles, ranges) -> CountGrid:
    grid = CountGrid(*GEOMETRY)
    for k, pose in zip(readings, poses, strict=True):
        grid.add_scan(pose, angles[k], ranges[k], *ARGS)
    return grid


def check(kept: TrajectoryMap, readings, poses, angles, ranges) -> np.ndarray:
    data = kept.update(GEOMETRY, readings, poses, lambda k: angles[k], lambda k: ranges[k])
    want = fresh(readings, poses, angles, ranges)
    np.testing.assert_array_equal(kept.grid.hits, want.hits)
    np.testing.assert_array_equal(kept.grid.visits, want.visits)
    np.testing.assert_array_equal(data, want.to_ternary(THRESH))
    return data


def test_kept_map_equals_tracing_every_scan_afresh():
    rng = np.random.default_rng(3)
    angles, ranges = scans(rng, 60)
    poses = np.c_[rng.uniform(-4, 4, (60, 2)), rng.uniform(-np.pi, np.pi, 60)]
    kept = TrajectoryMap(*ARGS, THRESH)
    readings = np.arange(20)
    check(kept, readings, poses[readings], angles, ranges)
    assert kept.traced == 20
    for step in range(8):
        readings = np.arange(20 + 5 * step)
        p = poses[readings].copy()
        p += rng.normal(0.0, 1e-7, p.shape)  # smoothing: tiny moves everywhere
        p[-3:] += rng.normal(0.0, 0.03, (3, 3))  # the recent ones more
        check(kept, readings, p, angles, ranges)
        assert kept.traced < len(readings)  # most scans were left alone
    p = poses[readings] + rng.normal(0.0, 0.2, (len(readings), 3))  # a loop closed
    check(kept, readings, p, angles, ranges)
    drop = np.r_[readings[:10], readings[15:]]  # a particle without 10..14, and new ones
    check(kept, np.r_[drop, 57, 58], np.r_[p[drop], poses[[57, 58]]], angles, ranges)


def test_kept_map_unchanged_when_nothing_moved_and_new_geometry_starts_again():
    rng = np.random.default_rng(4)
    angles, ranges = scans(rng, 10)
    poses = np.c_[rng.uniform(-3, 3, (10, 2)), rng.uniform(-np.pi, np.pi, 10)]
    kept = TrajectoryMap(*ARGS, THRESH)
    first = check(kept, np.arange(10), poses, angles, ranges).copy()
    again = check(kept, np.arange(10), poses, angles, ranges)
    assert kept.traced == 0
    np.testing.assert_array_equal(first, again)
    bigger = extent_geometry(-8.0, -5.0, 6.0, 7.0, 0.05)
    data = kept.update(bigger, np.arange(10), poses, lambda k: angles[k], lambda k: ranges[k])
    want = CountGrid(*bigger)
    for k in range(10):
        want.add_scan(poses[k], angles[k], ranges[k], *ARGS)
    np.testing.assert_array_equal(data, want.to_ternary(THRESH))


def test_ternary_matches_occupancy_thresholds():
    rng = np.random.default_rng(5)
    grid = CountGrid(*extent_geometry(0.0, 0.0, 1.0, 1.0, 0.05))
    grid.visits[:] = rng.integers(0, 4, grid.visits.shape)
    grid.hits[:] = np.minimum(rng.integers(0, 4, grid.hits.shape), grid.visits)
    occ = grid.occupancy()
    want = np.where(occ < 0, -1, np.where(occ > THRESH, 100, 0))
    np.testing.assert_array_equal(grid.to_ternary(THRESH), want)


def test_pipeline_map_data_equals_the_best_map_afresh_at_every_update():
    """SlamPipeline.map_data (kept, loop closure's smoothing on) against
    best_map().to_ternary() after each filter update of a drive round the test room."""
    from omni_slam_room import ray_cast
    from test_omni_slam_rbpf import ANGLES, drifting_odometry, loop_path, room_params

    from omni_slam.pipeline import SlamPipeline
    rng = np.random.default_rng(2)
    truth = loop_path(60)
    wheel = drifting_odometry(truth, rng)
    params = room_params(particles=4, linearUpdate=0.3, angularUpdate=0.3,
                         loop_closure=True).resolve_ranges(8.0)
    slam = SlamPipeline(params, ANGLES, np.random.default_rng(0))
    checked = 0
    for k, (t, o) in enumerate(zip(truth, wheel, strict=True)):
        if slam.process(o, ray_cast(t, ANGLES, 0.01, rng), float(k)).updated:
            data, origin = slam.map_data()
            grid = slam.best_map()
            assert origin == (grid.xmin, grid.ymin)
            np.testing.assert_array_equal(data, grid.to_ternary(params.node.occ_thresh))
            checked += 1
    assert checked > 10
