"""The published occupancy grid: hits / visits counts along laser rays (GMapping's output map).

``CountGrid`` covers ``nx x ny`` cells of ``delta`` [m] from ``(xmin, ymin)``; cell (ix, iy)
covers x in [xmin + ix delta, xmin + (ix + 1) delta). Each ray marks the cells from the laser to
its endpoint as visited (Bresenham line, :mod:`omni_common.bresenham`, endpoint excluded) and,
for a beam that hit something (r < maxUrange), the endpoint cell as hit and visited; a beam from
maxUrange to maxRange is cropped to maxUrange and marks free cells only. Beams beyond maxRange,
zero or NaN are dropped, and so is a beam with no return (+inf), as in GMapping, unless
``clear_no_return``: then it marks free cells up to maxUrange. A cell's occupancy is
hits / visits; unvisited cells are unknown.
"""
from __future__ import annotations

import numba
import numpy as np

from omni_common.bresenham import line_start, line_step

UNKNOWN = -1
FREE = 0
OCCUPIED = 100


class CountGrid:
    def __init__(self, xmin: float, ymin: float, nx: int, ny: int, delta: float):
        self.xmin, self.ymin, self.delta = float(xmin), float(ymin), float(delta)
        self.nx, self.ny = int(nx), int(ny)
        self.hits = np.zeros((self.ny, self.nx), dtype=np.int32)
        self.visits = np.zeros((self.ny, self.nx), dtype=np.int32)

    @classmethod
    def from_extent(cls, xmin: float, ymin: float, xmax: float, ymax: float,
                    delta: float) -> "CountGrid":
        return cls(xmin, ymin, int(np.ceil((xmax - xmin) / delta - 1e-9)),
                   int(np.ceil((ymax - ymin) / delta - 1e-9)), delta)

    def world_to_cell(self, x, y):
        return (np.floor((np.asarray(x) - self.xmin) / self.delta).astype(int),
                np.floor((np.asarray(y) - self.ymin) / self.delta).astype(int))

    def add_scan(self, pose, angles: np.ndarray, ranges: np.ndarray, max_range: float,
                 max_urange: float, clear_no_return: bool = False) -> None:
        """Ray-trace one scan taken from laser pose (x [m], y [m], theta [rad])."""
        _add_scan(self.hits, self.visits, self.xmin, self.ymin, self.delta, float(pose[0]),
                  float(pose[1]), float(pose[2]), np.asarray(angles, np.float64),
                  np.asarray(ranges, np.float64), float(max_range), float(max_urange),
                  bool(clear_no_return))

    def occupancy(self) -> np.ndarray:
        """hits / visits as float (ny, nx), -1 where unknown."""
        out = np.full(self.hits.shape, -1.0)
        seen = self.visits > 0
        out[seen] = self.hits[seen] / self.visits[seen]
        return out

    def to_ternary(self, occ_thresh: float = 0.25) -> np.ndarray:
        """OccupancyGrid data as slam_gmapping publishes it: -1 unknown, 0 free, 100 occupied."""
        occ = self.occupancy()
        out = np.full(occ.shape, UNKNOWN, dtype=np.int8)
        out[occ >= 0.0] = FREE
        out[occ > occ_thresh] = OCCUPIED
        return out


@numba.njit(cache=True)
def _add_scan(hits, visits, xmin, ymin, delta, x, y, th, angles, ranges, max_range, max_urange,
              clear_no_return):
    ny, nx = hits.shape
    x0 = int(np.floor((x - xmin) / delta))
    y0 = int(np.floor((y - ymin) / delta))
    for i in range(ranges.shape[0]):
        r = ranges[i]
        if np.isinf(r) and r > 0.0:
            if not clear_no_return:
                continue
            r = max_urange  # no return: free up to the usable range
        if not (r > 0.0) or r > max_range:
            continue
        hit = r < max_urange
        if not hit:
            r = max_urange
        a = th + angles[i]
        x1 = int(np.floor((x + r * np.cos(a) - xmin) / delta))
        y1 = int(np.floor((y + r * np.sin(a) - ymin) / delta))
        _trace(visits, x0, y0, x1, y1, nx, ny)
        if hit and 0 <= x1 < nx and 0 <= y1 < ny:
            hits[y1, x1] += 1
            visits[y1, x1] += 1


@numba.njit(cache=True)
def _trace(visits, x0, y0, x1, y1, nx, ny):
    """Bresenham from (x0, y0) to (x1, y1), endpoint excluded: visits += 1 inside the grid."""
    major, minor, sx, sy, x_major, err = line_start(x0, y0, x1, y1)
    cx, cy = x0, y0
    for _ in range(major):
        if 0 <= cx < nx and 0 <= cy < ny:
            visits[cy, cx] += 1
        cx, cy, err = line_step(cx, cy, err, major, minor, sx, sy, x_major)
