"""Frontier exploration core: frontiers, gain, path costs and goals on ASCII grids; the whole
loop against a simulated 360-degree sensor in closed, open-sided and unreachable worlds."""
import math

import numpy as np
import pytest
from scipy import ndimage

from omni_navigation.costmap import Costmap2D
from omni_navigation.costmap.costs import (
    FREE_SPACE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    costs_from_occupancy,
    costs_from_published,
    occupancy_from_costs,
)
from omni_navigation.explore import ExploreParams, Explorer, classify, find_frontiers, map_grid
from omni_navigation.explore.approaches import Approach, ApproachBook, is_open
from omni_navigation.explore.explorer import PROGRESS_STEP
from omni_navigation.explore.frontiers import frontier_mask, split
from omni_navigation.explore.gain import visible_unknown_area
from omni_navigation.explore.region import Region, inside_polygon, polygon_problem
from omni_navigation.explore.selection import assign_gains, assign_goals, path_costs
from omni_navigation.planner import GlobalPlannerParams

RES = 0.05


def occupancy(rows):
    """'#' occupied (100), '.' free (0), '?' unknown (-1); the first row is the top (max y)."""
    val = {"#": 100, ".": 0, "?": -1}
    return np.array([[val[c] for c in row] for row in rows[::-1]], dtype=np.int8)


def ascii_frontiers(grid, mask):
    sym = {FREE_SPACE: ".", LETHAL_OBSTACLE: "#", NO_INFORMATION: "?"}
    rows = [["F" if mask[y, x] else sym.get(int(grid.data[y, x]), "+")
             for x in range(grid.size_x)] for y in range(grid.size_y)]
    return "\n".join("".join(r) for r in rows[::-1])


def costmap_of(occ):
    h, w = occ.shape
    cm = Costmap2D(w, h, RES)
    cm.data[:] = costs_from_occupancy(occ, 65)
    return cm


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


def corridor():
    """A 1.2 m corridor (24 free cells across) explored up to x = 2 m, unknown beyond."""
    rows = ["#" * 60] + ["." * 40 + "?" * 20] * 24 + ["#" * 60]
    return occupancy(rows)


def test_goal_stands_back_from_the_frontier_in_front_of_its_middle():
    occ = corridor()
    grid = map_grid(occ, RES, 0.0, 0.0)
    classes = classify(grid)
    labels, fronts = find_frontiers(grid, classes)
    assert len(fronts) == 1
    cm = costmap_of(occ)
    paths = path_costs(cm, (0.5, 0.6), GlobalPlannerParams())
    assign_goals(fronts, labels, grid, classes, paths, clearance=0.25)
    f = fronts[0]
    assert f.goal is not None
    frontier_x = 39.5 * RES  # centres of the frontier cells
    assert frontier_x - 0.25 - 2 * RES <= f.goal[0] <= frontier_x - 0.25 + RES, f.goal
    assert abs(f.goal[1] - f.centroid[1]) <= RES  # in front of its middle
    straight = np.hypot(f.goal[0] - 0.5, f.goal[1] - 0.6)
    assert straight - RES <= f.path_cost <= 1.1 * straight  # the length of the path
    assign_gains(fronts, grid, classes, sensor_range=1.0)
    assert 0.3 < f.gain < math.pi / 2  # unknown half-disc, less what the walls hide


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
    paths = path_costs(cm, (1.5 * RES, 2.5 * RES), GlobalPlannerParams())
    assign_goals(fronts, labels, grid, classes, paths, clearance=0.0)
    assert fronts[0].goal is None
    cm.data[2, 12] = 200  # wide enough after all
    paths = path_costs(cm, (1.5 * RES, 2.5 * RES), GlobalPlannerParams())
    assign_goals(fronts, labels, grid, classes, paths, clearance=0.0)
    assert fronts[0].goal is not None and fronts[0].goal[0] > 14 * RES


def test_published_costs_read_back():
    v = np.arange(-1, 101)
    assert np.array_equal(occupancy_from_costs(costs_from_published(v)), v)
    c = np.arange(256)
    back = costs_from_published(occupancy_from_costs(c)).astype(int)
    assert np.all((c - back >= 0) & (c - back <= 2)) and back[253:].tolist() == [253, 254, 255]


