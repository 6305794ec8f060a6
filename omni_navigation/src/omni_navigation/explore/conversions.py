"""Messages <-> the explorer's core: occupancy grids to grids of classes or costs (kept up to date
from whole grids and their map_msgs/OccupancyGridUpdate windows, :class:`LiveGrid`), frontiers
to visualization_msgs markers, progress to a JSON string."""
from __future__ import annotations

import json
import math

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA, String
from visualization_msgs.msg import Marker, MarkerArray

from omni_common.conversions import grid_from_msg
from omni_common.grid_diff import changed_window, check_fits

from ..costmap.conversions import update_from_msg
from ..costmap.grid import Costmap2D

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


class LiveGrid:
    """The latest grid of a topic and its ``_updates``, converted cell by cell with ``convert``
    (int8 occupancy (h, w) -> uint8 (h, w)) only where it changed: a window converts its cells,
    a whole grid of the kept size and origin the cells that differ (none for the same grid
    again), any other grid every cell (explore_lite's Costmap2DClient applies costmap_updates
    the same way; it converts every cell of each whole costmap). Not thread-safe: the node
    locks."""

    def __init__(self, convert):
        self.convert = convert
        self.raw = None  # int8 occupancy (h, w) as received
        self.grid: Costmap2D | None = None  # its conversion
        self.frame, self.stamp = "", 0.0  # of the latest message [s]
        self._snapshot: Costmap2D | None = None  # handed out, while nothing changed since

    def full(self, msg) -> None:
        """A whole grid (nav_msgs/OccupancyGrid); ValueError if malformed or rotated."""
        data, res, ox, oy = _flat_origin(msg)
        g = self.grid
        if g is not None and self.raw.shape == data.shape and \
                (g.resolution, g.origin_x, g.origin_y) == (res, ox, oy):
            window = changed_window(self.raw, data)
            if window is not None:
                x0, y0, x1, y1 = window
                self._write(x0, y0, data[y0:y1, x0:x1])
        else:
            h, w = data.shape
            self.raw, self.grid = data, Costmap2D(w, h, res, ox, oy)
            self.grid.data[:] = self.convert(data)
            self._snapshot = None
        self.frame, self.stamp = msg.header.frame_id, msg.header.stamp.to_sec()

    def update(self, msg) -> None:
        """A window (map_msgs/OccupancyGridUpdate) of the kept grid; ValueError when there is
        none yet, or the window is malformed or does not fit it."""
        x, y, data = update_from_msg(msg)
        if self.grid is None:
            raise ValueError("an update before any grid")
        check_fits(x, y, data.shape, self.raw.shape)
        self._write(x, y, data)
        if not msg.header.stamp.is_zero():
            self.stamp = msg.header.stamp.to_sec()

    def _write(self, x, y, data) -> None:
        h, w = data.shape
        self.raw[y:y + h, x:x + w] = data
        self.grid.data[y:y + h, x:x + w] = self.convert(data)
        self._snapshot = None

    def snapshot(self) -> Costmap2D | None:
        """A copy of the grid for the planner (the same copy again while nothing changed)."""
        if self._snapshot is None and self.grid is not None:
            g = self.grid
            self._snapshot = Costmap2D(g.size_x, g.size_y, g.resolution, g.origin_x, g.origin_y)
            self._snapshot.data[:] = g.data
        return self._snapshot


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
