"""Where exploring is wanted: inside ``~boundary`` (a polygon) and within ``~max_distance`` of
the robot's start.

The boundary is frontier_exploration's ``explore_boundary`` (a geometry_msgs/PolygonStamped of
its ExploreTask goal) given as a parameter: a list of [x, y] points [m] in the map's frame,
closed from the last point back to the first; an empty list is no boundary (frontier_exploration
then takes the whole map). A point is inside by the even-odd rule (frontier_exploration's
``pointInPolygon``: a ray from it crosses the edges an odd number of times); cells are judged by
their centres. ``max_distance`` 0 is no limit.

Outside the region unknown space is not worth exploring: it is no frontier's unknown side, adds
nothing to a goal's gain, and no frontier cell or goal lies there (:class:`Region`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..costmap.footprint import points_in_polygon
from ..costmap.grid import Costmap2D

ACCEPTED = ("[] (no boundary) or a list of at least 3 [x, y] points [m] in the map frame, "
            "finite, enclosing an area, its edges not crossing")


def polygon_problem(points) -> str:
    """What is wrong with ``points`` as a boundary ("" when nothing is): see ACCEPTED."""
    if isinstance(points, (str, bytes)) or not isinstance(points, (list, tuple)):
        return "not a list of points"
    if len(points) == 0:
        return ""
    for p in points:
        if (not isinstance(p, (list, tuple)) or len(p) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in p)):
            return f"the point {p!r} is not [x, y]"
        if not all(math.isfinite(v) for v in p):
            return f"the point {list(p)!r} is not finite"
    if len(points) < 3:
        return f"{len(points)} points"
    xy = np.asarray(points, dtype=float)
    crossing = crossing_edges(xy)
    if crossing:
        i, j, how = crossing
        return f"edge {i} {how} edge {j}"
    if abs(signed_area(xy)) < 1e-9:
        return "no area"
    return ""


def signed_area(xy: np.ndarray) -> float:
    """Area [m^2] of the polygon (n, 2) by the shoelace formula (> 0 counter-clockwise)."""
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def crossing_edges(xy: np.ndarray) -> tuple[int, int, str] | None:
    """The first pair of edges (i, j, "crosses" | "runs back along") that meet other than at
    their shared corner, or None. Edge i runs from point i to point i + 1 (the last one back
    to point 0)."""
    n = len(xy)
    a, b = xy, np.roll(xy, -1, axis=0)
    for i in range(n):
        for j in range(i + 1, n):
            adjacent = j == i + 1 or (i == 0 and j == n - 1)
            if adjacent:
                if _folds_back(a[i], b[i], a[j], b[j]):
                    return i, j, "runs back along"
            elif _segments_meet(a[i], b[i], a[j], b[j]):
                return i, j, "crosses"
    return None


def _cross(o, p, q) -> float:
    return float((p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0]))


def _on_segment(p, q, r) -> bool:
    """r, collinear with p-q, lies on the segment p-q."""
    return (min(p[0], q[0]) <= r[0] <= max(p[0], q[0])
            and min(p[1], q[1]) <= r[1] <= max(p[1], q[1]))


def _segments_meet(p1, p2, q1, q2) -> bool:
    d1, d2 = _cross(q1, q2, p1), _cross(q1, q2, p2)
    d3, d4 = _cross(p1, p2, q1), _cross(p1, p2, q2)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and 0 not in (d1, d2, d3, d4):
        return True
    return ((d1 == 0 and _on_segment(q1, q2, p1)) or (d2 == 0 and _on_segment(q1, q2, p2))
            or (d3 == 0 and _on_segment(p1, p2, q1)) or (d4 == 0 and _on_segment(p1, p2, q2)))


def _folds_back(p1, p2, q1, q2) -> bool:
    """Two consecutive edges sharing a corner overlap (the second turns back along the first),
    or one has no length."""
    e, f = np.subtract(p2, p1), np.subtract(q2, q1)
    if not e.any() or not f.any():
        return True
    return abs(e[0] * f[1] - e[1] * f[0]) < 1e-12 and float(np.dot(e, f)) < 0.0


def inside_polygon(wx, wy, polygon: np.ndarray) -> np.ndarray:
    """Whether each point (wx, wy) [m] is inside ``polygon`` (n, 2), by the even-odd rule."""
    wx, wy = np.broadcast_arrays(np.asarray(wx, dtype=float), np.asarray(wy, dtype=float))
    return points_in_polygon(wx, wy, polygon)


@dataclass(frozen=True)
class Region:
    """The boundary (n, 2) [m] (None: none) and the disc of ``max_distance`` [m] (0: none)
    around ``start`` (x, y) [m]."""

    boundary: np.ndarray | None = None
    start: np.ndarray | None = None
    max_distance: float = 0.0

    @classmethod
    def of(cls, boundary, max_distance: float, start=None) -> Region:
        poly = np.asarray(boundary, dtype=float).reshape(-1, 2) if len(boundary) else None
        return cls(poly, None if start is None else np.asarray(start[:2], dtype=float),
                   float(max_distance))

    @property
    def limited(self) -> bool:
        return self.boundary is not None or (self.max_distance > 0.0 and self.start is not None)

    def contains(self, wx, wy) -> np.ndarray:
        """Whether each world point [m] is in the region."""
        wx, wy = np.asarray(wx, dtype=float), np.asarray(wy, dtype=float)
        ok = np.ones(np.broadcast(wx, wy).shape, dtype=bool)
        if self.boundary is not None:
            ok &= inside_polygon(wx, wy, self.boundary)
        if self.max_distance > 0.0 and self.start is not None:
            ok &= np.hypot(wx - self.start[0], wy - self.start[1]) <= self.max_distance
        return ok

    def mask(self, grid: Costmap2D) -> np.ndarray | None:
        """(h, w) bool: the cells of ``grid`` whose centres are in the region; None when the
        region is unlimited (every cell)."""
        if not self.limited:
            return None
        my, mx = np.mgrid[0:grid.size_y, 0:grid.size_x]
        wx, wy = grid.map_to_world(mx, my)
        return self.contains(wx, wy)
