"""Scans with no return over a mapped room, through the live node's conversion and the filter.

slam_gmapping hands GMapping every reading; GMapping's ScanMatcher (computeActiveArea,
registerScan) skips a reading beyond maxRange (inf included) and a reading below range_min is
given to it as range_max, which the default maxRange (range_max - 0.01) puts beyond too. So a
scan of nothing (a tipped robot, a lidar facing the sky) changes no cell; ``clear_no_return``
(ours) makes no-return beams clear up to maxUrange instead.
"""
import numpy as np
from omni_slam_room import ray_cast
from sensor_msgs.msg import LaserScan

from omni_slam.conversions import scan_to_arrays
from omni_slam.filter.rbpf import GridSlamProcessor
from omni_slam.params import GMappingParams

RANGE_MIN, RANGE_MAX = 0.12, 5.0   # [m] the simulated lidar's
ANGLES = np.radians(np.arange(-180, 180, 1.0))
POSES = [(0.0, 0.0, 0.0), (0.5, 0.2, 0.4), (1.0, -0.5, 1.2), (-1.0, 1.0, -0.8)]


def scan_msg(ranges) -> LaserScan:
    msg = LaserScan()
    msg.angle_min, msg.angle_increment = float(ANGLES[0]), float(ANGLES[1] - ANGLES[0])
    msg.angle_max = float(ANGLES[-1])
    msg.range_min, msg.range_max = RANGE_MIN, RANGE_MAX
    msg.ranges = [float(r) for r in ranges]
    return msg


def mapped_room(**kw) -> GridSlamProcessor:
    """The room of omni_slam_room mapped from POSES (exact odometry, every scan an update)."""
    params = GMappingParams.flat(particles=4, xmin=-5, ymin=-5, xmax=7, ymax=5,
                                 temporalUpdate=0.0, llsamplerange=0.0, lasamplerange=0.0,
                                 trace_free=True, **kw)
    params = params.resolve_ranges(RANGE_MAX)   # as the node does on its first scan
    gsp = GridSlamProcessor(params.filter, ANGLES, np.random.default_rng(0))
    for k, pose in enumerate(POSES):
        _, ranges = scan_to_arrays(scan_msg(ray_cast(pose, ANGLES, max_range=RANGE_MAX)))
        assert gsp.process(np.array(pose), ranges, float(k))
    return gsp


def feed(gsp: GridSlamProcessor, raw_ranges) -> None:
    """One scan from the last pose (no motion), converted as the node converts it."""
    _, ranges = scan_to_arrays(scan_msg(raw_ranges))
    assert gsp.process(np.array(POSES[-1]), ranges, float(len(POSES) + gsp.count))


def counts(gsp: GridSlamProcessor):
    grid = gsp.best_map()
    return grid.hits.copy(), grid.visits.copy(), gsp.maps.pool.copy(), gsp.maps.tables.copy()


def test_scans_of_nothing_leave_the_map_unchanged():
    gsp = mapped_room()
    hits, visits, pool, tables = counts(gsp)
    assert hits.sum() > 500 and np.count_nonzero(visits) > 2000   # the room is mapped
    n = len(ANGLES)
    for k, raw in enumerate((np.full(n, np.inf),     # no return
                             np.full(n, RANGE_MAX),  # at range_max (> maxRange = range_max - 0.01)
                             np.full(n, 7.0),        # above range_max
                             np.full(n, 0.05),       # below range_min
                             np.full(n, np.nan))):
        feed(gsp, raw)
        h2, v2, p2, t2 = counts(gsp)
        assert gsp.count == len(POSES) + k + 1   # an update, registered in the trajectory
        assert (int(h2.sum()), int(v2.sum())) == (int(hits.sum()), int(visits.sum()))
        np.testing.assert_array_equal(h2, hits)
        np.testing.assert_array_equal(v2, visits)
        np.testing.assert_array_equal(p2, pool)   # the particles' maps: no cell touched
        np.testing.assert_array_equal(t2, tables)


def test_clear_no_return_marks_free_cells_to_max_urange():
    gsp = mapped_room(clear_no_return=True)
    hits, visits, _, _ = counts(gsp)
    feed(gsp, np.full(len(ANGLES), np.inf))
    h2, v2, _, _ = counts(gsp)
    np.testing.assert_array_equal(h2, hits)   # no endpoints
    grid = gsp.best_map()
    gx = grid.xmin + (np.arange(grid.nx) + 0.5) * grid.delta
    gy = grid.ymin + (np.arange(grid.ny) + 0.5) * grid.delta
    dist = np.hypot(gx[None, :] - POSES[-1][0], gy[:, None] - POSES[-1][1])
    more = v2 - visits
    max_urange = gsp.params.maxUrange
    assert max_urange == RANGE_MAX - 0.01
    assert np.all(more >= 0)
    assert np.all(more[dist < 1.0] >= 1)      # 1 degree beams: every cell within 1 m is crossed
    assert more[dist > max_urange + grid.delta].sum() == 0