# --- the loop against a simulated sensor ----------------------------------------------------
def world(rows, scale):
    truth = np.array([[c == "#" for c in r] for r in rows[::-1]])
    return np.kron(truth, np.ones((scale, scale), dtype=bool))


def sense(truth, known, x, y, range_cells):
    """A 360-degree range sensor at (x, y) [m]: cells along dense rays become free up to the
    first wall cell, which becomes occupied."""
    h, w = truth.shape
    cx, cy = x / RES, y / RES
    ang = np.linspace(0.0, 2.0 * np.pi, int(8 * np.pi * range_cells), endpoint=False)
    r = np.arange(0.0, range_cells, 0.5)
    xs = np.floor(cx + np.cos(ang)[:, None] * r).astype(int)
    ys = np.floor(cy + np.sin(ang)[:, None] * r).astype(int)
    ok = (xs >= 0) & (ys >= 0) & (xs < w) & (ys < h)
    xs, ys = np.clip(xs, 0, w - 1), np.clip(ys, 0, h - 1)
    stop = np.cumsum(truth[ys, xs] | ~ok, axis=1)
    known[ys[stop == 0], xs[stop == 0]] = 0
    hit = (stop == 1) & truth[ys, xs] & ok
    known[ys[hit], xs[hit]] = 100


def explore(truth, start, params=None, steps=80, reach=True, range_cells=80, lag=0,
            abort_after=40.0, frontiers=None):
    """Run the explorer; the robot jumps to each goal (and stays put when ``reach`` is
    False, move_base aborting the goal ``abort_after`` s after it started; None: never),
    senses there, and reports the goal succeeded. The path costmap is the map of ``lag``
    cycles before (move_base's costmap follows the map behind it). The world points (n, 2)
    [m] of every cycle's frontier cells are added to the list ``frontiers`` if given.
    Returns (explorer, known, log)."""
    known = np.full(truth.shape, -1, dtype=np.int8)
    ex = Explorer(params or ExploreParams())
    pose, t, log, sensed = np.array([*start, 0.3]), 0.0, [], None
    history = []
    for _ in range(steps):
        if sensed is None or not np.array_equal(sensed, pose):  # a static world
            sense(truth, known, pose[0], pose[1], range_cells)
            sensed = pose.copy()
        history = (history + [known.copy()])[-(lag + 1):]
        d = ex.plan(map_grid(known, RES, 0.0, 0.0), costmap_of(history[0]), pose, t, t)
        log.append(d)
        if frontiers is not None:
            frontiers.extend(np.stack(ex.grid.map_to_world(f.cells[:, 0], f.cells[:, 1]), 1)
                             for f in ex.frontiers)
        if d.action == "complete":
            break
        if d.action == "goal":
            assert d.goal[2] == pose[2]  # the heading is kept: no turning to look
            if reach:
                pose = d.goal.copy()
        t += 5.0
        if ex.approach is not None and (reach or (abort_after is not None and
                                                  t - ex.approach.started > abort_after)):
            ex.goal_ended("succeeded" if reach else "aborted", t)
    return ex, known, log


ROOMS = ["##############################",
         "#............#...............#",
         "#............#...............#",
         "#............#.......#########",
         "#............................#",
         "#......#######...............#",
         "#............#...............#",
         "#............#######.#########",
         "#............#...............#",
         "#............#...............#",
         "##############################"]


def test_closed_world_is_explored_completely():
    truth = world(ROOMS, 10)
    ex, known, log = explore(truth, (1.0, 1.0))
    assert log[-1].action == "complete", [d.reason for d in log]
    free = ~truth
    assert np.count_nonzero(known[free] == 0) / np.count_nonzero(free) > 0.99
    assert ex.goals_sent <= 12
    assert ex.progress(0.0)["state"] == "complete"


