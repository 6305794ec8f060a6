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

from dataclasses import dataclass

import numba
import numpy as np

from omni_common.bresenham import line_start, line_step
from omni_common.grid import GridGeometry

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
        return cls(*extent_geometry(xmin, ymin, xmax, ymax, delta))

    @property
    def geometry(self) -> GridGeometry:
        """The grid's cells (lower-left corner (xmin, ymin), delta [m/cell], nx x ny)."""
        return GridGeometry(self.xmin, self.ymin, self.delta, self.nx, self.ny)

    def world_to_cell(self, x, y):
        """Integer cell indices (ix, iy) of world points [m] (off the grid too)."""
        return self.geometry.world_to_cell(x, y)

    def add_scan(self, pose, angles: np.ndarray, ranges: np.ndarray, max_range: float,
                 max_urange: float, clear_no_return: bool = False) -> None:
        """Ray-trace one scan taken from laser pose (x [m], y [m], theta [rad])."""
        self.apply(self.rays(pose, angles, ranges, max_range, max_urange, clear_no_return), 1)

    def rays(self, pose, angles: np.ndarray, ranges: np.ndarray, max_range: float,
             max_urange: float, clear_no_return: bool = False) -> "Rays":
        """The cells one scan marks from laser pose (x [m], y [m], theta [rad]) (see Rays)."""
        return Rays(*_ray_ends(self.xmin, self.ymin, self.delta, float(pose[0]), float(pose[1]),
                               float(pose[2]), np.asarray(angles, np.float64),
                               np.asarray(ranges, np.float64), float(max_range),
                               float(max_urange), bool(clear_no_return)))

    def apply(self, rays: "Rays", sign: int) -> None:
        """Add (sign 1) or take back (sign -1) one scan's rays."""
        _apply_rays(self.hits, self.visits, rays.x0, rays.y0, rays.ends, rays.kind, sign)

    def occupancy(self) -> np.ndarray:
        """hits / visits as float (ny, nx), -1 where unknown."""
        out = np.full(self.hits.shape, -1.0)
        seen = self.visits > 0
        out[seen] = self.hits[seen] / self.visits[seen]
        return out

    def to_ternary(self, occ_thresh: float = 0.25) -> np.ndarray:
        """OccupancyGrid data as slam_gmapping publishes it: -1 unknown, 0 free, 100 occupied."""
        return ternary(self.hits, self.visits, occ_thresh)


def extent_geometry(xmin: float, ymin: float, xmax: float, ymax: float,
                    delta: float) -> tuple:
    """(xmin, ymin, nx, ny, delta) of the grid covering xmin..xmax x ymin..ymax [m]."""
    return (float(xmin), float(ymin), int(np.ceil((xmax - xmin) / delta - 1e-9)),
            int(np.ceil((ymax - ymin) / delta - 1e-9)), float(delta))


def ternary(hits: np.ndarray, visits: np.ndarray, occ_thresh: float) -> np.ndarray:
    """-1 (unvisited), 0 or 100 (hits / visits > occ_thresh) of count arrays."""
    out = np.full(hits.shape, UNKNOWN, dtype=np.int8)
    seen = visits > 0
    occ = hits[seen] / visits[seen]
    out[seen] = np.where(occ > occ_thresh, OCCUPIED, FREE).astype(np.int8)
    return out


