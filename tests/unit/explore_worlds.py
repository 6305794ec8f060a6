"""The grids and worlds of the exploration tests (test_navigation_explore*.py): ASCII maps,
their costmaps, and the whole explore loop against a simulated 360-degree sensor."""

import numpy as np

from omni_navigation.costmap import Costmap2D
from omni_navigation.costmap.costs import (
    costs_from_occupancy,
)
from omni_navigation.explore import ExploreParams, Explorer, map_grid, offline

RES = 0.05


def occupancy(rows):
    """'#' occupied (100), '.' free (0), '?' unknown (-1); the first row is the top (max y)."""
    val = {"#": 100, ".": 0, "?": -1}
    return np.array([[val[c] for c in row] for row in rows[::-1]], dtype=np.int8)


def costmap_of(occ):
    h, w = occ.shape
    cm = Costmap2D(w, h, RES)
    cm.data[:] = costs_from_occupancy(occ, 65)
    return cm


def corridor():
    """A 1.2 m corridor (24 free cells across) explored up to x = 2 m, unknown beyond."""
    rows = ["#" * 60] + ["." * 40 + "?" * 20] * 24 + ["#" * 60]
    return occupancy(rows)


def world(rows, scale):
    truth = np.array([[c == "#" for c in r] for r in rows[::-1]])
    return np.kron(truth, np.ones((scale, scale), dtype=bool))


def sense(truth, known, x, y, range_cells):
    """A 360-degree range sensor at (x, y) [m]: cells along dense rays become free up to the
    first wall cell, which becomes occupied (omni_navigation.explore.offline.sense)."""
    offline.sense(truth, known, x / RES, y / RES, range_cells)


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


def open_world():
    """A 4 x 3 m room (x 13..17 m, y 13.5..16.5 m, walls 0.15 m) open to the east, in a
    30 x 30 m empty world."""
    truth = np.zeros((600, 600), dtype=bool)
    truth[270:273, 260:340] = truth[327:330, 260:340] = truth[270:330, 260:263] = True
    return truth
