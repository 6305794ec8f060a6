"""Incremental static maps in the costmap: a map_msgs/OccupancyGridUpdate window, or a whole map
of the current geometry, re-reads and re-inflates only the window, and gives the costmap that
the whole new map read from scratch gives, cell for cell."""
import numpy as np
import pytest

from omni_common.grid_diff import changed_window
from omni_navigation.costmap import LETHAL_OBSTACLE, NO_INFORMATION, Observation, build_costmap
from omni_navigation.costmap.costs import costs_from_occupancy

RES = 0.05  # [m]
RADIUS = 0.3  # [m] inflation radius: 6 cells
RC = 6  # [cells] cell_inflation_radius = ceil(RADIUS / RES)
OCTAGON = [[0.16, 0.11], [0.11, 0.16], [-0.11, 0.16], [-0.16, 0.11], [-0.16, -0.11],
           [-0.11, -0.16], [0.11, -0.16], [0.16, -0.11]]


def ascii_grid(data):
    sym = {0: ".", 253: "i", 254: "#", 255: "?"}
    return "\n".join("".join(sym.get(int(v), "+") for v in row) for row in data[::-1])


def global_costmap():
    """The omni profile's global costmap, scaled down: static, obstacle, inflation layers."""
    return build_costmap({
        "footprint": OCTAGON, "footprint_padding": 0.0, "track_unknown_space": True,
        "plugins": [{"name": "static", "type": "costmap_2d::StaticLayer"},
                    {"name": "obst", "type": "costmap_2d::ObstacleLayer"},
                    {"name": "infl", "type": "costmap_2d::InflationLayer"}],
        "static": {"subscribe_to_updates": True},
        "obst": {"observation_sources": "s", "s": {"data_type": "LaserScan"}},
        "infl": {"inflation_radius": RADIUS, "cost_scaling_factor": 5.0}})[1]


