"""The explore loop offline, without ROS: the :class:`~.explorer.Explorer` against a simulated
world, as the explore node drives it (tests and ``bench/explore_offline.py``).

- The world is a raster of occupied cells (``truth`` (h, w) bool, ``truth[iy, ix]``, cells of
  ``res`` [m], cell (0, 0)'s corner at ``origin`` [m]).
- The sensor is a 360-degree lidar of ``range_m``: cells along dense rays become free up to the
  first occupied cell, which becomes occupied (:func:`sense`). The map is what it saw, with no
  pose error (the SLAM's map, exact).
- move_base is a planner over the known map (the explorer's own path search, obstacles inflated
  as the global costmap's inflation layer) and a robot driving along its path at ``speed``: the
  goal succeeds within ``goal_tolerance``, is aborted after ``abort_cycles`` cycles without a
  path. As in the explore node, a goal sent stays move_base's until it ends or another is sent.
- One cycle is 1 / planner_frequency of simulated time: the robot drives (on the costmap of
  the last cycle's map), senses where it stopped, and the explorer plans.

Frames: the map frame is the raster's; poses (x, y, yaw) [m, m, rad]; times [s].
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ..costmap.costs import LETHAL_OBSTACLE, NO_INFORMATION, costs_from_occupancy
from ..costmap.grid import Costmap2D
from ..costmap.inflation_layer import inflation_cost
from ..grid_search import extract_path
from ..planner.global_planner import GlobalPlannerParams
from .explorer import Explorer
from .frontiers import map_grid
from .params import ExploreParams
from .selection import path_costs

INSCRIBED = 0.16  # [m] the omni footprint's inscribed radius (costmap_common_params.yaml)
INFLATION = 0.55  # [m] inflation_radius of the inflation layer
SCALING = 10.0  # [1/m] its cost_scaling_factor


def sense(truth: np.ndarray, known: np.ndarray, cx: float, cy: float,
          range_cells: float) -> None:
    """A 360-degree range sensor at cell coordinates (cx, cy) (cell (0, 0)'s corner at 0):
    ``known`` (int8 OccupancyGrid values) becomes 0 along dense rays up to the first cell of
    ``truth``, which becomes 100. Rays leaving the grid stop there."""
    h, w = truth.shape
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


def inflated(known: np.ndarray, res: float, origin) -> Costmap2D:
    """The global costmap of the known map: its occupied cells lethal, unknown ones unknown,
    the rest inflated (costmap_2d's inflation layer, unknown cells not inflated)."""
    h, w = known.shape
    cm = Costmap2D(w, h, res, float(origin[0]), float(origin[1]))
    data = costs_from_occupancy(known, 65)
    lethal = data == LETHAL_OBSTACLE
    if lethal.any():
        d = ndimage.distance_transform_edt(~lethal) * res
        near = (d <= INFLATION) & (data != NO_INFORMATION)
        data[near] = np.maximum(data[near], inflation_cost(d[near], INSCRIBED, SCALING))
    cm.data[:] = data
    return cm


@dataclass
class Run:
    """What one offline exploration did."""

    explorer: Explorer
    known: np.ndarray  # (h, w) int8 the final map
    t: float = 0.0  # [s] simulated
    completed: bool = False
    trail: list = field(default_factory=list)  # (x, y) [m] the robot's positions, each cycle
    goals: list = field(default_factory=list)  # (t, x, y) every goal sent
    step_s: list = field(default_factory=list)  # [s] wall time of each explorer step
    reasons: list = field(default_factory=list)  # (t, action, reason) of the decisions


class Loop:
    """The explore loop on ``truth`` from ``start`` (x, y, yaw) [m, m, rad] (module doc)."""

    def __init__(self, truth, res: float, origin, start, params: ExploreParams | None = None,
                 range_m: float = 4.5, speed: float = 0.4, goal_tolerance: float = 0.1,
                 abort_cycles: int = 3):
        self.truth, self.res, self.origin = truth, float(res), np.asarray(origin, float)
        self.params = params or ExploreParams()
        self.range_cells, self.speed, self.tol = range_m / res, speed, goal_tolerance
        self.abort_cycles = abort_cycles
        self.planner = GlobalPlannerParams()
        self.pose = np.asarray(start, dtype=float).copy()
        self.goal: np.ndarray | None = None  # move_base's goal (x, y) [m]
        self.no_path = 0
        self.run = Run(Explorer(self.params, self.planner),
                       np.full(truth.shape, -1, dtype=np.int8))
        self._sense()
        self.costmap = inflated(self.run.known, self.res, self.origin)

    @property
    def dt(self) -> float:
        return 1.0 / self.params.planner_frequency

    def _sense(self) -> None:
        c = (self.pose[:2] - self.origin) / self.res
        sense(self.truth, self.run.known, c[0], c[1], self.range_cells)

    def step(self) -> str:
        """One cycle: the robot drives for dt and senses, then the explorer plans. Returns the
        decision's action."""
        run, ex = self.run, self.run.explorer
        if self.goal is not None:
            self._drive(self.costmap)  # the costmap of the last cycle's map
            self._sense()
        costmap = self.costmap = inflated(run.known, self.res, self.origin)
        run.trail.append(self.pose[:2].copy())
        ex.add_pose(self.pose.copy())
        grid = map_grid(run.known, self.res, self.origin[0], self.origin[1])
        t0 = time.perf_counter()
        d = ex.plan(grid, costmap, self.pose, run.t, run.t)
        run.step_s.append(time.perf_counter() - t0)
        run.reasons.append((run.t, d.action, d.reason))
        if d.action == "goal":
            self.goal, self.no_path = d.goal[:2].copy(), 0
            run.goals.append((run.t, float(d.goal[0]), float(d.goal[1])))
        elif d.action == "complete":
            self.goal, run.completed = None, True
        run.t += self.dt
        return d.action

    def _drive(self, costmap: Costmap2D) -> None:
        """Along the least-cost path to the goal for speed * dt; the goal's end reported."""
        paths = path_costs(costmap, self.pose[:2], self.planner, self.goal.reshape(1, 2))
        mx, my, inside = costmap.world_to_map(self.goal[0], self.goal[1])
        if not inside or not np.isfinite(paths.g[my, mx]):
            self.no_path += 1
            if self.no_path >= self.abort_cycles:
                self._ended("aborted")
            return
        self.no_path = 0
        cells = extract_path(paths.parent, costmap.size_x, int(my) * costmap.size_x + int(mx))
        wx, wy = costmap.map_to_world(cells[:, 0], cells[:, 1])
        pts = np.concatenate([self.pose[None, :2], np.stack([wx, wy], 1)[1:-1],
                              self.goal[None, :]])
        seg = np.hypot(*np.diff(pts, axis=0).T)
        along = np.concatenate([[0.0], np.cumsum(seg)])
        s = min(self.speed * self.dt, along[-1])
        self.pose[0] = np.interp(s, along, pts[:, 0])
        self.pose[1] = np.interp(s, along, pts[:, 1])
        if along[-1] - s <= self.tol:
            self._ended("succeeded")

    def _ended(self, outcome: str) -> None:
        self.goal = None
        self.run.explorer.goal_ended(outcome, self.run.t)


def alternations(goals, within: int = 6, near: float = 1.0, away: float = 2.0) -> int:
    """Goals (t, x, y) that return within ``near`` [m] of one of the ``within`` goals before,
    the goal just before them more than ``away`` [m] from it: back and forth between places."""
    xy = np.array([g[1:] for g in goals], dtype=float).reshape(-1, 2)
    count = 0
    for i in range(2, len(xy)):
        for j in range(max(0, i - within), i - 1):
            if np.hypot(*(xy[i] - xy[j])) < near and np.hypot(*(xy[i - 1] - xy[j])) > away:
                count += 1
                break
    return count