def test_a_costmap_behind_the_map_does_not_end_exploration_early():
    """move_base's costmap two cycles behind the map: the cells up to every new frontier are
    still unknown in it; the map's knowledge fills them in, so exploring goes on to the end."""
    truth = world(ROOMS, 10)
    ex, known, log = explore(truth, (1.0, 1.0), lag=2)
    assert log[-1].action == "complete", [d.reason for d in log]
    free = ~truth
    assert np.count_nonzero(known[free] == 0) / np.count_nonzero(free) > 0.99


def open_world():
    """A 4 x 3 m room (x 13..17 m, y 13.5..16.5 m, walls 0.15 m) open to the east, in a
    30 x 30 m empty world."""
    truth = np.zeros((600, 600), dtype=bool)
    truth[270:273, 260:340] = truth[327:330, 260:340] = truth[270:330, 260:263] = True
    return truth


def test_open_side_is_not_chased_for_ever():
    """The open-sided room; the sensor reaches 4 m: exploring empty space stops some sensor
    ranges away from the room."""
    truth = open_world()
    ex, known, log = explore(truth, (14.0, 15.0), steps=150)
    assert log[-1].action == "complete"
    assert (known[273:327, 263:340] == 0).all()  # the room itself is mapped
    explored = np.count_nonzero(known == 0) / known.size
    assert explored < 0.6, explored  # and the empty world around it is not swept
    assert len(ex.book.outings) >= 2
    assert ex.goals_sent <= 25
    # every goal has a wall within the sensor range: the lidar and the SLAM keep one in view
    walls = ndimage.distance_transform_edt(~truth) * RES
    for d in log:
        if d.action == "goal":
            ix, iy = int(d.goal[0] / RES), int(d.goal[1] / RES)
            assert walls[iy, ix] <= ExploreParams().sensor_range + RES, (d.goal, walls[iy, ix])


def test_unreachable_goals_are_dropped_after_the_failed_approaches():
    """The robot never gets anywhere and move_base aborts each goal after 40 s (before the
    60 s progress timeout): each frontier is tried max_failed_approaches times."""
    truth = world(ROOMS, 10)
    params = ExploreParams(max_failed_approaches=2, progress_timeout=60.0)
    ex, known, log = explore(truth, (1.0, 1.0), params, steps=200, reach=False)
    assert log[-1].action == "complete", [d.reason for d in log][-5:]
    counts = [f.count for f in ex.book.failures]
    assert max(counts) == 2 and counts.count(1) == counts.count(2)  # every place twice


def test_a_goal_without_progress_is_dropped_at_once():
    """The robot never gets anywhere and move_base never gives up: each goal ends 35 s after
    it was sent (progress at the first cycle, then progress_timeout 30 s at 5 s cycles) and
    its place counts max_failed_approaches at once: no place is tried twice (explore_lite
    blacklists such a goal at once)."""
    truth = world(ROOMS, 10)
    params = ExploreParams(max_failed_approaches=2, progress_timeout=30.0)
    ex, known, log = explore(truth, (1.0, 1.0), params, steps=200, reach=False,
                             abort_after=None)
    assert log[-1].action == "complete", [d.reason for d in log][-5:]
    counts = [f.count for f in ex.book.failures]
    assert counts == [2] * 6, counts
    places = np.array([[f.x, f.y] for f in ex.book.failures])
    gaps = np.hypot(*(places[:, None, :] - places[None, :, :]).transpose(2, 0, 1))
    assert gaps[np.triu_indices(len(places), 1)].min() > params.blacklist_radius
    sent = [i * 5.0 for i, d in enumerate(log) if d.action == "goal"]
    assert sent[:3] == [0.0, 40.0, 80.0]  # ended at 40 s, 35 s after the last progress
    # 7 goals for 6 places: one approach was left for a better frontier (switch_margin)
    # when a failure split the frontier it was held back by; that one was no failure
    assert ex.goals_sent == 7


DETOUR = ["############",  # 0.25 m a character: the frontier is behind the wall, the way
          "#?????######",  # there goes east, through the gap and back west
          "#?????######",
          "#?????######",
          "#..........#",
          "#..........#",
          "#########..#",
          "#..........#",
          "#..........#",
          "############"]


