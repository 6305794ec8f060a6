"""The warehouse generator's connectivity check, on a raster of the square (no rospy).

The footprints (boxes with ``cx, cy, sx, sy``, pillars with ``cx, cy, radius`` [m]) are drawn on
a grid of ``res`` m centred on the world origin, row 0 at the south edge (``data[iy, ix]``); a
cell is occupied when its centre is within half a cell of an obstacle. Cells whose centre keeps a
clearance from every occupied one are then labelled 4-connected (scipy.ndimage).
"""
from __future__ import annotations

import numpy as np

from omni_common.grid import GridGeometry


def raster(boxes, posts, size: float, res: float):
    """(occupied (h, w) bool, origin (x, y), res) of the square, row 0 at the south edge."""
    n = int(np.ceil(size / res))
    origin = np.array([-size / 2.0, -size / 2.0])
    xs, ys = GridGeometry(origin[0], origin[1], res, n, n).cell_to_world(np.arange(n),
                                                                        np.arange(n))
    occ = np.zeros((n, n), dtype=bool)
    for b in boxes:
        ix = np.abs(xs - b.cx) <= b.sx / 2.0 + res / 2.0
        iy = np.abs(ys - b.cy) <= b.sy / 2.0 + res / 2.0
        occ |= iy[:, None] & ix[None, :]
    for c in posts:
        d = np.hypot(xs[None, :] - c.cx, ys[:, None] - c.cy)
        occ |= d <= c.radius + res / 2.0
    return occ, origin, res


def _clear(occ: np.ndarray, res: float, clearance: float) -> np.ndarray:
    from scipy import ndimage
    return ndimage.distance_transform_edt(~occ) * res >= clearance


def reachable_cells(occ, origin, res, start, clearance: float) -> np.ndarray:
    """Cells keeping ``clearance`` [m] from the occupied ones, 4-connected to ``start``'s."""
    from scipy import ndimage
    clear = _clear(occ, res, clearance)
    grid = GridGeometry(origin[0], origin[1], res, occ.shape[1], occ.shape[0])
    c, r = (int(i) for i in grid.world_to_cell(start[0], start[1]))
    if not clear[r, c]:
        return np.zeros_like(clear)
    labels, _ = ndimage.label(clear)
    return labels == labels[r, c]


def is_connected(occ, origin, res, start, clearance: float) -> bool:
    """Whether every cell keeping ``clearance`` from the obstacles is reachable from start."""
    clear = _clear(occ, res, clearance)
    reach = reachable_cells(occ, origin, res, start, clearance)
    return bool(reach.any()) and not np.any(clear & ~reach)
