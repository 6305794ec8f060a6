"""Frontier exploration core: frontiers, gain, path costs and goals on ASCII grids (the loop,
the region and the node: test_navigation_explore_loop.py, _region.py, _node.py)."""
import math

import numpy as np
import pytest
from explore_worlds import RES, corridor, costmap_of, occupancy

from omni_navigation.costmap.costs import (
    FREE_SPACE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    costs_from_published,
    occupancy_from_costs,
)
from omni_navigation.explore import classify, find_frontiers, map_grid
from omni_navigation.explore.frontiers import frontier_mask, split
from omni_navigation.explore.gain import visible_unknown_area
from omni_navigation.explore.selection import (
    PathSearch,
    assign_gains,
    assign_goals,
    path_costs,
    price,
)
from omni_navigation.planner import GlobalPlannerParams


def ascii_frontiers(grid, mask):
    sym = {FREE_SPACE: ".", LETHAL_OBSTACLE: "#", NO_INFORMATION: "?"}
    rows = [["F" if mask[y, x] else sym.get(int(grid.data[y, x]), "+")
             for x in range(grid.size_x)] for y in range(grid.size_y)]
    return "\n".join("".join(r) for r in rows[::-1])


# --- frontiers --------------------------------------------------------------------------
def test_map_grid_classes():
    occ = np.array([[-1, 0, 24, 25, 64, 65, 100]], dtype=np.int8)
    c = classify(map_grid(occ, RES, 0.0, 0.0), min_pocket=1)
    assert c.unknown.tolist() == [[True, False, False, False, False, False, False]]
    assert c.free.tolist() == [[False, True, True, False, False, False, False]]
    assert c.occupied.tolist() == [[False, False, False, True, True, True, True]]


def test_frontier_cells_are_free_cells_next_to_unknown():
    rows = ["##########",
            "#........?",
            "#........?",
            "#....#####",
            "##########"]
    grid = map_grid(occupancy(rows), RES, 0.0, 0.0)
    classes = classify(grid, min_pocket=1)
    mask = frontier_mask(classes)
    want = np.zeros_like(mask)
    want[2:4, 8] = True  # the two free cells left of the unknown column (rows 2-3 from below)
    assert np.array_equal(mask, want), ascii_frontiers(grid, mask)
    labels, fronts = find_frontiers(grid, classes)
    assert len(fronts) == 1 and fronts[0].size == pytest.approx(2 * RES)
    assert np.allclose(fronts[0].centroid, [8.5 * RES, 3.0 * RES])
    assert labels.max() == 1


def test_small_unknown_pockets_are_not_frontiers():
    rows = ["#########",
            "#.......#",
            "#..??...#",
            "#..??...#",
            "#.......#",
            "#########"]
    grid = map_grid(occupancy(rows), RES, 0.0, 0.0)
    assert not frontier_mask(classify(grid, min_pocket=5)).any()
    assert frontier_mask(classify(grid, min_pocket=4)).sum() == 8  # the ring around the hole


def test_long_frontiers_are_cut_along_their_axis():
    cells = np.stack([np.arange(100), np.full(100, 7)], axis=1)[::-1]
    pieces = split(cells, 40)
    assert sorted(len(p) for p in pieces) == [33, 33, 34]
    spans = sorted((p[:, 0].min(), p[:, 0].max()) for p in pieces)
    assert spans[0][0] == 0 and spans[-1][1] == 99  # contiguous pieces, end to end
    assert all(b[0] == a[1] + 1 for a, b in zip(spans, spans[1:], strict=False))
    assert all(p[:, 0].max() - p[:, 0].min() + 1 == len(p) for p in pieces)
    assert split(cells, 100)[0] is cells and split(cells, None)[0] is cells


# --- information gain ---------------------------------------------------------------------
def brute_force_visible(unknown, blocked, point, range_cells):
    """Unknown cells whose centre is within range and seen along a finely sampled segment."""
    h, w = unknown.shape
    total = 0
    for y in range(h):
        for x in range(w):
            cx, cy = x + 0.5, y + 0.5
            d = math.hypot(cx - point[0], cy - point[1])
            if d > range_cells or not unknown[y, x]:
                continue
            t = np.linspace(0.0, 1.0, max(2, int(d * 4)))[:-1]
            xs = np.floor(point[0] + t * (cx - point[0])).astype(int)
            ys = np.floor(point[1] + t * (cy - point[1])).astype(int)
            total += not blocked[ys, xs].any()
    return total


def test_gain_of_open_unknown_is_the_disc_area():
    unknown = np.ones((101, 101), dtype=bool)
    blocked = np.zeros_like(unknown)
    area = visible_unknown_area(unknown, blocked, np.array([[50.5, 50.5]]), 40.0, n_rays=180)
    assert area[0] == pytest.approx(math.pi * 40.0 ** 2, rel=0.01)


