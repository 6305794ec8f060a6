"""Where to go for each frontier, at what path cost, for what gain; the score that ranks them.

- Paths come from one Dijkstra expansion from the robot over the path costmap with the global
  planner's traversal costs (``neutral_cost + cost_factor * cost``, lethal and inscribed cells
  impassable) through known cells only: a frontier is reachable when the known map connects
  it to the robot, and its path keeps off the walls as move_base's plan will. A frontier's
  path cost is the length [m] of that least-cost path to its goal: what the robot will drive.
- A frontier's goal is the reachable free cell within ``clearance`` + 2 cells of its cells
  (a band in front of it; in the region to explore) nearest its middle (the frontier cell
  nearest its centroid), preferring cells at least ``clearance`` from unknown space: the robot
  stops short of what it cannot see yet, in front of the frontier, where the lidar sees across
  it.
- The gain is the unknown area in view from the goal (:mod:`.gain`), through obstacles grown by
  one cell (a ray may not slip between two diagonal wall cells).
- The score is ``potential_scale * path_cost - gain_scale * gain``: lower is better.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numba
import numpy as np
from scipy import ndimage

from ..costmap.costs import FREE_SPACE, LETHAL_OBSTACLE, NO_INFORMATION
from ..costmap.grid import Costmap2D
from ..grid_search import Expansion, extract_path, search, search_targets
from ..planner.global_planner import GlobalPlannerParams, traversal_costs
from .frontiers import FOUR, Classes, Frontier
from .gain import visible_unknown_area

START_RADIUS = 0.2  # [m] around the robot, inflated cells are passable (to leave a wall)


@dataclass
class PathField:
    """The least-cost paths from the robot to every cell of ``costmap``."""

    costmap: Costmap2D
    g: np.ndarray  # (h, w) cost to come, in metres of free-space travel; inf: unreachable
    parent: np.ndarray  # (h * w,) predecessor (flat index, -1: none)

    def length_to(self, x: float, y: float) -> float:
        """Length [m] of the path to the cell under (x, y); inf when unreachable."""
        mx, my, inside = self.costmap.world_to_map(x, y)
        if not inside or not np.isfinite(self.g[my, mx]):
            return np.inf
        cells = extract_path(self.parent, self.costmap.size_x, int(my) * self.costmap.size_x
                             + int(mx))
        steps = np.diff(cells, axis=0)
        return float(np.hypot(steps[:, 0], steps[:, 1]).sum()) * self.costmap.resolution


def fill_unknown_from_map(costmap: Costmap2D, grid: Costmap2D, classes: Classes) -> None:
    """Write into ``costmap``'s unknown cells what the frontier map knows of them: free there is
    free space, occupied lethal. The path costmap (move_base's global costmap) follows the map a
    few updates behind, more so on a loaded machine; a frontier lies where the map has just
    become known, so in a lagging costmap the cells up to it are still unknown and every
    frontier looked unreachable (exploration ended early)."""
    iy, ix = np.nonzero(costmap.data == NO_INFORMATION)
    wx, wy = costmap.map_to_world(ix, iy)
    mx, my, inside = grid.world_to_map(wx, wy)
    iy, ix, mx, my = iy[inside], ix[inside], mx[inside], my[inside]
    free, occupied = classes.free[my, mx], classes.occupied[my, mx]
    costmap.data[iy[free], ix[free]] = FREE_SPACE
    costmap.data[iy[occupied], ix[occupied]] = LETHAL_OBSTACLE


def _search_costs(costmap: Costmap2D, start_xy, planner: GlobalPlannerParams):
    """(traversal costs, start cell (x, y) or None off the grid) of the path search: the
    global planner's costs through known cells only; round the start, inflated cells are
    passable at the dearest cost (to leave a wall)."""
    p = dataclasses.replace(planner, allow_unknown=False)
    cost = traversal_costs(costmap.data, p)
    sx, sy, inside = costmap.world_to_map(start_xy[0], start_xy[1])
    if not inside:
        return cost, None
    finite = cost[np.isfinite(cost)]
    worst = float(finite.max()) if finite.size else float(p.neutral_cost)
    r = int(np.ceil(START_RADIUS / costmap.resolution))
    y0, y1 = max(0, sy - r), min(costmap.size_y, sy + r + 1)
    x0, x1 = max(0, sx - r), min(costmap.size_x, sx + r + 1)
    yy, xx = np.mgrid[y0:y1, x0:x1]
    disc = (xx - sx) ** 2 + (yy - sy) ** 2 <= r * r
    window = cost[y0:y1, x0:x1]
    inscribed = costmap.data[y0:y1, x0:x1] < 254  # lethal cells stay impassable
    window[disc & ~np.isfinite(window) & inscribed] = worst
    cost[sy, sx] = p.neutral_cost
    return cost, (int(sx), int(sy))


def path_costs(costmap: Costmap2D, start_xy, planner: GlobalPlannerParams,
               targets: np.ndarray | None = None) -> PathField:
    """Least-cost paths from ``start_xy`` to every cell of ``costmap`` through known cells
    (none reachable if the start is off the grid); with ``targets`` (world points (n, 2) [m])
    to the cells under them only (and the cells on their paths): the search stops once it
    settled them (:func:`..grid_search.search_targets`), g elsewhere is not final."""
    cost, start = _search_costs(costmap, start_xy, planner)
    if start is None:
        return PathField(costmap, np.full(costmap.data.shape, np.inf),
                         np.full(costmap.data.size, -1))
    if targets is None:
        g, parent = search(cost, start, None)
    else:
        t = np.asarray(targets, dtype=float).reshape(-1, 2)
        mx, my, inside = costmap.world_to_map(t[:, 0], t[:, 1])
        g, parent = search_targets(cost, start, np.stack([mx[inside], my[inside]], axis=1))
    return PathField(costmap, g.reshape(costmap.data.shape) * costmap.resolution /
                     planner.neutral_cost, parent)


class PathSearch:
    """The least-cost paths from the robot through the path costmap (as :func:`path_costs`),
    worked out only as far as they are asked for: a Dijkstra carried on on demand
    (:class:`..grid_search.Expansion`). Which cells it reaches is known before it runs."""

    def __init__(self, costmap: Costmap2D, start_xy, planner: GlobalPlannerParams):
        self.costmap = costmap
        cost, start = _search_costs(costmap, start_xy, planner)
        self.start = start
        self.expansion = Expansion(cost, start if start is not None else (-1, -1))

    def _cells(self, x, y):
        mx, my, inside = self.costmap.world_to_map(np.atleast_1d(x), np.atleast_1d(y))
        return np.asarray(mx), np.asarray(my), np.asarray(inside, dtype=bool)

    def reaches(self, x, y) -> np.ndarray:
        """Whether a path reaches the cell under each world point (n,) [m]."""
        mx, my, inside = self._cells(x, y)
        out = np.zeros(mx.shape, dtype=bool)
        out[inside] = self.expansion.reachable[my[inside], mx[inside]]
        return out

    def lower_bound(self, x, y) -> np.ndarray:
        """A length [m] no path to the cell under each world point is shorter than: the
        straight line between the start's cell and its cell (inf off the grid)."""
        mx, my, inside = self._cells(x, y)
        if self.start is None:
            return np.full(mx.shape, np.inf)
        d = np.hypot(mx - self.start[0], my - self.start[1]) * self.costmap.resolution
        return np.where(inside, d, np.inf)

    def settle(self, points: np.ndarray) -> None:
        """Work out the paths to the cells under world points (n, 2) [m]."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        mx, my, inside = self._cells(pts[:, 0], pts[:, 1])
        self.expansion.settle(np.stack([mx[inside], my[inside]], axis=1))

    def length_to(self, x: float, y: float) -> float:
        """Length [m] of the least-cost path to the cell under (x, y); inf when unreachable."""
        if not self.reaches(x, y)[0]:
            return np.inf
        self.settle(np.array([[x, y]]))
        mx, my, _ = self.costmap.world_to_map(x, y)
        cells = extract_path(self.expansion.parent, self.costmap.size_x,
                             int(my) * self.costmap.size_x + int(mx))
        steps = np.diff(cells, axis=0)
        return float(np.hypot(steps[:, 0], steps[:, 1]).sum()) * self.costmap.resolution


def sample(values: np.ndarray, grid: Costmap2D, wx, wy, outside=np.inf) -> np.ndarray:
    """``values`` (on ``grid``'s cells) at world points; ``outside`` off the grid."""
    mx, my, inside = grid.world_to_map(wx, wy)
    out = np.full(np.shape(mx), outside, dtype=float)
    out[inside] = values[my[inside], mx[inside]]
    return out


@dataclass
class GoalBand:
    """The candidate goal cells of the frontiers: free cells within ``clearance`` + 2 cells of a
    frontier cell (in the region to explore), each with its frontier's label (nearest frontier
    cell), its world point [m] and whether it is nearer than ``clearance`` to unknown space."""

    lab: np.ndarray  # (n,) int, 1..number of frontiers
    wx: np.ndarray  # (n,) [m]
    wy: np.ndarray
    short: np.ndarray  # (n,) bool

    @property
    def points(self) -> np.ndarray:
        return np.stack([self.wx, self.wy], axis=1)


def goal_band(labels: np.ndarray, grid: Costmap2D, classes: Classes, clearance: float,
              allowed: np.ndarray | None = None) -> GoalBand:
    """The candidate goal cells of the frontiers numbered in ``labels`` (see GoalBand); only
    on ``allowed`` cells (h, w) bool, if given."""
    res = grid.resolution
    d_front, nearest = near_labels(labels, clearance / res + 2.0)
    band = classes.free & (d_front * res <= clearance + 2.0 * res)
    if allowed is not None:
        band &= allowed
    by, bx = np.nonzero(band)
    lab = nearest[by, bx]
    wx, wy = grid.map_to_world(bx, by)
    if clearance > 0.0:
        short = near_unknown(classes.unknown, bx, by, res, clearance)
    else:
        short = np.zeros(len(by), dtype=bool)
    keep = lab > 0
    return GoalBand(lab[keep], wx[keep], wy[keep], short[keep])


def near_labels(labels: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """(distance [cells] to the nearest labelled cell (``labels`` > 0), that cell's label)
    at every cell within ``radius`` cells of one (elsewhere inf and 0): the Euclidean
    distance transform of the unlabelled cells and its nearest cell's label, worked out in the
    square round each labelled cell only. Among equally near labelled cells the lowest label
    wins (the whole-grid transform picks one of them by its scan order)."""
    d2, lab = _stamp_nearest(np.ascontiguousarray(labels, dtype=np.int64),
                             int(np.ceil(radius)) + 1)
    d = np.sqrt(d2.astype(np.float64))
    d[lab == 0] = np.inf
    return d, lab


@numba.njit(cache=True)
def _stamp_nearest(labels, r):
    h, w = labels.shape
    big = np.iinfo(np.int64).max
    d2 = np.full((h, w), big, dtype=np.int64)
    lab = np.zeros((h, w), dtype=np.int64)
    for y in range(h):
        for x in range(w):
            k = labels[y, x]
            if k <= 0:
                continue
            for yy in range(max(0, y - r), min(h, y + r + 1)):
                for xx in range(max(0, x - r), min(w, x + r + 1)):
                    e = (xx - x) ** 2 + (yy - y) ** 2
                    if e < d2[yy, xx] or (e == d2[yy, xx] and k < lab[yy, xx]):
                        d2[yy, xx] = e
                        lab[yy, xx] = k
    return d2, lab


def near_unknown(unknown: np.ndarray, ix: np.ndarray, iy: np.ndarray, res: float,
                 clearance: float) -> np.ndarray:
    """Whether an ``unknown`` cell lies nearer than ``clearance`` [m] (centre to centre, cells
    of ``res`` [m]) to each cell (ix, iy): the distance transform of the unknown cells below
    ``clearance``, looked up in the square round each cell only (at least one cell unknown)."""
    return _near(np.ascontiguousarray(unknown, dtype=np.bool_), np.asarray(ix, np.int64),
                 np.asarray(iy, np.int64), float(res), float(clearance))


@numba.njit(cache=True)
def _near(unknown, ix, iy, res, clearance):
    h, w = unknown.shape
    r = int(np.ceil(clearance / res)) + 1
    out = np.zeros(ix.shape[0], dtype=np.bool_)
    for i in range(ix.shape[0]):
        x, y = ix[i], iy[i]
        for yy in range(max(0, y - r), min(h, y + r + 1)):
            for xx in range(max(0, x - r), min(w, x + r + 1)):
                if unknown[yy, xx] and \
                        np.sqrt(float((xx - x) ** 2 + (yy - y) ** 2)) * res < clearance:
                    out[i] = True
                    break
            if out[i]:
                break
    return out


def assign_goals(frontiers: list[Frontier], labels: np.ndarray, grid: Costmap2D,
                 classes: Classes, paths: PathSearch, clearance: float,
                 allowed: np.ndarray | None = None, band: GoalBand | None = None,
                 min_size: float = 0.0) -> None:
    """Set the ``goal`` of each frontier of at least ``min_size`` [m] (left None when no path
    reaches it, and for smaller ones); goals only on ``allowed`` cells (h, w) bool, if given
    (the region to explore). ``band``: :func:`goal_band` of the same arguments, if it was
    worked out already. The paths' lengths are :func:`price`'s."""
    if not frontiers:
        return
    if band is None:
        band = goal_band(labels, grid, classes, clearance, allowed)
    wanted = np.array([f.size >= min_size for f in frontiers])
    reach = paths.reaches(band.wx, band.wy) & wanted[band.lab - 1]
    lab, short, wx, wy = band.lab[reach], band.short[reach], band.wx[reach], band.wy[reach]
    middle = np.array([middle_point(f, grid) if w else (np.nan, np.nan)
                       for f, w in zip(frontiers, wanted, strict=True)]).reshape(-1, 2)
    d_mid = np.hypot(wx - middle[lab - 1, 0], wy - middle[lab - 1, 1])
    order = np.lexsort((d_mid, short, lab))
    first = order[np.r_[True, np.diff(lab[order]) != 0]] if len(order) else order
    for i in first:
        f = frontiers[int(lab[i]) - 1]
        f.goal = np.array([wx[i], wy[i]])


def middle_point(f: Frontier, grid: Costmap2D) -> np.ndarray:
    """The frontier cell nearest the frontier's centroid [m]."""
    wx, wy = grid.map_to_world(f.cells[:, 0], f.cells[:, 1])
    i = int(np.argmin(np.hypot(wx - f.centroid[0], wy - f.centroid[1])))
    return np.array([wx[i], wy[i]])


def assign_gains(frontiers: list[Frontier], grid: Costmap2D, classes: Classes,
                 sensor_range: float) -> None:
    """Set the ``gain`` [m^2] of every frontier that has a goal."""
    with_goal = [f for f in frontiers if f.goal is not None]
    if not with_goal:
        return
    res = grid.resolution
    blocked = ndimage.binary_dilation(classes.occupied, structure=FOUR)
    goals = np.array([f.goal[:2] for f in with_goal], dtype=float)
    pts = np.stack(grid.geometry.world_to_grid(goals[:, 0], goals[:, 1]), axis=1)
    area = visible_unknown_area(classes.unknown, blocked, pts, sensor_range / res)
    for f, a in zip(with_goal, area, strict=True):
        f.gain = float(a) * res * res


def drop(frontiers: list[Frontier], min_frontier_size: float, min_gain: float) -> None:
    """Set ``dropped`` of the frontiers too small, with no reachable goal or too little gain."""
    for f in frontiers:
        if f.size < min_frontier_size:
            f.dropped = "small"
        elif f.goal is None:
            f.dropped = "unreachable"
        elif f.gain < min_gain:
            f.dropped = "no gain"


def price(frontiers: list[Frontier], paths: PathSearch, potential_scale: float,
          gain_scale: float, first: list[Frontier] = ()) -> None:
    """Set ``path_cost`` and ``cost`` (``potential_scale * path_cost - gain_scale * gain``,
    lower is better) of the frontiers (each with a goal) that could be the cheapest, and of
    ``first``; the others keep inf. A frontier's cost is at least its straight-line bound
    (``potential_scale`` x the straight line to its goal - ``gain_scale`` x its gain), so
    the paths are worked out for ``first`` and the frontier of least bound, then for every
    frontier whose bound is not above the cheapest cost found: the cheapest frontier (the
    first of the list among equals) is the same as with every frontier priced, and the search
    stops at the distance its cost needs instead of covering the known map."""
    if not frontiers:
        return
    goals = np.array([f.goal for f in frontiers], dtype=float).reshape(-1, 2)
    gains = np.array([f.gain for f in frontiers], dtype=float)
    line = paths.lower_bound(goals[:, 0], goals[:, 1]) * (1.0 - 1e-9)  # rounding
    bound = (potential_scale * line if potential_scale > 0.0 else 0.0) - gain_scale * gains
    members = {id(f) for f in first}
    chosen = [k for k, f in enumerate(frontiers) if id(f) in members]
    chosen.append(int(np.argmin(bound)))
    priced = set()
    for _ in range(2):
        batch = sorted(set(chosen) - priced)
        paths.settle(goals[batch])
        for k in batch:
            f = frontiers[k]
            f.path_cost = paths.length_to(f.goal[0], f.goal[1])
            f.cost = potential_scale * f.path_cost - gain_scale * f.gain
        priced |= set(batch)
        cheapest = min(frontiers[k].cost for k in priced)
        chosen = [k for k in range(len(frontiers)) if bound[k] <= cheapest]
