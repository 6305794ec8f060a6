"""A navfn / global_planner-like global planner: Dijkstra or A* over the global costmap.

Per-cell traversal cost from the costmap value c (global_planner's names):
``neutral_cost + cost_factor * c`` for c < lethal_cost; unknown cells (255) cost
``neutral_cost + cost_factor * (lethal_cost - 1)`` when allow_unknown, else they are impassable,
as are cells with c >= lethal_cost. navfn's fixed values are neutral 50, factor 0.8, lethal 253.

The path: with ``use_grid_path`` it steps from cell centre to cell centre back along the search
tree; without (global_planner's default, and navfn's only way), it descends the interpolated
gradient of the potential (the cost-to-come) from the goal half a cell at a time, falling back to
the grid path where the descent does not reach the start. ``potential`` keeps the last
potential for the planners' ``potential`` topic (navfn with visualize_potential, global_planner
with publish_potential). Here the potential is 8-connected Dijkstra (or A*) on cell costs:
``use_quadratic``, ``old_navfn_behavior`` and the ``planner_window_*`` are accepted for
compatibility and change nothing (the whole costmap is searched).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from omni_common.params import Params, param
from omni_common.se2 import wrap_angle

from ..costmap.costs import NO_INFORMATION
from ..costmap.grid import Costmap2D
from ..grid_search import extract_path, gradient_path, search

ORIENTATION_MODES = {0: "None", 1: "Forward", 2: "Interpolate", 3: "ForwardThenInterpolate",
                     4: "Backward", 5: "Leftward", 6: "Rightward"}


@dataclass(frozen=True)
class GlobalPlannerParams(Params):
    allow_unknown: bool = param(True, doc='plan through unknown cells')
    default_tolerance: float = param(0.0, ge=0.0, unit="m",
            doc='plan to the nearest reachable cell this close to a goal')
    use_dijkstra: bool = param(True, doc='Dijkstra; false: A*')
    neutral_cost: int = param(50, gt=0, doc='cost of a free cell')
    cost_factor: float = param(3.0, ge=0.0, doc='cost per unit of costmap value')
    lethal_cost: int = param(253, ge=1, le=255,
                             doc='costmap values from here on are impassable')
    orientation_mode: int = param(0, ge=0, le=6, doc="the plan's headings: " + ", ".join(
        f"{mode} {name}" for mode, name in ORIENTATION_MODES.items()))
    orientation_window_size: int = param(1, ge=1,
                                         doc='poses averaged for ForwardThenInterpolate')
    visualize_potential: bool = param(False, doc='navfn: publish ~NavfnROS/potential')
    publish_potential: bool = param(True, doc='global_planner: publish ~GlobalPlanner/potential')
    publish_scale: int = param(100, ge=1, le=100, doc="the potential grid's largest value")
    use_grid_path: bool = param(False,
            doc='cell centre to cell centre; false: gradient descent of the potential')
    use_quadratic: bool = param(True, doc='accepted, changes nothing here')
    old_navfn_behavior: bool = param(False, doc='accepted, changes nothing here')
    planner_window_x: float = param(0.0, ge=0.0, unit="m",
                                    doc='accepted, changes nothing here (the whole costmap)')
    planner_window_y: float = param(0.0, ge=0.0, unit="m",
                                    doc='accepted, changes nothing here (the whole costmap)')
    planner_costmap_publish_frequency: float = param(0.0, ge=0.0, unit="Hz",
                                                     doc='accepted, changes nothing here')


NAVFN_FIXED = {"neutral_cost": 50, "cost_factor": 0.8, "lethal_cost": 253,
               "use_grid_path": False, "publish_potential": False}


@dataclass
class PlanResult:
    ok: bool
    poses: np.ndarray  # (n, 3) x [m], y [m], yaw [rad] in the costmap's frame
    cost: float = np.inf
    reason: str = ""  # why no plan: "start off the map", "goal off the map", ...
    reached_goal: bool = True  # False: it ends at the reachable cell nearest the goal


def traversal_costs(costs: np.ndarray, p: GlobalPlannerParams) -> np.ndarray:
    """Per-cell traversal costs (float64, inf = impassable) of costmap values (uint8), through
    a table of the 256 values: one pass over the grid (a 100 m map has 4 million cells), in a
    kernel that lets go of the GIL (move_base's control loop runs beside the planner)."""
    table = p.neutral_cost + p.cost_factor * np.arange(256, dtype=np.float64)
    table[p.lethal_cost:] = np.inf
    if p.allow_unknown:
        table[NO_INFORMATION] = p.neutral_cost + p.cost_factor * (p.lethal_cost - 1)
    values = np.ascontiguousarray(costs, dtype=np.uint8)
    return _looked_up(table, values.reshape(-1)).reshape(values.shape)


@numba.njit(cache=True, nogil=True)
def _looked_up(table, values):
    out = np.empty(values.shape[0], dtype=np.float64)
    for i in range(values.shape[0]):
        out[i] = table[values[i]]
    return out


class GlobalPlanner:
    def __init__(self, params: GlobalPlannerParams | None = None):
        self.params = (params or GlobalPlannerParams()).validate()
        self.potential: np.ndarray | None = None  # (H, W) of the last plan, inf = not reached

    def make_plan(self, costmap: Costmap2D, start, goal, tolerance: float | None = None):
        """Plan from pose start to pose goal (x, y, yaw) in the costmap's frame."""
        p = self.params
        tol = p.default_tolerance if tolerance is None else tolerance
        sx, sy, s_in = costmap.world_to_map(start[0], start[1])
        gx, gy, g_in = costmap.world_to_map(goal[0], goal[1])
        empty = np.zeros((0, 3))
        if not s_in:
            return PlanResult(False, empty, reason="start off the map")
        if not g_in and tol <= 0.0:
            return PlanResult(False, empty, reason="goal off the map")
        cost = traversal_costs(costmap.data, p)
        cost[sy, sx] = p.neutral_cost  # the robot's own cell is never an obstacle
        goal_free = bool(g_in and np.isfinite(cost[gy, gx]))
        g, parent = search(cost, (sx, sy), (gx, gy) if goal_free else None,
                           use_astar=not p.use_dijkstra)
        w = costmap.size_x
        target = int(gy) * w + int(gx) if goal_free and np.isfinite(g[gy * w + gx]) else None
        if target is None and tol > 0.0:
            if goal_free:  # the early-stopped search did not reach it: expand everything
                g, parent = search(cost, (sx, sy), None)
            target = self._nearest_reached(costmap, g, goal, tol)
        self.potential = g.reshape(costmap.data.shape)
        if target is None:
            if not g_in:
                return PlanResult(False, empty, reason="goal off the map")
            if not goal_free:
                return PlanResult(False, empty, reason="goal in an obstacle")
            return PlanResult(False, empty, reason="no path (goal unreachable)")
        cells = self._path_cells(parent, w, target, (int(sx), int(sy)))
        wx, wy = costmap.map_to_world(cells[:, 0], cells[:, 1])
        xy = np.stack([wx, wy], axis=1)
        xy[0] = start[0], start[1]
        reached = target == int(gy) * w + int(gx)
        if reached:
            xy[-1] = goal[0], goal[1]
        return PlanResult(True, self._orient(xy, start[2], goal[2]), float(g[target]),
                          reached_goal=reached)

    def _path_cells(self, parent, w, target, start) -> np.ndarray:
        """Cells (float where interpolated) from the start to ``target`` (a flat index)."""
        grid = extract_path(parent, w, target)
        if self.params.use_grid_path or len(grid) < 3:
            return grid
        path = gradient_path(self.potential, start, (target % w, target // w))
        return grid if path is None else path

    def _nearest_reached(self, costmap, g, goal, tol):
        """Index of the reached cell within the tol square around the goal nearest to it."""
        res = costmap.resolution
        x0, y0, _ = costmap.world_to_map(goal[0] - tol, goal[1] - tol)
        x1, y1, _ = costmap.world_to_map(goal[0] + tol, goal[1] + tol)
        xs = np.arange(max(0, x0), min(costmap.size_x, x1 + 1))
        ys = np.arange(max(0, y0), min(costmap.size_y, y1 + 1))
        if xs.size == 0 or ys.size == 0:
            return None
        cx, cy = np.meshgrid(xs, ys)
        idx = cy * costmap.size_x + cx
        reached = np.isfinite(g[idx])
        if not reached.any():
            return None
        wx, wy = costmap.map_to_world(cx, cy)
        d = np.hypot(wx - goal[0], wy - goal[1])
        d[~reached] = np.inf
        if d.min() > tol + res:
            return None
        return int(idx.flat[int(np.argmin(d))])

    def _orient(self, xy: np.ndarray, start_yaw: float, goal_yaw: float) -> np.ndarray:
        n = len(xy)
        mode = self.params.orientation_mode
        yaw = np.zeros(n)
        if n > 1:
            d = np.diff(xy, axis=0)
            fwd = np.arctan2(d[:, 1], d[:, 0])
            fwd = np.append(fwd, fwd[-1])
        else:
            fwd = np.array([goal_yaw])
        offsets = {1: 0.0, 3: 0.0, 4: np.pi, 5: np.pi / 2, 6: -np.pi / 2}
        if mode in offsets:
            yaw = wrap_angle(fwd + offsets[mode])
        elif mode == 2:
            t = np.linspace(0.0, 1.0, n)
            yaw = wrap_angle(start_yaw + t * wrap_angle(goal_yaw - start_yaw))
        if mode == 3:
            k = min(self.params.orientation_window_size, n)
            t = np.linspace(0.0, 1.0, k)
            a0 = yaw[n - k]
            yaw[n - k:] = wrap_angle(a0 + t * wrap_angle(goal_yaw - a0))
        yaw = np.asarray(yaw, dtype=float)
        yaw[-1] = goal_yaw
        return np.column_stack([xy, yaw])