def test_gain_against_brute_force_with_walls():
    rng = np.random.default_rng(3)
    unknown = rng.random((60, 60)) < 0.5
    blocked = np.zeros_like(unknown)
    blocked[10:50, 40] = True  # a wall east of the point
    blocked[45, 5:30] = True  # and one north
    pt = (25.5, 25.5)
    area = visible_unknown_area(unknown, blocked, np.array([pt]), 30.0, n_rays=360, step=0.5)
    want = brute_force_visible(unknown, blocked, pt, 30.0)
    assert area[0] == pytest.approx(want, rel=0.05)


# --- path costs and goals -----------------------------------------------------------------
def test_path_costs_in_free_space_are_octile_distances():
    occ = np.zeros((30, 40), dtype=np.int8)
    cm = costmap_of(occ)
    paths = path_costs(cm, (0.5 * RES, 0.5 * RES), GlobalPlannerParams())
    dx, dy = np.meshgrid(np.arange(40), np.arange(30))
    octile = (np.maximum(dx, dy) + (math.sqrt(2) - 1) * np.minimum(dx, dy)) * RES
    assert np.allclose(paths.g, octile)
    assert paths.length_to(30.5 * RES, 10.5 * RES) == pytest.approx(octile[10, 30])


def test_path_costs_go_round_walls_and_never_through_unknown():
    rows = ["..........",
            "..........",
            "######....",
            "......??..",
            ".........."]
    start = (0.5 * RES, 4.5 * RES)  # the top-left cell
    g = path_costs(costmap_of(occupancy(rows)), start, GlobalPlannerParams()).g
    through = path_costs(costmap_of(occupancy([r.replace("?", ".") for r in rows])), start,
                         GlobalPlannerParams()).g
    assert np.isinf(g[1, 6:8]).all()  # unknown cells are not entered
    assert np.isfinite(g[0, 0]) and g[0, 0] > through[0, 0] + RES  # a longer way round
    assert np.allclose(g[3:], through[3:])  # above the wall nothing changes


def test_goal_stands_back_from_the_frontier_in_front_of_its_middle():
    occ = corridor()
    grid = map_grid(occ, RES, 0.0, 0.0)
    classes = classify(grid)
    labels, fronts = find_frontiers(grid, classes)
    assert len(fronts) == 1
    cm = costmap_of(occ)
    paths = PathSearch(cm, (0.5, 0.6), GlobalPlannerParams())
    assign_goals(fronts, labels, grid, classes, paths, clearance=0.25)
    f = fronts[0]
    assert f.goal is not None
    frontier_x = 39.5 * RES  # centres of the frontier cells
    assert frontier_x - 0.25 - 2 * RES <= f.goal[0] <= frontier_x - 0.25 + RES, f.goal
    assert abs(f.goal[1] - f.centroid[1]) <= RES  # in front of its middle
    assign_gains(fronts, grid, classes, sensor_range=1.0)
    assert 0.3 < f.gain < math.pi / 2  # unknown half-disc, less what the walls hide
    price(fronts, paths, potential_scale=3.0, gain_scale=0.3)
    straight = np.hypot(f.goal[0] - 0.5, f.goal[1] - 0.6)
    assert straight - RES <= f.path_cost <= 1.1 * straight  # the length of the path
    assert f.cost == pytest.approx(3.0 * f.path_cost - 0.3 * f.gain)


def test_frontier_seen_through_a_gap_too_narrow_is_unreachable():
    rows = ["##########################",
            "#...........#........????#",
            "#...........#........????#",
            "#....................????#",  # a one-cell gap in the wall at x = 12...
            "#...........#........????#",
            "##########################"]
    occ = occupancy(rows)
    grid = map_grid(occ, RES, 0.0, 0.0)
    classes = classify(grid, min_pocket=1)
    labels, fronts = find_frontiers(grid, classes)
    assert len(fronts) == 1 and fronts[0].cells[:, 0].min() == 20
    cm = costmap_of(occ)
    cm.data[2, 12] = 253  # ... too narrow once inflated
    paths = PathSearch(cm, (1.5 * RES, 2.5 * RES), GlobalPlannerParams())
    assign_goals(fronts, labels, grid, classes, paths, clearance=0.0)
    assert fronts[0].goal is None
    cm.data[2, 12] = 200  # wide enough after all
    paths = PathSearch(cm, (1.5 * RES, 2.5 * RES), GlobalPlannerParams())
    assign_goals(fronts, labels, grid, classes, paths, clearance=0.0)
    assert fronts[0].goal is not None and fronts[0].goal[0] > 14 * RES


def test_published_costs_read_back():
    v = np.arange(-1, 101)
    assert np.array_equal(occupancy_from_costs(costs_from_published(v)), v)
    c = np.arange(256)
    back = costs_from_published(occupancy_from_costs(c)).astype(int)
    assert np.all((c - back >= 0) & (c - back <= 2)) and back[253:].tolist() == [253, 254, 255]
