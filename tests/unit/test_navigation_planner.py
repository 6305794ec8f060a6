"""Global planner: Dijkstra vs a brute-force Bellman-Ford on an ASCII grid, A* == Dijkstra."""
import itertools
import math

import numpy as np
import pytest

from omni_navigation.costmap import Costmap2D
from omni_navigation.grid_search import gradient_path, search
from omni_navigation.planner import GlobalPlanner, GlobalPlannerParams
from omni_navigation.planner.global_planner import traversal_costs

MAZE = ["..........",
        ".######.#.",
        ".#....#.#.",
        ".#.##.#...",
        ".#.#..###.",
        "...#.+....",
        "####.####.",
        ".....#....",
        ".###...#..",
        "...#...#.."]


def costmap_from_ascii(rows, res=0.1):
    """'#' lethal 254, '+' cost 200, '?' unknown, '.' free; first row = top."""
    val = {"#": 254, "+": 200, "?": 255, ".": 0}
    data = np.array([[val[c] for c in row] for row in rows[::-1]], dtype=np.uint8)
    cm = Costmap2D(data.shape[1], data.shape[0], res)
    cm.data[:] = data
    return cm


def brute_force_costs(cost, start):
    """Bellman-Ford relaxation over the same 8-connected move rule until nothing changes."""
    h, w = cost.shape
    dist = np.full((h, w), np.inf)
    dist[start[1], start[0]] = 0.0
    moves = [(dx, dy) for dx, dy in itertools.product((-1, 0, 1), repeat=2) if (dx, dy) != (0, 0)]
    changed = True
    while changed:
        changed = False
        for y, x in itertools.product(range(h), range(w)):
            if not np.isfinite(dist[y, x]):
                continue
            for dx, dy in moves:
                vx, vy = x + dx, y + dy
                if not (0 <= vx < w and 0 <= vy < h) or not np.isfinite(cost[vy, vx]):
                    continue
                if dx and dy and not (np.isfinite(cost[y, vx]) and np.isfinite(cost[vy, x])):
                    continue
                nd = dist[y, x] + math.hypot(dx, dy) * 0.5 * (cost[y, x] + cost[vy, vx])
                if nd < dist[vy, vx] - 1e-9:
                    dist[vy, vx] = nd
                    changed = True
    return dist


def test_dijkstra_matches_brute_force_everywhere():
    cm = costmap_from_ascii(MAZE)
    planner = GlobalPlanner(GlobalPlannerParams(cost_factor=3.0))
    cost = traversal_costs(cm.data, planner.params)
    ref = brute_force_costs(cost, (0, 0))
    for gy, gx in itertools.product(range(10), range(10)):
        res = planner.make_plan(cm, (0.05, 0.05, 0.0), (gx * 0.1 + 0.05, gy * 0.1 + 0.05, 0.0))
        if np.isfinite(ref[gy, gx]):
            assert res.ok, (gx, gy, res.reason)
            assert res.cost == pytest.approx(ref[gy, gx]), (gx, gy)
        else:
            assert not res.ok


def test_astar_equals_dijkstra_cost_and_path_is_valid():
    rng = np.random.default_rng(3)
    for _ in range(5):
        cm = Costmap2D(60, 40, 0.05)
        cm.data[:] = rng.choice([0, 0, 0, 100, 254], size=(40, 60)).astype(np.uint8)
        cm.data[1, 1] = cm.data[38, 58] = 0
        start, goal = (0.075, 0.075, 0.0), (2.925, 1.925, 1.0)
        d = GlobalPlanner(GlobalPlannerParams(use_dijkstra=True, use_grid_path=True)).make_plan(
            cm, start, goal)
        a = GlobalPlanner(GlobalPlannerParams(use_dijkstra=False, use_grid_path=True)).make_plan(
            cm, start, goal)
        assert d.ok == a.ok
        if d.ok:
            assert a.cost == pytest.approx(d.cost)
            steps = np.diff(a.poses[1:-1, :2], axis=0) / 0.05
            assert np.all(np.abs(steps) <= 1.0 + 1e-9)
            assert a.poses[-1, 2] == pytest.approx(1.0)