class TrajectoryMap:
    """The CountGrid of a trajectory's scans (by reading index), kept from one call to the next.

    ``update`` traces only the scans whose cells changed: a scan whose pose moved less than its
    rays' margin (:class:`Rays`) is left as it is, any other is traced afresh, and where its
    cells differ its old rays are taken back and the new ones added; scans that left the
    trajectory are taken back, new ones added. The counts are sums, so they equal tracing every
    scan afresh into an empty grid (as ``best_map`` does), at the cost of what changed; the
    ternary data is converted again in the window of the changed rays only. A new geometry (the
    grid grew) starts again from an empty grid.
    """

    SLACK = 1e-9  # [m] on the bound of how far a ray's end moved (rounding)

    def __init__(self, max_range: float, max_urange: float, clear_no_return: bool,
                 occ_thresh: float):
        self.args = (float(max_range), float(max_urange), bool(clear_no_return))
        self.occ_thresh = float(occ_thresh)
        self.grid: CountGrid | None = None
        self.data: np.ndarray | None = None  # ternary (ny, nx) int8
        self.rays: dict[int, Rays] = {}
        self.pose = np.zeros((0, 3))  # by reading: the pose its rays were traced at
        self.margin = np.zeros(0)  # by reading [m]; -inf: not in the map
        self.reach = np.zeros(0)
        self.traced = 0  # scans traced by the last update (for timing and tests)

    def update(self, geometry: tuple, readings: np.ndarray, poses: np.ndarray, angles_of,
               ranges_of) -> np.ndarray:
        """The ternary map (kept: copy it to keep it) of scans ``readings`` (K,) at laser poses
        (K, 3) on grid ``geometry`` (xmin, ymin, nx, ny, delta); ``angles_of(k)``,
        ``ranges_of(k)``: reading k's beams."""
        if self.grid is None or (self.grid.xmin, self.grid.ymin, self.grid.nx, self.grid.ny,
                                 self.grid.delta) != tuple(geometry):
            self._reset(geometry)
        readings = np.asarray(readings, dtype=np.int64)
        poses = np.asarray(poses, dtype=np.float64)
        self._grow(int(readings.max(initial=-1)) + 1)
        box = [np.inf, np.inf, -np.inf, -np.inf]
        self.traced = 0
        for k in self._left(readings):
            self._take_back(int(k), box)
        moved = self._moved(readings, poses)
        for k, pose in zip(readings[moved], poses[moved], strict=True):
            self._retrace(int(k), pose, angles_of(int(k)), ranges_of(int(k)), box)
        self._convert(box)
        return self.data

    def _reset(self, geometry) -> None:
        self.grid = CountGrid(*geometry)
        self.data = None
        self.rays.clear()
        self.margin[:] = -np.inf

    def _grow(self, n: int) -> None:
        if n > len(self.margin):
            extra = max(n, 2 * len(self.margin)) - len(self.margin)
            self.pose = np.concatenate([self.pose, np.zeros((extra, 3))])
            self.margin = np.concatenate([self.margin, np.full(extra, -np.inf)])
            self.reach = np.concatenate([self.reach, np.zeros(extra)])

    def _left(self, readings: np.ndarray) -> np.ndarray:
        """Readings in the map that are not in ``readings``."""
        kept = np.zeros(len(self.margin), dtype=bool)
        kept[readings] = True
        return np.flatnonzero(np.isfinite(self.margin) & ~kept)

    def _moved(self, readings: np.ndarray, poses: np.ndarray) -> np.ndarray:
        """Which scans must be traced afresh: new, or moved as far as their margin."""
        d = poses - self.pose[readings]
        bound = (np.maximum(np.abs(d[:, 0]), np.abs(d[:, 1])) + self.reach[readings] *
                 np.abs(d[:, 2]) + self.SLACK)
        return ~(bound < self.margin[readings])

    def _take_back(self, k: int, box) -> None:
        rays = self.rays.pop(k)
        self.grid.apply(rays, -1)
        _grow_box(box, rays.box())
        self.margin[k] = -np.inf

    def _retrace(self, k: int, pose, angles, ranges, box) -> None:
        new = self.grid.rays(pose, angles, ranges, *self.args)
        self.traced += 1
        old = self.rays.get(k)
        if old is None or not new.same_cells(old):
            if old is not None:
                self.grid.apply(old, -1)
                _grow_box(box, old.box())
            self.grid.apply(new, 1)
            _grow_box(box, new.box())
        self.rays[k] = new
        self.pose[k], self.margin[k], self.reach[k] = pose, new.margin, new.reach

    def _convert(self, box) -> None:
        g = self.grid
        if self.data is None:
            self.data = g.to_ternary(self.occ_thresh)
            return
        if not box[2] > box[0]:
            return  # no cell changed
        x0, y0 = max(int(box[0]), 0), max(int(box[1]), 0)
        x1, y1 = min(int(box[2]), g.nx), min(int(box[3]), g.ny)
        if x1 > x0 and y1 > y0:
            self.data[y0:y1, x0:x1] = ternary(g.hits[y0:y1, x0:x1], g.visits[y0:y1, x0:x1],
                                              self.occ_thresh)