def test_progress_is_measured_along_the_path():
    """Driving east to the gap the robot gets farther from the goal in a straight line, but
    its path there gets shorter: that is progress. Standing still from 30 s, the approach
    ends as "no progress" at 65 s (30 s after the last progress, at 5 s cycles), and on the
    next map its frontier is dropped (max_failed_approaches counted): exploring is over."""
    occ = np.kron(occupancy(DETOUR), np.ones((5, 5), dtype=np.int8))
    grid, cm = map_grid(occ, RES, 0.0, 0.0), costmap_of(occ)
    ex = Explorer(ExploreParams(progress_timeout=30.0))
    pose = np.array([0.9, 0.5, 0.0])
    d = ex.plan(grid, cm, pose, 0.0, 0.0)
    assert d.action == "goal" and abs(d.goal[0] - 0.875) <= RES and d.goal[1] > 1.0
    straight, to_go, t = [], [], 0.0
    while t < 30.0:
        t += 5.0
        pose = pose + [0.2, 0.0, 0.0]
        assert ex.plan(grid, cm, pose, t, t).action == "keep"
        straight.append(np.hypot(*(pose[:2] - ex.approach.goal)))
        to_go.append(ex.approach.best_distance)
    assert np.all(np.diff(straight) > 0.05), straight  # farther from the goal
    assert np.all(np.diff(to_go) < -PROGRESS_STEP), to_go  # yet closer along the path
    assert ex.approach.last_progress == 30.0
    actions = {}
    while t < 75.0:
        t += 5.0
        actions[t] = ex.plan(grid, cm, pose, t, t).action
    assert actions[60.0] == "keep" and actions[65.0] == "wait", actions
    assert [f.count for f in ex.book.failures] == [2]
    assert actions[75.0] == "complete", actions


def test_approach_progress_in_numbers():
    a = Approach(goal=np.zeros(2), anchor=np.zeros(2), started=0.0, last_progress=0.0)
    for to_go, now in ((5.0, 1.0), (4.95, 2.0), (4.85, 3.0), (np.inf, 4.0), (4.8, 5.0)):
        a.update_progress(to_go, now, 0.1)
    assert (a.best_distance, a.last_progress) == (4.85, 3.0)  # 4.95 and 4.8: not 0.1 closer
    a.new_goal([1.0, 2.0], np.array([1.0, 2.2]), 6.0)
    assert (a.best_distance, a.last_progress) == (np.inf, 6.0)
    assert a.goal.tolist() == [1.0, 2.0]


# --- the region: ~boundary and ~max_distance ------------------------------------------------
def test_inside_polygon_against_matplotlib():
    from matplotlib.path import Path
    rng = np.random.default_rng(5)
    ell = np.array([[0, 0], [4, 0], [4, 1], [1, 1], [1, 3], [0, 3]], dtype=float)  # an L
    star = np.array([[np.cos(a) * r, np.sin(a) * r] for a, r in
                     zip(np.linspace(0, 2 * np.pi, 10, endpoint=False), [3, 1] * 5,
                         strict=True)])
    for poly in (ell, star, ell[::-1]):
        pts = rng.uniform(-4, 5, size=(4000, 2))
        want = Path(poly).contains_points(pts)
        got = inside_polygon(pts[:, 0], pts[:, 1], poly)
        assert np.array_equal(got, want)
        assert 0.03 < want.mean() < 0.97  # both sides tried
    # the L is the union of two rectangles
    pts = rng.uniform(-1, 5, size=(2000, 2))
    x, y = pts.T
    union = ((0 < x) & (x < 4) & (0 < y) & (y < 1)) | ((0 < x) & (x < 1) & (0 < y) & (y < 3))
    assert np.array_equal(inside_polygon(x, y, ell), union)


