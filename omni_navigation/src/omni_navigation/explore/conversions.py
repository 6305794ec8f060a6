"""Messages <-> the explorer's core: occupancy grids to grids of classes or costs, frontiers to
visualization_msgs markers, progress to a JSON string."""
from __future__ import annotations

import json
import math

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA, String
from visualization_msgs.msg import Marker, MarkerArray

from omni_common.conversions import grid_from_msg

from ..costmap.costs import costs_from_published
from ..costmap.grid import Costmap2D
from .frontiers import map_grid

WORTH = ColorRGBA(0.1, 0.8, 0.2, 1.0)
DROPPED = ColorRGBA(0.6, 0.6, 0.6, 0.8)
GOAL = ColorRGBA(0.1, 0.4, 1.0, 1.0)
BOUNDARY = ColorRGBA(1.0, 0.5, 0.0, 1.0)


def _flat_origin(msg):
    """(data, resolution, (x, y)) of an OccupancyGrid; ValueError if malformed or rotated."""
    data, res, (ox, oy, yaw) = grid_from_msg(msg)
    if abs(math.remainder(yaw, 2.0 * math.pi)) > 1e-6:
        raise ValueError(f"grid origin is rotated by {yaw:.3f} rad (only 0 is supported)")
    return data, res, ox, oy


def classes_grid(msg) -> Costmap2D:
    """The frontier map: an OccupancyGrid (-1 / 0..100) as a grid of classes."""
    data, res, ox, oy = _flat_origin(msg)
    return map_grid(data, res, ox, oy)


def costs_grid(msg) -> Costmap2D:
    """A costmap published as OccupancyGrid (costmap_2d's translation) back to costs."""
    data, res, ox, oy = _flat_origin(msg)
    h, w = data.shape
    grid = Costmap2D(w, h, res, ox, oy)
    grid.data[:] = costs_from_published(data)
    return grid


def frontier_markers(frontiers, grid: Costmap2D, goal, frame: str, stamp,
                     boundary=None) -> MarkerArray:
    """One POINTS marker per frontier (cells of ``grid``; green: worth visiting, grey:
    dropped, with the reason in its namespace), a small sphere at each frontier's goal, a
    big one at the current goal (x, y) or None, and the ``boundary`` polygon (n, 2) [m], if
    given, as a closed orange line (namespace "boundary")."""
    out = MarkerArray()
    clear = Marker()
    clear.header.frame_id, clear.header.stamp = frame, stamp
    clear.action = Marker.DELETEALL
    out.markers.append(clear)
    for i, f in enumerate(frontiers):
        m = _marker(frame, stamp, "frontiers" if f.worth else f"dropped: {f.dropped}", i,
                    Marker.POINTS, f.resolution, WORTH if f.worth else DROPPED)
        xs, ys = grid.map_to_world(f.cells[:, 0], f.cells[:, 1])
        m.points = [Point(float(x), float(y), 0.0) for x, y in zip(xs, ys, strict=True)]
        out.markers.append(m)
        if f.goal is not None and f.worth:
            g = _marker(frame, stamp, "goals", i, Marker.SPHERE, 0.12, WORTH)
            g.pose.position = Point(float(f.goal[0]), float(f.goal[1]), 0.05)
            out.markers.append(g)
    if goal is not None:
        g = _marker(frame, stamp, "current goal", 0, Marker.SPHERE, 0.25, GOAL)
        g.pose.position = Point(float(goal[0]), float(goal[1]), 0.1)
        out.markers.append(g)
    if boundary is not None and len(boundary):
        b = _marker(frame, stamp, "boundary", 0, Marker.LINE_STRIP, 0.05, BOUNDARY)
        b.points = [Point(float(x), float(y), 0.0) for x, y in [*boundary, boundary[0]]]
        out.markers.append(b)
    return out


def _marker(frame, stamp, ns, mid, kind, scale, color) -> Marker:
    m = Marker()
    m.header.frame_id, m.header.stamp = frame, stamp
    m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = m.scale.z = scale
    m.color = color
    return m


def progress_msg(figures: dict) -> String:
    """The explorer's progress figures as JSON (floats to 3 decimals, inf as null)."""
    def value(v):
        if isinstance(v, float):
            return round(v, 3) if math.isfinite(v) else None
        return v
    return String(data=json.dumps({k: value(v) for k, v in figures.items()}))
