"""What the explorer's step works out only where it is needed, against the whole-grid
computation it replaces: the path search stopped at the cells asked for (grid_search's
search_targets and Expansion, selection.path_costs with targets) and the wall distance of open
frontiers' goals in a window (Explorer._wall_distance), on random grids; and whole explore
cycles on random warehouse-like maps deciding as with every frontier priced."""
from unittest.mock import patch

import numpy as np
from scipy import ndimage

from omni_navigation.costmap import Costmap2D
from omni_navigation.costmap.costs import FREE_SPACE, LETHAL_OBSTACLE, NO_INFORMATION
from omni_navigation.explore import ExploreParams, Explorer
from omni_navigation.explore import explorer as explorer_module
from omni_navigation.explore.frontiers import Classes
from omni_navigation.explore.selection import assign_goals
from omni_navigation.grid_search import Expansion, extract_path, search, search_targets
from omni_navigation.planner import GlobalPlannerParams

RES = 0.05


def random_costs(rng, h=60, w=80, blocked=0.25):
    return np.where(rng.random((h, w)) < blocked, np.inf, 50.0 + 150.0 * rng.random((h, w)))


def searched_costs(rng):
    """Random costs with a passable start at (40, 30), and the whole search's (g, parent)."""
    cost = random_costs(rng)
    cost[30, 40] = 50.0
    return (cost, *search(cost, (40, 30), None))


def test_search_stopped_at_the_targets_gives_their_costs_and_paths():
    rng = np.random.default_rng(0)
    for _ in range(20):
        cost, g_all, p_all = searched_costs(rng)
        targets = np.stack([rng.integers(0, 80, 15), rng.integers(0, 60, 15)], axis=1)
        g, p = search_targets(cost, (40, 30), targets)
        for x, y in targets:
            i = y * 80 + x
            assert g[i] == g_all[i]  # inf both when unreachable or impassable
            if np.isfinite(g_all[i]):
                np.testing.assert_array_equal(extract_path(p, 80, i), extract_path(p_all, 80, i))


def test_search_stops_early_when_the_targets_are_near():
    cost = np.full((200, 200), 50.0)
    g, _ = search_targets(cost, (100, 100), np.array([[103, 100], [100, 96]]))
    assert 0 < np.count_nonzero(np.isfinite(g)) < 400
    assert g[100 * 200 + 103] == 150.0 and g[96 * 200 + 100] == 200.0