def test_boundary_parameter_is_checked():
    ok = [[-5, -5], [5, -5], [5, 5], [-5, 5]]
    assert polygon_problem(ok) == "" and polygon_problem([]) == ""
    assert ExploreParams(boundary=ok).validate().boundary == ok
    bad = {"2 points": [[0, 0], [1, 0]],
           "not finite": [[0, 0], [1, 0], [float("nan"), 1]],
           "crosses": [[0, 0], [1, 1], [1, 0], [0, 1]],  # a bow tie
           "runs back along": [[0, 0], [1, 0], [2, 0]],  # no area
           "not [x, y]": [[0, 0], [1, 0, 0], [1, 1]],
           "not a list": "[[0, 0], [1, 0], [1, 1]]"}
    for why, points in bad.items():
        assert why in polygon_problem(points), (why, polygon_problem(points))
        with pytest.raises(ValueError, match=r"~boundary .*list of at least 3 \[x, y\]"):
            ExploreParams(boundary=points).validate()
    assert "crosses" in polygon_problem([[0, 0], [2, 0], [2, 2], [1, -1], [0, 2]])
    assert polygon_problem([[0, 0], [2, 0], [2, 2], [1, 1], [0, 2]]) == ""  # not convex: fine
    assert polygon_problem([[0, 0], [1e-6, 0], [0, 1e-6]]) == "no area"
    with pytest.raises(ValueError, match="max_distance"):
        ExploreParams(max_distance=-1.0).validate()


def test_nothing_outside_the_boundary_is_explored():
    """The open-sided room with a boundary 1 m beyond its open side: every frontier cell and
    every goal of every cycle is inside, exploring ends with 4 goals (9 without the
    boundary) and the free area inside is mapped."""
    truth = open_world()
    boundary = ((12.5, 13.0), (18.0, 13.0), (18.0, 17.0), (12.5, 17.0))
    fronts = []
    ex, known, log = explore(truth, (14.0, 15.0), ExploreParams(boundary=boundary),
                             steps=150, frontiers=fronts)
    assert log[-1].action == "complete"
    cells = np.concatenate(fronts)
    assert inside_polygon(cells[:, 0], cells[:, 1], np.array(boundary)).all()
    goals = np.array([d.goal[:2] for d in log if d.action == "goal"])
    assert inside_polygon(goals[:, 0], goals[:, 1], np.array(boundary)).all()
    assert ex.goals_sent == 4
    yy, xx = np.mgrid[0:600, 0:600]
    inside = inside_polygon((xx + 0.5) * RES, (yy + 0.5) * RES, np.array(boundary))
    free = inside & ~truth
    assert np.count_nonzero(known[free] == 0) / np.count_nonzero(free) > 0.99
    # unbounded, the same run goes out into the empty world
    ex, _, log = explore(truth, (14.0, 15.0), steps=150)
    goals = np.array([d.goal[:2] for d in log if d.action == "goal"])
    assert ex.goals_sent == 9 and not inside_polygon(goals[:, 0], goals[:, 1],
                                                     np.array(boundary)).all()


def test_frontiers_beyond_max_distance_are_ignored():
    """The rooms with max_distance 5 m from the start (1, 1): no frontier cell or goal lies
    farther, exploring completes, and nothing beyond 5 m + the sensor's 4 m is seen."""
    truth = world(ROOMS, 10)
    fronts = []
    ex, known, log = explore(truth, (1.0, 1.0), ExploreParams(max_distance=5.0), frontiers=fronts)
    assert log[-1].action == "complete"
    cells = np.concatenate(fronts)
    assert np.hypot(cells[:, 0] - 1.0, cells[:, 1] - 1.0).max() <= 5.0
    goals = np.array([d.goal[:2] for d in log if d.action == "goal"])
    assert np.hypot(goals[:, 0] - 1.0, goals[:, 1] - 1.0).max() <= 5.0
    yy, xx = np.mgrid[0:truth.shape[0], 0:truth.shape[1]]
    dist = np.hypot((xx + 0.5) * RES - 1.0, (yy + 0.5) * RES - 1.0)
    assert not (known[dist > 9.0] == 0).any()
    near = ~truth & (dist <= 5.0)
    share = np.count_nonzero(known[near] == 0) / np.count_nonzero(near)
    assert share > 0.95, share
    assert Region.of((), 5.0, (1.0, 1.0)).contains([5.9, 6.1], [1.0, 1.0]).tolist() == [
        True, False]