def _grow_box(box: list, other: tuple) -> None:
    """``box`` [x0, y0, x1, y1] grown to hold ``other``."""
    box[0], box[1] = min(box[0], other[0]), min(box[1], other[1])
    box[2], box[3] = max(box[2], other[2]), max(box[3], other[3])


@dataclass(frozen=True)
class Rays:
    """The cells one scan marks: Bresenham lines from the laser's cell (x0, y0) to ``ends`` (n, 2)
    (ix, iy), per beam ``kind`` 0 (dropped), FREE_RAY (free cells only) or HIT_RAY (the end
    cell hit too); ``margin`` [m]: how far the laser's and the ends' points lie from their
    cells' edges (the pose can move less than that without changing a cell); ``reach`` [m]: the
    longest ray."""

    x0: int
    y0: int
    ends: np.ndarray
    kind: np.ndarray
    margin: float
    reach: float

    def same_cells(self, other: "Rays") -> bool:
        return (self.x0 == other.x0 and self.y0 == other.y0
                and np.array_equal(self.kind, other.kind) and np.array_equal(self.ends, other.ends))

    def box(self) -> tuple[int, int, int, int]:
        """(x0, y0, x1, y1) [cells, end exclusive] of every cell the rays mark."""
        used = self.kind > 0
        xs = np.append(self.ends[used, 0], self.x0)
        ys = np.append(self.ends[used, 1], self.y0)
        return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1


FREE_RAY = 1
HIT_RAY = 2


@numba.njit(cache=True)
def _edge_distance(f):
    """Distance [cells] of the coordinate f [cells] to the nearest cell edge."""
    d = f - np.floor(f)
    return min(d, 1.0 - d)


@numba.njit(cache=True)
def _ray_ends(xmin, ymin, delta, x, y, th, angles, ranges, max_range, max_urange,
              clear_no_return):
    n = ranges.shape[0]
    fx0, fy0 = (x - xmin) / delta, (y - ymin) / delta
    x0, y0 = int(np.floor(fx0)), int(np.floor(fy0))
    ends = np.zeros((n, 2), dtype=np.int64)
    kind = np.zeros(n, dtype=np.int8)
    margin = min(_edge_distance(fx0), _edge_distance(fy0))
    reach = 0.0
    for i in range(n):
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
        fx = (x + r * np.cos(a) - xmin) / delta
        fy = (y + r * np.sin(a) - ymin) / delta
        ends[i, 0] = int(np.floor(fx))
        ends[i, 1] = int(np.floor(fy))
        kind[i] = HIT_RAY if hit else FREE_RAY
        margin = min(margin, _edge_distance(fx), _edge_distance(fy))
        reach = max(reach, r)
    return x0, y0, ends, kind, margin * delta, reach


@numba.njit(cache=True)
def _apply_rays(hits, visits, x0, y0, ends, kind, sign):
    ny, nx = hits.shape
    for i in range(kind.shape[0]):
        if kind[i] == 0:
            continue
        x1, y1 = ends[i, 0], ends[i, 1]
        _trace(visits, x0, y0, x1, y1, nx, ny, sign)
        if kind[i] == HIT_RAY and 0 <= x1 < nx and 0 <= y1 < ny:
            hits[y1, x1] += sign
            visits[y1, x1] += sign


@numba.njit(cache=True)
def _trace(visits, x0, y0, x1, y1, nx, ny, sign):
    """Bresenham from (x0, y0) to (x1, y1), endpoint excluded: visits += sign inside the grid."""
    major, minor, sx, sy, x_major, err = line_start(x0, y0, x1, y1)
    cx, cy = x0, y0
    for _ in range(major):
        if 0 <= cx < nx and 0 <= cy < ny:
            visits[cy, cx] += sign
        cx, cy, err = line_step(cx, cy, err, major, minor, sx, sy, x_major)