def warehouse_map(rng, n=120):
    """Random shelves (lethal) in a free square, the part beyond a random line unknown, and
    unknown blobs: a frontier map and its costmap (obstacles grown by two cells)."""
    occ = np.zeros((n, n), dtype=bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    for _ in range(14):
        x, y = rng.integers(5, n - 20, 2)
        occ[y:y + rng.integers(2, 5), x:x + rng.integers(5, 20)] = True
    data = np.where(occ, LETHAL_OBSTACLE, FREE_SPACE).astype(np.uint8)
    yy, xx = np.mgrid[:n, :n]
    data[xx + rng.uniform(-0.5, 0.5) * yy > rng.integers(50, 90)] = NO_INFORMATION
    for _ in range(4):
        x, y = rng.integers(5, n - 15, 2)
        data[y:y + 8, x:x + 8] = NO_INFORMATION
    grid = Costmap2D(n, n, RES, -1.0, -2.0, NO_INFORMATION)
    grid.data[:] = data
    cm = Costmap2D(n, n, RES, -1.0, -2.0, NO_INFORMATION)
    grown = ndimage.binary_dilation(data == LETHAL_OBSTACLE, iterations=2)
    cm.data[:] = np.where(grown, 253, data)
    cm.data[data == LETHAL_OBSTACLE] = LETHAL_OBSTACLE
    return grid, cm


def free_pose(rng, grid, cm):
    iy, ix = np.nonzero((grid.data == FREE_SPACE) & (cm.data == FREE_SPACE))
    k = rng.integers(len(iy))
    return np.array([grid.origin_x + (ix[k] + 0.5) * RES, grid.origin_y + (iy[k] + 0.5) * RES,
                     0.3])


class WholeSearch(Explorer):
    """The explorer as before: a path cost for every frontier with a goal, from the search
    over every reachable cell."""

    def _price(self, worth, paths):
        for f in self.frontiers_with_goals:
            f.path_cost = paths.length_to(f.goal[0], f.goal[1])
            f.cost = self.p.potential_scale * f.path_cost - self.p.gain_scale * f.gain

    def plan(self, grid, costmap, pose, now, map_stamp):
        self.frontiers_with_goals = []

        def every_goal(*args, **kwargs):  # the small frontiers' too
            return assign_goals(*args, **{**kwargs, "min_size": 0.0})
        with patch.object(explorer_module, "assign_goals", every_goal):
            return super().plan(grid, costmap, pose, now, map_stamp)

    def _open_space(self, frontiers):
        self.frontiers_with_goals = [f for f in frontiers if f.goal is not None]
        super()._open_space(frontiers)


def frontier_figures(explorer):
    """What the explorer worked out of each frontier (goal and gain only of those not too
    small: a small one is dropped whatever they are)."""
    return [(f.cells.tolist(), f.dropped, f.open) + (
        (None if f.goal is None else f.goal.tolist(), f.gain) if f.dropped != "small" else ())
        for f in explorer.frontiers]


def test_explore_cycles_decide_as_with_every_frontier_priced():
    """Only the frontiers that could score best get a path (the search stops short of the
    rest), and small frontiers no goal or gain: the same decisions, goals and gains as with
    every frontier given a goal and priced; each priced frontier's cost is the same, each
    unpriced one's is worse than the best."""
    rng = np.random.default_rng(7)
    params = ExploreParams(sensor_range=2.0)
    unpriced = small_goals = 0
    for trial in range(10):
        grid, cm = warehouse_map(rng)
        new, old = Explorer(params), WholeSearch(params)
        pose = free_pose(rng, grid, cm)
        for k in range(3):  # a goal, then cycles with an approach on the way
            d_new = new.plan(grid, cm, pose, float(k), float(k))
            d_old = old.plan(grid, cm, pose, float(k), float(k))
            assert (d_new.action, d_new.reason) == (d_old.action, d_old.reason), trial
            if d_new.goal is not None:
                np.testing.assert_array_equal(d_new.goal, d_old.goal)
            assert frontier_figures(new) == frontier_figures(old), trial
            small_goals += sum(f.dropped == "small" and f.goal is not None
                               for f in old.frontiers)
            worth = [(a, b) for a, b in zip(new.frontiers, old.frontiers, strict=True)
                     if a.worth]
            if worth:
                best = min(b.cost for _, b in worth)
                for a, b in worth:
                    if np.isfinite(a.cost):
                        assert (a.path_cost, a.cost) == (b.path_cost, b.cost)
                    else:
                        unpriced += 1
                        assert b.cost > best
            pose = pose + [0.05, 0.02, 0.0]
    assert unpriced > 0 and small_goals > 0  # the bound left some out; small ones came


def test_expansion_in_steps_settles_as_the_whole_search():
    rng = np.random.default_rng(11)
    for _ in range(15):
        cost, g_all, p_all = searched_costs(rng)
        exp = Expansion(cost, (40, 30))
        assert np.array_equal(exp.reachable.ravel(), np.isfinite(g_all))
        for _ in range(4):
            cells = np.stack([rng.integers(0, 80, 5), rng.integers(0, 60, 5)], axis=1)
            exp.settle(cells)
            for x, y in cells:
                i = y * 80 + x
                assert exp.closed[i] == np.isfinite(g_all[i])
            done = exp.closed
            np.testing.assert_array_equal(exp.g[done], g_all[done])
            np.testing.assert_array_equal(exp.parent[done], p_all[done])


def test_expansion_stops_at_the_cells_asked_for():
    cost = np.full((400, 400), 50.0)
    cost[:, 250] = np.inf  # a wall: nothing beyond it is reachable
    exp = Expansion(cost, (100, 100))
    exp.settle(np.array([[103, 100], [300, 100]]))  # the second lies beyond the wall
    assert exp.g[100 * 400 + 103] == 150.0
    assert exp.settled_cells < 100  # not every reachable cell, for the one beyond the wall
    assert not exp.reachable[100, 300] and exp.reachable[399, 0]


def test_wall_distance_in_a_window_decides_as_the_whole_grid_transform():
    rng = np.random.default_rng(3)
    explorer = Explorer(ExploreParams(sensor_range=0.6))
    for _ in range(10):
        occupied = rng.random((70, 90)) < rng.choice([0.0005, 0.002, 0.01])
        grid = Costmap2D(90, 70, RES, 1.0, -1.0)
        explorer.grid = grid
        explorer.classes = Classes(~occupied, occupied, np.zeros_like(occupied))
        whole = (ndimage.distance_transform_edt(~occupied) * RES if occupied.any()
                 else np.zeros(occupied.shape))
        any_wall = bool(occupied.any())
        for _ in range(30):
            ix, iy = rng.integers(0, 90), rng.integers(0, 70)
            xy = (1.0 + (ix + 0.5) * RES, -1.0 + (iy + 0.5) * RES)
            d = explorer._wall_distance(xy, any_wall)
            assert (d > 0.6) == (whole[iy, ix] > 0.6)
            if whole[iy, ix] <= 0.6:
                assert d == whole[iy, ix]
        assert explorer._wall_distance((0.0, 0.0), any_wall) == np.inf  # off the grid


def test_path_costs_with_targets_give_the_targets_lengths():
    rng = np.random.default_rng(5)
    grid, cm = warehouse_map(rng)
    start = free_pose(rng, grid, cm)[:2]
    iy, ix = np.nonzero(cm.data == FREE_SPACE)
    pick = rng.choice(len(iy), 25, replace=False)
    pts = np.stack([-1.0 + (ix[pick] + 0.5) * RES, -2.0 + (iy[pick] + 0.5) * RES], axis=1)
    from omni_navigation.explore.selection import path_costs
    whole = path_costs(cm, start, GlobalPlannerParams())
    part = path_costs(cm, start, GlobalPlannerParams(), pts)
    for x, y in pts:
        assert part.length_to(x, y) == whole.length_to(x, y)


def test_near_unknown_equals_the_distance_transform_below_the_clearance():
    from omni_navigation.explore.selection import near_unknown
    rng = np.random.default_rng(9)
    for clearance in (0.05, 0.12, 0.25, 0.3):
        for _ in range(5):
            unknown = rng.random((50, 60)) < rng.choice([0.002, 0.02, 0.2])
            unknown[rng.integers(50), rng.integers(60)] = True
            want = ndimage.distance_transform_edt(~unknown) * RES < clearance
            iy, ix = np.nonzero(rng.random((50, 60)) < 0.3)
            np.testing.assert_array_equal(near_unknown(unknown, ix, iy, RES, clearance),
                                          want[iy, ix])


def brute_force_gain(unknown, blocked, point, range_cells, n_rays=90, step=1.0):
    """visible_unknown_area's sum, one sample at a time."""
    h, w = unknown.shape
    total = 0.0
    for j in range(n_rays):
        th = j * (2.0 * np.pi / n_rays)
        k = 0
        while (k + 0.5) * step <= range_cells:
            r = (k + 0.5) * step
            ix = int(np.floor(point[0] + np.cos(th) * r))
            iy = int(np.floor(point[1] + np.sin(th) * r))
            if not (0 <= ix < w and 0 <= iy < h) or blocked[iy, ix]:
                break
            total += r * unknown[iy, ix]
            k += 1
    return total * (2.0 * np.pi / n_rays) * step


def test_gain_equals_the_sample_by_sample_sum():
    from omni_navigation.explore.gain import visible_unknown_area
    rng = np.random.default_rng(12)
    unknown = rng.random((60, 70)) < 0.4
    blocked = rng.random((60, 70)) < 0.03
    pts = rng.uniform(-5.0, 75.0, (12, 2))
    got = visible_unknown_area(unknown, blocked, pts, 25.0)
    want = [brute_force_gain(unknown, blocked, p, 25.0) for p in pts]
    assert got.tolist() == want  # half-integer sums: exact
    assert visible_unknown_area(unknown, blocked, np.zeros((0, 2)), 25.0).shape == (0,)


def test_extract_path_follows_the_parents():
    parent = np.array([-1, 0, 1, 1, 3, -1])
    np.testing.assert_array_equal(extract_path(parent, 3, 4), [[0, 0], [1, 0], [0, 1], [1, 1]])
    np.testing.assert_array_equal(extract_path(parent, 3, 5), [[2, 1]])


def test_near_labels_equal_the_distance_transform_within_the_radius():
    from omni_navigation.explore.selection import near_labels
    rng = np.random.default_rng(13)
    for _ in range(20):
        labels = np.zeros((50, 70), dtype=np.int64)
        for k in range(1, rng.integers(2, 8)):
            y, x = rng.integers(0, 50), rng.integers(0, 70)
            labels[y:y + rng.integers(1, 4), x:x + rng.integers(1, 12)] = k
        radius = rng.uniform(1.0, 9.0)
        d, lab = near_labels(labels, radius)
        whole = ndimage.distance_transform_edt(labels == 0)
        near = whole <= radius
        np.testing.assert_array_equal(d[near], whole[near])
        assert (d[~near] > radius).all()
        ly, lx = np.nonzero(labels)
        for y, x in zip(*np.nonzero(near), strict=True):  # the lowest of the nearest labels
            e = (lx - x) ** 2 + (ly - y) ** 2
            assert lab[y, x] == labels[ly[e == e.min()], lx[e == e.min()]].min()


def test_not_cleared_mask_in_windows_equals_the_whole_grid_count():
    from omni_navigation.explore.approaches import ApproachBook, Count, counts_at
    rng = np.random.default_rng(17)
    grid = Costmap2D(90, 70, RES, -1.3, 0.7)
    my, mx = np.mgrid[0:70, 0:90]
    wx, wy = grid.map_to_world(mx, my)
    for _ in range(20):
        book = ApproachBook(2, 0.5, 4.0)
        for _ in range(rng.integers(1, 9)):  # some near the edges or off the grid
            x, y = rng.uniform(-2.0, 4.0), rng.uniform(0.0, 5.0)
            across = tuple(rng.normal(size=2)) if rng.random() < 0.3 else None
            book.failures.append(Count(x, y, rng.uniform(0.1, 1.5), int(rng.integers(1, 4)),
                                       across))
        whole = counts_at(book.failures, wx, wy) >= 2
        np.testing.assert_array_equal(book.not_cleared_mask(grid), whole)