def test_a_start_outside_the_boundary_is_reported():
    ex = Explorer(ExploreParams(boundary=((10, 10), (12, 10), (12, 12))))
    occ = corridor()
    ex.plan(map_grid(occ, RES, 0.0, 0.0), costmap_of(occ), np.array([0.5, 0.6, 0.0]), 0.0, 0.0)
    assert any("outside ~boundary" in e for e in ex.drain_events())


def test_params_name_the_bad_one():
    with pytest.raises(ValueError, match="planner_frequency"):
        ExploreParams(planner_frequency=0.0).validate()
    with pytest.raises(ValueError, match="max_failed_approaches"):
        ExploreParams(max_failed_approaches=0).validate()


def test_the_node_documents_every_parameter_with_its_default():
    import ast
    import dataclasses
    import re
    from pathlib import Path

    import omni_navigation.explore as pkg
    src = Path(pkg.__file__).with_name("explore_node.py").read_text()
    doc = " ".join(ast.get_docstring(ast.parse(src)).split())
    documented = dict(re.findall(r"~(\w+) \((?:str|bool|float|int|list), ([^,)]*)", doc))
    for f in dataclasses.fields(ExploreParams):
        assert f.name in documented, f"~{f.name} is not in explore_node's docstring"
        shown = documented[f.name].split()[0].rstrip(";")
        if isinstance(f.default, bool):
            assert shown == str(f.default).lower(), f.name
        elif isinstance(f.default, (int, float)):
            assert float(shown) == pytest.approx(f.default), f.name
        elif isinstance(f.default, tuple):
            assert shown == str(list(f.default)), f.name
        else:
            assert shown.strip('"') == (f.default or '""'), f.name


def test_a_big_map_is_worked_on_around_what_is_known():
    """The same known corridor, alone and in a 30 x 30 m unknown map: the same goal, and the
    explorer works on a window of the known cells plus the sensor range (and a metre)."""
    small = corridor()
    small[:, 0] = 100  # closed at its west end: the map's edge is no frontier in a big map
    big = np.full((600, 600), -1, dtype=np.int8)
    big[200:200 + small.shape[0], 250:250 + small.shape[1]] = small
    goals = []
    for occ, origin in ((small, (0.0, 0.0)), (big, (-250 * RES, -200 * RES))):
        ex = Explorer(ExploreParams())
        grid = map_grid(occ, RES, *origin)
        cm = costmap_of(occ)
        cm.origin_x, cm.origin_y = origin
        d = ex.plan(grid, cm, np.array([0.5, 0.6, 0.0]), 0.0, 0.0)
        assert d.action == "goal"
        goals.append(d.goal)
    np.testing.assert_allclose(goals[0], goals[1])
    pad = int(np.ceil(5.0 / RES))
    assert ex.grid.data.shape == (small.shape[0] + 2 * pad, small.shape[1] + 2 * pad)


def test_markers_show_every_frontier_where_it_is():
    from visualization_msgs.msg import Marker

    from omni_navigation.explore.conversions import frontier_markers, progress_msg
    grid = map_grid(corridor(), RES, -1.0, 2.0)
    classes = classify(grid)
    _, fronts = find_frontiers(grid, classes)
    fronts[0].goal = np.array([0.5, 2.6])
    dropped = find_frontiers(grid, classes)[1][0]
    dropped.dropped = "no gain"
    msg = frontier_markers([fronts[0], dropped], grid, [0.5, 2.6], "map", None)
    kinds = [(m.ns, m.type) for m in msg.markers]
    assert kinds[0] == ("", 0) and msg.markers[0].action == Marker.DELETEALL
    assert ("frontiers", Marker.POINTS) in kinds and ("dropped: no gain", Marker.POINTS) in kinds
    assert ("goals", Marker.SPHERE) in kinds and ("current goal", Marker.SPHERE) in kinds
    pts = next(m for m in msg.markers if m.ns == "frontiers").points
    assert len(pts) == len(fronts[0].cells)
    assert min(p.x for p in pts) == pytest.approx(-1.0 + 39.5 * RES)  # cell centres, world
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])
    line = frontier_markers([], grid, None, "map", None, square).markers[-1]
    assert (line.ns, line.type) == ("boundary", Marker.LINE_STRIP)
    assert [(p.x, p.y) for p in line.points] == [(0, 0), (2, 0), (2, 1), (0, 0)]  # closed
    import json
    assert json.loads(progress_msg({"eta_s": math.inf, "rate_m2_s": 0.123456,
                                    "state": "exploring"}).data) == {
        "eta_s": None, "rate_m2_s": 0.123, "state": "exploring"}


