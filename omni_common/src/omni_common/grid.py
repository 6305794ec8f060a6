"""The geometry of a planar grid: where its cells lie in the world (no cell values, no ROS).

Cell (ix, iy) covers world x in [origin_x + ix res, origin_x + (ix + 1) res) and y likewise from
origin_y, as nav_msgs/OccupancyGrid, costmap_2d and GMapping lay cells out; an array of the grid
is indexed ``data[iy, ix]`` (row = y). World -> cell is the floor of the offset over the
resolution, cell -> world gives the cell's centre. The origin's rotation of an OccupancyGrid is
not applied (ROS's amcl, costmap_2d and map_server ignore it too).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GridGeometry:
    """``width`` x ``height`` cells of ``resolution`` [m/cell] from corner (origin_x, origin_y)."""

    origin_x: float  # [m] world x of the lower-left corner of cell (0, 0)
    origin_y: float  # [m]
    resolution: float  # [m/cell]
    width: int  # [cells] along x
    height: int  # [cells] along y

    def world_to_grid(self, x, y):
        """Continuous cell coordinates (gx, gy) of world points: cell (ix, iy) spans [ix, ix+1)."""
        return ((np.asarray(x) - self.origin_x) / self.resolution,
                (np.asarray(y) - self.origin_y) / self.resolution)

    def grid_to_world(self, gx, gy):
        """World (x, y) [m] of continuous cell coordinates (the inverse of world_to_grid)."""
        return (self.origin_x + np.asarray(gx) * self.resolution,
                self.origin_y + np.asarray(gy) * self.resolution)

    def world_to_cell(self, x, y):
        """Integer cell indices (ix, iy) (int64) of world points; they may lie off the grid."""
        gx, gy = self.world_to_grid(x, y)
        return np.floor(gx).astype(np.int64), np.floor(gy).astype(np.int64)

    def cell_to_world(self, ix, iy):
        """World (x, y) [m] of the centres of cells (ix, iy)."""
        return self.grid_to_world(np.asarray(ix) + 0.5, np.asarray(iy) + 0.5)

    def contains(self, ix, iy):
        """Mask of the cell indices that lie on the grid."""
        ix, iy = np.asarray(ix), np.asarray(iy)
        return (ix >= 0) & (iy >= 0) & (ix < self.width) & (iy < self.height)
