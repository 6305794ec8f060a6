"""The cost grid of costmap_2d: a uint8 array with a resolution and a world origin.

Cell (mx, my) covers world x in [origin_x + mx res, origin_x + (mx + 1) res) in the costmap's
global frame; the array is indexed ``data[my, mx]`` (row = y), as nav_msgs/OccupancyGrid.
"""
from __future__ import annotations

import numpy as np

from omni_common.grid import GridGeometry

from .costs import NO_INFORMATION


class Costmap2D:
    """A 2-D grid of costs [0..255] in a global frame (``map`` or ``odom``)."""

    def __init__(self, size_x: int, size_y: int, resolution: float, origin_x: float = 0.0,
                 origin_y: float = 0.0, default_value: int = 0):
        self.resolution = float(resolution)  # [m/cell]
        self.default_value = int(default_value)
        self.origin_x = float(origin_x)  # [m] world position of the grid's (0, 0) corner
        self.origin_y = float(origin_y)
        self.data = np.full((int(size_y), int(size_x)), self.default_value, dtype=np.uint8)

    @property
    def size_x(self) -> int:
        return self.data.shape[1]

    @property
    def size_y(self) -> int:
        return self.data.shape[0]

    def resize(self, size_x: int, size_y: int, resolution: float, origin_x: float,
               origin_y: float) -> None:
        self.resolution = float(resolution)
        self.origin_x, self.origin_y = float(origin_x), float(origin_y)
        self.data = np.full((int(size_y), int(size_x)), self.default_value, dtype=np.uint8)

    def reset(self) -> None:
        self.data.fill(self.default_value)

    @property
    def geometry(self) -> GridGeometry:
        """Where the cells lie now (a new value after ``resize`` or ``update_origin``)."""
        return GridGeometry(self.origin_x, self.origin_y, self.resolution, self.size_x,
                            self.size_y)

    def world_to_map(self, wx, wy):
        """Cell indices (mx, my) as int arrays and a mask of the points inside the grid."""
        g = self.geometry
        mx, my = g.world_to_cell(np.asarray(wx, dtype=float), np.asarray(wy, dtype=float))
        return mx, my, g.contains(mx, my)

    def map_to_world(self, mx, my):
        """World coordinates [m] of the centres of cells (mx, my)."""
        return self.geometry.cell_to_world(mx, my)

    def cost_at(self, wx, wy, outside: int = 255):
        """Cost of the cells under world points; ``outside`` for points off the grid."""
        mx, my, inside = self.world_to_map(wx, wy)
        out = np.full(np.shape(mx), outside, dtype=np.uint8)
        out[inside] = self.data[my[inside], mx[inside]]
        return out

    def update_origin(self, new_origin_x: float, new_origin_y: float) -> None:
        """Move the grid (rolling window), keeping the costs of the cells both grids share.

        The new origin is snapped to a whole number of cells from the old one, as costmap_2d.
        """
        dx, dy = (int(d) for d in self.geometry.world_to_cell(new_origin_x, new_origin_y))
        if dx == 0 and dy == 0:
            return
        old = self.data
        self.data = np.full_like(old, self.default_value)
        sy, sx = old.shape
        x0, x1 = max(0, dx), min(sx, sx + dx)
        y0, y1 = max(0, dy), min(sy, sy + dy)
        if x0 < x1 and y0 < y1:
            self.data[y0 - dy:y1 - dy, x0 - dx:x1 - dx] = old[y0:y1, x0:x1]
        self.origin_x += dx * self.resolution
        self.origin_y += dy * self.resolution

    def clear_square(self, x: float, y: float, size: float, invert: bool = False,
                     value: int = NO_INFORMATION) -> None:
        """Cells outside (``invert``: inside) the size x size [m] square centred on (x, y)
        become ``value`` (costmap_2d's CostmapLayer::clearArea: NO_INFORMATION)."""
        cx, cy = np.meshgrid(np.arange(self.size_x), np.arange(self.size_y))
        wx, wy = self.map_to_world(cx, cy)
        inside = (np.abs(wx - x) < size / 2.0) & (np.abs(wy - y) < size / 2.0)
        self.data[inside if invert else ~inside] = value