def test_gradient_path_stays_free_and_is_no_longer_than_the_grid_path():
    """use_grid_path false (global_planner's default): the descent of the potential from the
    goal stays in free cells, moves at most a diagonal cell per point and is not longer than
    the cell-centre path through the same search tree."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        cm = Costmap2D(60, 40, 0.05)
        cm.data[:] = rng.choice([0, 0, 0, 0, 100, 254], size=(40, 60)).astype(np.uint8)
        cm.data[1, 1] = cm.data[38, 58] = 0
        start, goal = (0.075, 0.075, 0.0), (2.925, 1.925, 1.0)
        grid = GlobalPlanner(GlobalPlannerParams(use_grid_path=True)).make_plan(cm, start, goal)
        grad = GlobalPlanner(GlobalPlannerParams(use_grid_path=False)).make_plan(cm, start, goal)
        assert grid.ok == grad.ok
        if not grid.ok:
            continue
        assert grad.poses[0, :2].tolist() == [start[0], start[1]]
        assert grad.poses[-1, :2].tolist() == [goal[0], goal[1]]
        assert np.all(cm.cost_at(grad.poses[:, 0], grad.poses[:, 1]) < 253)
        steps = np.hypot(*np.diff(grad.poses[:, :2], axis=0).T) / 0.05
        assert steps.max() <= math.sqrt(2) + 0.5 + 1e-9
        length = [np.hypot(*np.diff(r.poses[:, :2], axis=0).T).sum() for r in (grid, grad)]
        assert length[1] <= length[0] + 1e-9, length


def whole_grid_directions(potential):
    """navfn's descent directions of every cell at once (numpy): the reference for the
    directions gradient_path works out at the cells it interpolates only."""
    p = np.asarray(potential, dtype=float)
    free = np.isfinite(p)
    q = np.where(free, p, 0.0)
    out = []
    for axis in (1, 0):  # x along columns, y along rows
        prev_free = np.roll(free, 1, axis=axis)
        next_free = np.roll(free, -1, axis=axis)
        edge = [slice(None)] * 2
        edge[axis] = 0
        prev_free[tuple(edge)] = False
        edge[axis] = -1
        next_free[tuple(edge)] = False
        d = np.where(prev_free, np.roll(q, 1, axis=axis) - q, 0.0) + \
            np.where(next_free, q - np.roll(q, -1, axis=axis), 0.0)
        out.append(np.where(free, d, np.where(prev_free, -1.0, np.where(next_free, 1.0, 0.0))))
    norm = np.hypot(*out)
    norm[norm == 0.0] = 1.0
    return out[0] / norm, out[1] / norm


def reference_descent(potential, start, goal, step=0.5):
    """The descent walk in plain Python over the whole grid's directions."""
    ux, uy = whole_grid_directions(potential)
    h, w = potential.shape
    pos, target = np.array(goal, dtype=float), np.array(start, dtype=float)
    points = [pos.copy()]
    for _ in range(4 * (w + h)):
        if np.hypot(*(pos - target)) <= 1.0:
            points.append(target)
            return np.array(points[::-1])
        cx, cy = int(round(pos[0])), int(round(pos[1]))
        if 0 < cx < w - 1 and 0 < cy < h - 1 and \
                np.isfinite(potential[cy - 1:cy + 2, cx - 1:cx + 2]).all():
            x0, y0 = int(np.floor(pos[0])), int(np.floor(pos[1]))
            fx, fy = pos[0] - x0, pos[1] - y0
            wts = np.array([(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy])
            cells = (np.array([y0, y0, y0 + 1, y0 + 1]), np.array([x0, x0 + 1, x0, x0 + 1]))
            d = np.array([wts @ ux[cells], wts @ uy[cells]])
            if np.hypot(*d) > 1e-6:
                pos = pos + step * d / np.hypot(*d)
                points.append(pos.copy())
                continue
        here = potential[cy, cx] if 0 <= cx < w and 0 <= cy < h else np.inf
        best = None
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
            x, y = cx + dx, cy + dy
            if 0 <= x < w and 0 <= y < h and potential[y, x] < here:
                best, here = (x, y), potential[y, x]
        if best is None:
            return None
        pos = np.array(best, dtype=float)
        points.append(pos.copy())
    return None


def test_gradient_path_equals_the_whole_grid_descent():
    """gradient_path works out the directions at the cells it interpolates only (numba): its
    points are those of the descent over the whole grid's directions, on random grids
    searched up to a goal (a disc of reached cells) and to the end, with obstacles beside the
    path (the steps to the lowest neighbour) and at the grid's border."""
    rng = np.random.default_rng(11)
    compared = 0
    for trial in range(24):
        cost = np.where(rng.random((50, 70)) < 0.2, np.inf, 50.0 + 200.0 * rng.random((50, 70)))
        start, goal = ((35, 25), (45, 30)) if trial < 12 else ((2, 1), (68, 48))
        cost[start[1], start[0]] = cost[goal[1], goal[0]] = 50.0
        g, _ = search(cost, start, goal if trial % 2 else None)
        potential = g.reshape(cost.shape)
        if not np.isfinite(potential[goal[1], goal[0]]):
            continue
        want = reference_descent(potential, start, goal)
        got = gradient_path(potential, start, goal)
        assert (got is None) == (want is None)
        if want is not None:
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
            compared += 1
    assert compared >= 12


def test_failure_reasons():
    cm = costmap_from_ascii(MAZE)
    planner = GlobalPlanner()
    assert planner.make_plan(cm, (0.05, 0.05, 0), (5.0, 0.5, 0)).reason == "goal off the map"
    assert planner.make_plan(cm, (0.05, 0.05, 0), (0.15, 0.85, 0)).reason == \
        "goal in an obstacle"
    walled = costmap_from_ascii(["....", "####", "...."])
    assert planner.make_plan(walled, (0.05, 0.05, 0), (0.05, 0.25, 0)).reason == \
        "no path (goal unreachable)"


def test_default_tolerance_picks_nearest_reachable_cell():
    cm = costmap_from_ascii(MAZE)
    planner = GlobalPlanner(GlobalPlannerParams(default_tolerance=0.15))
    res = planner.make_plan(cm, (0.05, 0.05, 0), (0.15, 0.85, 0))  # a wall cell
    assert res.ok
    end = res.poses[-1]
    assert math.hypot(end[0] - 0.15, end[1] - 0.85) == pytest.approx(0.1)


def test_unknown_cells_follow_allow_unknown():
    cm = costmap_from_ascii(["....", "????", "...."])
    assert GlobalPlanner(GlobalPlannerParams(allow_unknown=True)).make_plan(
        cm, (0.05, 0.05, 0), (0.05, 0.25, 0)).ok
    assert not GlobalPlanner(GlobalPlannerParams(allow_unknown=False)).make_plan(
        cm, (0.05, 0.05, 0), (0.05, 0.25, 0)).ok


def test_forward_orientation_follows_path():
    cm = costmap_from_ascii(["....", "....", "...."])
    res = GlobalPlanner(GlobalPlannerParams(orientation_mode=1)).make_plan(
        cm, (0.05, 0.05, 0.0), (0.35, 0.05, 2.0))
    np.testing.assert_allclose(res.poses[:-1, 2], 0.0)
    assert res.poses[-1, 2] == pytest.approx(2.0)


def test_bad_params():
    with pytest.raises(ValueError, match="orientation_mode"):
        GlobalPlannerParams(orientation_mode=9).validate()
    with pytest.raises(ValueError, match="neutral_cost"):
        GlobalPlannerParams(neutral_cost=0).validate()


def test_tolerance_plan_says_it_stops_short_and_keeps_the_potential():
    walled = costmap_from_ascii(["....", "####", "...."])
    planner = GlobalPlanner(GlobalPlannerParams(default_tolerance=0.0))
    res = planner.make_plan(walled, (0.05, 0.05, 0), (0.05, 0.25, 0), tolerance=0.25)
    # the goal row is cut off: the plan ends at the reachable cell nearest it, short of it
    assert res.ok and not res.reached_goal
    assert res.poses[-1, 1] == pytest.approx(0.05)
    assert planner.potential.shape == (3, 4) and np.isinf(planner.potential[2]).all()
    exact = planner.make_plan(walled, (0.05, 0.05, 0), (0.35, 0.05, 0))
    assert exact.ok and exact.reached_goal


def test_traversal_costs_follow_global_planners_formula_for_every_value():
    values = np.arange(256, dtype=np.uint8).reshape(16, 16)
    for allow_unknown in (True, False):
        for lethal in (253, 255, 100):
            p = GlobalPlannerParams(allow_unknown=allow_unknown, lethal_cost=lethal,
                                    neutral_cost=50, cost_factor=3.0)
            got = traversal_costs(values, p)
            c = values.astype(float)
            want = np.where(values >= lethal, np.inf, 50 + 3.0 * c)
            if allow_unknown:
                want[values == 255] = 50 + 3.0 * (lethal - 1)
            np.testing.assert_array_equal(got, want)
            assert got.dtype == np.float64 and got.shape == values.shape
