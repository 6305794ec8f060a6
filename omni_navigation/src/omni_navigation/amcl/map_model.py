"""The occupancy map as AMCL sees it: occupied / free / unknown cells and world <-> cell indices.

Cell (row i, column j) covers world x in [origin_x + j * res, origin_x + (j + 1) * res) and
y in [origin_y + i * res, ...), as nav_msgs/OccupancyGrid (row-major from the origin; the origin's
rotation is ignored, as ROS amcl does). Values follow OccupancyGrid: -1 unknown, 0..100 occupancy
probability [%]; a cell is occupied at >= 65 and free at <= 19 (map_server's occupied_thresh 0.65
and free_thresh 0.196), so trinary maps (0 / 100 / -1) read exactly as in ROS amcl.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.grid import GridGeometry

OCCUPIED_MIN = 65  # [%]
FREE_MAX = 19  # [%]


@dataclass(frozen=True)
class OccupancyMap:
    """An occupancy grid in the global frame. ``data`` is (height, width) int8, rows along +y."""

    data: np.ndarray
    resolution: float  # [m/cell]
    origin_x: float = 0.0  # [m] world x of the lower-left corner of cell (0, 0)
    origin_y: float = 0.0  # [m]

    def __post_init__(self):
        if self.data.ndim != 2 or self.data.size == 0:
            raise ValueError(f"map data must be a non-empty 2-D grid, got shape {self.data.shape}")
        if not self.resolution > 0.0:
            raise ValueError(f"map resolution must be > 0, got {self.resolution}")

    @property
    def height(self) -> int:
        return int(self.data.shape[0])

    @property
    def width(self) -> int:
        return int(self.data.shape[1])

    @property
    def geometry(self) -> GridGeometry:
        return GridGeometry(self.origin_x, self.origin_y, self.resolution, self.width,
                            self.height)

    @property
    def occupied(self) -> np.ndarray:
        return self.data >= OCCUPIED_MIN

    @property
    def free(self) -> np.ndarray:
        return (self.data >= 0) & (self.data <= FREE_MAX)

    def world_to_cell(self, x, y):
        """(row, col) integer indices of world points (may be off the map)."""
        col, row = self.geometry.world_to_cell(x, y)
        return row, col

    def cell_to_world(self, row, col):
        """World (x, y) of cell centres."""
        return self.geometry.cell_to_world(col, row)

    def in_free_space(self, x, y) -> np.ndarray:
        row, col = self.world_to_cell(x, y)
        inside = self.geometry.contains(col, row)
        out = np.zeros(np.shape(row), dtype=bool)
        free = self.free
        out[inside] = free[row[inside], col[inside]]
        return out

    def sample_free_poses(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n poses uniform over the free cells (uniform within each cell) and uniform heading."""
        rows, cols = np.nonzero(self.free)
        if rows.size == 0:
            raise ValueError("the map has no free cell to place particles in")
        pick = rng.integers(0, rows.size, n)
        x, y = self.geometry.grid_to_world(cols[pick] + rng.random(n), rows[pick] + rng.random(n))
        return np.stack([x, y, rng.uniform(-np.pi, np.pi, n)], axis=1)

    @classmethod
    def from_ascii(cls, rows: list[str], resolution: float, origin_x: float = 0.0,
                   origin_y: float = 0.0) -> "OccupancyMap":
        """A map drawn as text, top line = highest y: '#' occupied, '.' free, '?' unknown."""
        codes = {"#": 100, ".": 0, "?": -1}
        grid = np.array([[codes[ch] for ch in line] for line in rows[::-1]], dtype=np.int8)
        return cls(grid, resolution, origin_x, origin_y)