def maze(rng, h, w):
    """A SLAM-like map: unknown outside, free inside, random wall segments."""
    occ = np.full((h, w), -1, dtype=np.int8)
    occ[4:h - 4, 4:w - 4] = 0
    for _ in range(h * w // 400):
        y, x = rng.integers(4, h - 4), rng.integers(4, w - 4)
        if rng.random() < 0.5:
            occ[y, x:x + rng.integers(3, 15)] = 100
        else:
            occ[y:y + rng.integers(3, 15), x] = 100
    return occ


def changed(occ, rng, x0, y0, x1, y1):
    """``occ`` with the window [x0, x1) x [y0, y1) drawn anew (walls moved, cells revealed)."""
    out = occ.copy()
    out[y0:y1, x0:x1] = maze(rng, y1 - y0 + 8, x1 - x0 + 8)[4:-4, 4:-4]
    out[y0:y1, [x0, x1 - 1]] = 50  # a value maze() never draws: the window's border differs
    out[[y0, y1 - 1], x0:x1] = 50
    return out


def costmap_of(occ, observe=False, robot=(1.0, 1.0, 0.0)):
    lc = global_costmap()
    lc.layer("static").set_map(occ, RES, -1.0, -2.0)
    if observe:
        see(lc)
    lc.update_map(*robot)
    return lc


def centre(window):
    """The robot's pose at the centre of a cell window: its footprint (cleared by the obstacle
    layer at every update) inside it, so the bounds are the window's."""
    x0, y0, x1, y1 = window
    return (-1.0 + (x0 + x1) / 2 * RES, -2.0 + (y0 + y1) / 2 * RES, 0.0)


def see(lc):
    """One scan hitting (2.0, 0.5) from (1.0, 0.5): the obstacle layer's own cells."""
    lc.layer("obst").add_observation("s", Observation(
        (1.0, 0.5), np.array([[2.0, 0.5]]), obstacle_range=2.5, raytrace_range=3.0,
        marking=True, clearing=True), now=0.0)


def assert_same(got, want):
    bad = np.argwhere(got != want)
    if bad.size:
        (y0, x0), (y1, x1) = bad.min(axis=0), bad.max(axis=0) + 1
        pytest.fail(f"{len(bad)} cells differ in rows {y0}..{y1 - 1}, columns {x0}..{x1 - 1}\n"
                    f"got:\n{ascii_grid(got[y0:y1, x0:x1])}\nwant:\n"
                    f"{ascii_grid(want[y0:y1, x0:x1])}")


def test_changed_window_bounds_every_difference():
    rng = np.random.default_rng(1)
    a = maze(rng, 60, 90)
    assert changed_window(a, a.copy()) is None
    b = changed(a, rng, 20, 10, 45, 30)
    assert changed_window(a, b) == (20, 10, 45, 30)
    c = a.copy()
    c[59, 0] = 50  # one corner cell
    assert changed_window(a, c) == (0, 59, 1, 60)
    with pytest.raises(ValueError, match="shapes"):
        changed_window(a, a[:-1])


@pytest.mark.parametrize("window", [(20, 10, 45, 30), (0, 0, 12, 9), (70, 45, 90, 60)])
def test_window_update_equals_full_map(window):
    """The static layer after an update window holds the costs of the whole new map; the
    costmap after the update equals the costmap computed from scratch on the new map, and its
    update window is the window widened by the inflation radius (clipped to the map)."""
    rng = np.random.default_rng(7)
    old = maze(rng, 60, 90)
    new = changed(old, rng, *window)
    x0, y0, x1, y1 = changed_window(old, new)
    assert (x0, y0, x1, y1) == window
    for observe in (True, False):  # a scan's bounds (+-3 m around the lidar) cover the map
        robot = (1.0, 1.0, 0.0) if observe else centre(window)
        lc = costmap_of(old, observe, robot)
        lc.layer("static").update_region(x0, y0, new[y0:y1, x0:x1])
        lc.update_map(*robot)
        np.testing.assert_array_equal(lc.layer("static").map.data, costs_from_occupancy(new))
        assert_same(lc.master.data, costmap_of(new, observe, robot).master.data)
    assert lc.last_bounds == (max(0, x0 - RC), max(0, y0 - RC), min(90, x1 + RC),
                              min(60, y1 + RC))


def test_whole_map_of_same_geometry_only_changes_its_window():
    """A whole new map of the current size and origin: only the cells that differ are read
    (the bounds as a window update's), the costmap equals the one from scratch; the same map
    again changes nothing; the obstacle layer keeps its grid (no resize, as costmap_2d)."""
    rng = np.random.default_rng(3)
    old = maze(rng, 60, 90)
    new = changed(old, rng, 30, 20, 50, 35)
    robot = centre((30, 20, 50, 35))
    lc = costmap_of(old, robot=robot)
    assert lc.layer("static").set_map(new, RES, -1.0, -2.0) == "window"
    lc.update_map(*robot)
    assert lc.last_bounds == (30 - RC, 20 - RC, 50 + RC, 35 + RC)
    assert_same(lc.master.data, costmap_of(new, robot=robot).master.data)
    lc = costmap_of(old, observe=True)
    obstacle_grid = lc.layer("obst").grid
    assert lc.master.cost_at(2.0, 0.5) == LETHAL_OBSTACLE
    assert lc.layer("static").set_map(new, RES, -1.0, -2.0) == "window"
    lc.update_map(1.0, 1.0, 0.0)
    assert lc.layer("obst").grid is obstacle_grid
    assert_same(lc.master.data, costmap_of(new, observe=True).master.data)
    lc.update_map(1.0, 1.0, 0.0)
    before, idle = lc.master.data.copy(), lc.last_bounds  # the obstacle layer's own bounds
    assert lc.layer("static").set_map(new.copy(), RES, -1.0, -2.0) == "none"
    lc.update_map(1.0, 1.0, 0.0)
    assert lc.last_bounds == idle
    np.testing.assert_array_equal(lc.master.data, before)


def test_same_map_marks_nothing_and_costmap_2d_way_marks_everything():
    rng = np.random.default_rng(5)
    occ = maze(rng, 40, 50)
    _, lc = build_costmap({"robot_radius": 0.1, "footprint_padding": 0.0,
                           "track_unknown_space": True, "inflation_radius": RADIUS,
                           "plugins": [{"name": "static", "type": "costmap_2d::StaticLayer"},
                                       {"name": "infl", "type": "costmap_2d::InflationLayer"}]})
    static = lc.layer("static")
    assert static.set_map(occ, RES, 0.0, 0.0) == "resized"
    lc.update_map(0, 0, 0)
    assert lc.last_bounds == (0, 0, 50, 40)
    assert static.set_map(occ.copy(), RES, 0.0, 0.0) == "none"
    lc.update_map(0, 0, 0)
    assert lc.last_bounds == (0, 0, 0, 0)
    assert static.set_map(occ.copy(), RES, 0.0, 0.0, incremental=False) == "whole"
    lc.update_map(0, 0, 0)
    assert lc.last_bounds == (0, 0, 50, 40)
    # an update equal to what the layer holds (the whole map of that time came first)
    static.update_region(10, 10, occ[10:20, 10:30].copy())
    lc.update_map(0, 0, 0)
    assert lc.last_bounds == (0, 0, 0, 0)
    # two updates before one costmap cycle: the bounds hold both windows
    a, b = occ[2:5, 3:6].copy(), occ[30:33, 40:44].copy()
    a[:] = 100
    b[:] = -1
    static.update_region(3, 2, a)
    static.update_region(40, 30, b)
    lc.update_map(0, 0, 0)
    assert lc.last_bounds == (0, 0, 44 + RC, 33 + RC)
    assert (lc.master.data[30:33, 40:44] == NO_INFORMATION).all()


def test_map_after_clear_area_is_read_whole_again():
    """clear_costmap_recovery forgets map cells; the next map (the same one) restores them,
    as costmap_2d's incomingMap."""
    rng = np.random.default_rng(9)
    occ = maze(rng, 40, 50)
    lc = costmap_of(occ)
    lc.layer("static").clear_area(0.0, -1.0, 0.5)
    lc.update_map(1.0, 1.0, 0.0)
    assert (lc.layer("static").map.data == NO_INFORMATION).mean() > 0.9
    assert lc.layer("static").set_map(occ.copy(), RES, -1.0, -2.0) == "whole"
    lc.update_map(1.0, 1.0, 0.0)
    assert_same(lc.master.data, costmap_of(occ).master.data)
