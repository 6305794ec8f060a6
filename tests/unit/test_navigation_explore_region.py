"""Frontier exploration inside its region: the ~boundary polygon and ~max_distance, and a big
map worked on around what is known."""

import numpy as np
import pytest
from explore_worlds import RES, ROOMS, corridor, costmap_of, explore, open_world, world

from omni_navigation.explore import ExploreParams, Explorer, map_grid
from omni_navigation.explore.region import Region, inside_polygon, polygon_problem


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
