"""What changed between two grids: the window of map_msgs/OccupancyGridUpdate.

A window is ``(x0, y0, x1, y1)`` [cells], the columns ``x0 <= x < x1`` and rows ``y0 <= y < y1``
of an array indexed ``data[y, x]`` (nav_msgs/OccupancyGrid's layout, row 0 at the origin), as
costmap_2d's Costmap2DPublisher and map_msgs/OccupancyGridUpdate (x, y, width, height) have it.
"""
from __future__ import annotations

import numpy as np


def changed_window(old: np.ndarray, new: np.ndarray) -> tuple[int, int, int, int] | None:
    """The smallest window holding every cell where two grids of one shape differ, or None
    when they are equal (one vectorised pass: cost proportional to the cells, a few ms for
    4 million). ValueError when the shapes differ."""
    if old.shape != new.shape:
        raise ValueError(f"grids of shapes {old.shape} and {new.shape} cannot be compared")
    diff = old != new
    rows = np.flatnonzero(diff.any(axis=1))
    if rows.size == 0:
        return None
    y0, y1 = int(rows[0]), int(rows[-1]) + 1
    cols = np.flatnonzero(diff[y0:y1].any(axis=0))
    return int(cols[0]), y0, int(cols[-1]) + 1, y1


def check_fits(x: int, y: int, cells_shape, shape, what: str = "update") -> None:
    """ValueError unless cells of ``cells_shape`` (h, w) from cell (x, y) lie inside a grid of
    ``shape`` (h, w)."""
    h, w = cells_shape
    if x < 0 or y < 0 or x + w > shape[1] or y + h > shape[0]:
        raise ValueError(f"{what} {w} x {h} at ({x}, {y}) does not fit the {shape[1]} x "
                         f"{shape[0]} grid")