def open_at(rows, anchor, goal):
    occ = occupancy(rows)
    grid = map_grid(occ, 0.25, 0.0, 0.0)  # 0.25 m cells: 16 cells cover the sensor range
    return is_open(np.array(anchor), np.array(goal), grid, classify(grid, min_pocket=1), 4.0)


def test_an_open_frontier_has_nothing_beyond_it_within_the_sensor_range():
    room = ["##########..........",  # a room (x < 2.5 m) open to the east
            "#.........??????????",
            "#.........??????????",
            "#.........??????????",
            "##########??????????"]
    assert open_at(room, (2.4, 0.6), (2.0, 0.6))  # facing out of the open side
    assert not open_at(room, (0.4, 0.6), (0.8, 0.6))  # facing the west wall
    corridor_ = ["####################",  # a corridor whose walls run on past the frontier
                 "..........??????????",
                 "..........??????????",
                 "####################"]
    assert not open_at(corridor_, (2.4, 0.6), (2.0, 0.6))
    far = ["#..................?",  # the only wall behind the goal: still open
           "#..................?"]
    assert open_at(far, (4.6, 0.3), (4.2, 0.3))


def test_approaches_into_open_space_are_counted_along_the_way_out():
    book = ApproachBook(max_failed_approaches=2, blacklist_radius=0.5, sensor_range=4.0)
    book.went_out((10.0, 0.0), (9.6, 0.0))  # out to the east
    assert not book.open_exhausted((14.0, 0.0))  # one counted beyond it
    book.went_out((14.0, 0.0), (13.6, 0.0))  # the next frontier out: beyond, so it counts 2
    assert book.open_exhausted((15.0, 3.0)) and book.open_exhausted((21.0, 0.0))
    assert not book.open_exhausted((23.0, 0.0))  # beyond reach of both
    assert not book.open_exhausted((12.0, 4.0))  # beside the second, beyond the first only
    book.went_out((6.0, 0.0), (6.4, 0.0))  # the other way (a room wider than the range)
    assert int(book.outings[-1].count) == 1


def test_costmap_updates_are_written_into_the_full_grid():
    """costmap_2d sends the full costmap only when its geometry changes: the node applies
    costmap_updates (the explorer once planned on the first, nearly empty, costmap)."""
    import rospy
    from map_msgs.msg import OccupancyGridUpdate
    from nav_msgs.msg import OccupancyGrid

    from omni_common.conversions import with_update
    full = OccupancyGrid()
    full.header.frame_id = "map"
    full.info.width, full.info.height, full.info.resolution = 4, 3, 0.5
    full.info.origin.orientation.w = 1.0
    full.data = [0] * 12
    up = OccupancyGridUpdate(x=1, y=1, width=2, height=2, data=[100, 99, -1, 50])
    up.header.stamp = rospy.Time(7)
    out = with_update(full, up)
    grid = np.asarray(out.data, dtype=np.int8).reshape(3, 4)
    assert grid.tolist() == [[0, 0, 0, 0], [0, 100, 99, 0], [0, -1, 50, 0]]
    assert out.header.frame_id == "map" and out.header.stamp == rospy.Time(7)
    assert list(full.data) == [0] * 12  # the message it came from is left as it was
    with pytest.raises(ValueError, match="does not fit"):
        with_update(full, OccupancyGridUpdate(x=3, y=0, width=2, height=1, data=[0, 0]))
