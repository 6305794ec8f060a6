"""Per-particle endpoint maps with copy-on-write tiles (GMapping's shared map patches).

Each particle's map is, as in GMapping's particle maps, a grid of ``PointAccumulator`` cells that
count the scan endpoints falling in a cell (``n``), sum their positions (``acc``, kept relative
to the cell centre for float32 precision) and count the beams that reached the cell (``visits``):
the scan matcher reads occupied cells (n > 0.1 visits) and the mean endpoint of each. Like
GMapping's particle maps (``generateMap`` false), only endpoints are registered by default, so
visits = n; with ``trace_free`` the cells a beam crosses are visited too, which clears cells
once hit by moving people or spurious readings. The grid starts as ``xmin..xmax`` x
``ymin..ymax`` at ``delta`` [m/cell], cut into ``TILE x TILE`` tiles held in one pool shared by
all particles. A particle owns a table of tile ids (-1: nothing seen there). Resampling copies
tables only (cheap); a tile referenced by several particles is copied the first time one of them
writes to it. A scan reaching beyond the grid grows every table by whole tiles (as GMapping's
maps resize), so a building of any size fits, memory permitting: only the tables grow with the
extent (4 bytes per particle per tile of 0.8 m x 0.8 m at 5 cm), the pool with what was seen.

Cell (ix, iy) covers x in [xmin + ix delta, xmin + (ix + 1) delta), and likewise for y.
"""
from __future__ import annotations

import numba
import numpy as np

from omni_common.bresenham import line_start, line_step

TILE_SHIFT = 4
TILE = 1 << TILE_SHIFT
FIELDS = 4  # n (endpoints), sum of (x - centre x), sum of (y - centre y), visits


class TileMaps:
    """The endpoint maps of ``particles`` particles, on one grid geometry."""

    def __init__(self, particles: int, xmin: float, ymin: float, xmax: float, ymax: float,
                 delta: float, capacity: int = 4096):
        self.xmin, self.ymin, self.delta = float(xmin), float(ymin), float(delta)
        tx = (int(np.ceil((xmax - xmin) / delta - 1e-9)) + TILE - 1) >> TILE_SHIFT
        ty = (int(np.ceil((ymax - ymin) / delta - 1e-9)) + TILE - 1) >> TILE_SHIFT
        self.tables = np.full((particles, max(ty, 1), max(tx, 1)), -1, dtype=np.int32)
        self.pool = np.zeros((capacity, TILE, TILE, FIELDS), dtype=np.float32)
        self.refcount = np.zeros(capacity, dtype=np.int32)
        self.free = np.arange(capacity - 1, -1, -1, dtype=np.int32)  # a stack, top at free_top-1
        self.free_top = np.array([capacity], dtype=np.int64)

    @property
    def nx(self) -> int:
        return self.tables.shape[2] * TILE

    @property
    def ny(self) -> int:
        return self.tables.shape[1] * TILE

    @property
    def geometry(self) -> tuple:
        return self.xmin, self.ymin, self.delta, self.nx, self.ny

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) [m] the grid covers now."""
        return (self.xmin, self.ymin, self.xmin + self.nx * self.delta,
                self.ymin + self.ny * self.delta)

    def cover(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """Grow the grid (by whole tiles, with a quarter of slack) to cover [x0, x1] x [y0, y1]."""
        size = TILE * self.delta
        xmin, ymin, xmax, ymax = self.extent
        if x0 >= xmin and y0 >= ymin and x1 < xmax and y1 < ymax:
            return
        _, ty, tx = self.tables.shape
        slack_x, slack_y = max(tx // 4, 1), max(ty // 4, 1)
        left = int(np.ceil((xmin - x0) / size)) + slack_x if x0 < xmin else 0
        below = int(np.ceil((ymin - y0) / size)) + slack_y if y0 < ymin else 0
        right = int(np.floor((x1 - xmax) / size)) + 1 + slack_x if x1 >= xmax else 0
        above = int(np.floor((y1 - ymax) / size)) + 1 + slack_y if y1 >= ymax else 0
        self.tables = np.pad(self.tables, ((0, 0), (below, above), (left, right)),
                             constant_values=-1)
        self.xmin -= left * size
        self.ymin -= below * size

    def tiles_in_use(self) -> int:
        return int(self.pool.shape[0] - self.free_top[0])

    def ensure_free(self, needed: int) -> None:
        """Grow the pool so that at least ``needed`` tiles are free."""
        if self.free_top[0] >= needed:
            return
        old = self.pool.shape[0]
        new = max(2 * old, old + needed)
        self.pool = np.concatenate([self.pool, np.zeros((new - old,) + self.pool.shape[1:],
                                                        dtype=np.float32)])
        self.refcount = np.concatenate([self.refcount, np.zeros(new - old, dtype=np.int32)])
        top = int(self.free_top[0])
        free = np.empty(new, dtype=np.int32)
        free[:new - old] = np.arange(new - 1, old - 1, -1, dtype=np.int32)
        free[new - old:new - old + top] = self.free[:top]
        self.free = free
        self.free_top[0] = top + new - old

    def register(self, poses: np.ndarray, cos_b: np.ndarray, sin_b: np.ndarray,
                 ranges: np.ndarray, hit: np.ndarray | None = None,
                 trace_free: bool = False) -> None:
        """Add one scan, seen from laser ``poses`` (P, 3), to every particle's map.

        ``cos_b``, ``sin_b``, ``ranges`` [m] describe the beams; ``hit`` (default all) marks those
        that end on something (r < maxUrange; the others are cropped to maxUrange). Without
        ``trace_free`` only the hits are registered.
        """
        hit = np.ones(len(ranges), dtype=np.bool_) if hit is None else np.asarray(hit, np.bool_)
        poses = np.ascontiguousarray(poses, dtype=np.float64)
        reach = float(np.max(ranges, initial=0.0)) + self.delta
        self.cover(poses[:, 0].min() - reach, poses[:, 1].min() - reach,
                   poses[:, 0].max() + reach, poses[:, 1].max() + reach)
        if trace_free:  # worst case for one particle: every tile along every ray is new, or
            #            every tile of the disk the rays cover
            size = TILE * self.delta
            per_beam = 2 * np.ceil(ranges / size) + 3
            disk = np.pi * (reach / size + 2.0) ** 2
            bound = int(min(per_beam.sum(), disk, self.tables[0].size)) + 1
        else:
            bound = int(hit.sum()) + 1
        for p in range(len(poses)):
            self.ensure_free(bound)
            _register(self.tables[p:p + 1], self.pool, self.refcount, self.free, self.free_top,
                      poses[p:p + 1], cos_b, sin_b, ranges, hit, trace_free, self.xmin,
                      self.ymin, self.delta, self.nx, self.ny)

    def resample(self, indices: np.ndarray) -> None:
        """Particle i becomes a copy of particle ``indices[i]``; tiles are shared, not copied."""
        self.tables = self.tables[np.asarray(indices)]
        used = self.tables[self.tables >= 0]
        self.refcount[:] = np.bincount(used, minlength=self.pool.shape[0]).astype(np.int32)
        free = np.flatnonzero(self.refcount == 0).astype(np.int32)[::-1]
        self.free[:len(free)] = free
        self.free_top[0] = len(free)

    def clear(self) -> None:
        """Forget every map: all tiles back to the free stack (zeroed when taken again)."""
        self.tables.fill(-1)
        self.refcount[:] = 0
        cap = self.pool.shape[0]
        self.free[:] = np.arange(cap - 1, -1, -1, dtype=np.int32)
        self.free_top[0] = cap

    def counts(self, particle: int) -> np.ndarray:
        """Dense hit counts (ny, nx) of one particle's map (for tests and pictures)."""
        out = np.zeros((self.tables.shape[1] * TILE, self.tables.shape[2] * TILE), np.float32)
        table = self.tables[particle]
        for ty, tx in zip(*np.nonzero(table >= 0), strict=True):
            tile = self.pool[table[ty, tx], :, :, 0]
            out[ty * TILE:(ty + 1) * TILE, tx * TILE:(tx + 1) * TILE] = tile
        return out[:self.ny, :self.nx]


@numba.njit(cache=True)
def _take_tile(pool, refcount, free, free_top):
    free_top[0] -= 1
    t = free[free_top[0]]
    pool[t] = 0.0
    refcount[t] = 1
    return t


@numba.njit(cache=True)
def _writable(tables, p, pool, refcount, free, free_top, ty, tx):
    """Tile (ty, tx) of particle p, allocated or copied so that p may write to it alone."""
    t = tables[p, ty, tx]
    if t < 0:
        t = _take_tile(pool, refcount, free, free_top)
        tables[p, ty, tx] = t
    elif refcount[t] > 1:
        nt = _take_tile(pool, refcount, free, free_top)
        pool[nt] = pool[t]
        refcount[t] -= 1
        tables[p, ty, tx] = nt
        t = nt
    return t


@numba.njit(cache=True)
def _visit_line(tables, p, pool, refcount, free, free_top, x0, y0, x1, y1, nx, ny):
    """visits += 1 on the Bresenham cells from (x0, y0) to (x1, y1), the end cell excluded."""
    major, minor, sx, sy, x_major, err = line_start(x0, y0, x1, y1)
    cx, cy = x0, y0
    last_ty, last_tx, t = -1, -1, -1
    for _ in range(major):
        if 0 <= cx < nx and 0 <= cy < ny:
            ty, tx = cy >> TILE_SHIFT, cx >> TILE_SHIFT
            if ty != last_ty or tx != last_tx:
                t = _writable(tables, p, pool, refcount, free, free_top, ty, tx)
                last_ty, last_tx = ty, tx
            pool[t, cy & (TILE - 1), cx & (TILE - 1), 3] += 1.0
        cx, cy, err = line_step(cx, cy, err, major, minor, sx, sy, x_major)


@numba.njit(cache=True)
def _register(tables, pool, refcount, free, free_top, poses, cos_b, sin_b, ranges, hit,
              trace_free, xmin, ymin, delta, nx, ny):
    for p in range(poses.shape[0]):
        x, y, th = poses[p, 0], poses[p, 1], poses[p, 2]
        c, s = np.cos(th), np.sin(th)
        x0 = int(np.floor((x - xmin) / delta))
        y0 = int(np.floor((y - ymin) / delta))
        for i in range(ranges.shape[0]):
            if not (hit[i] or trace_free):
                continue
            r = ranges[i]
            hx = x + r * (c * cos_b[i] - s * sin_b[i])
            hy = y + r * (s * cos_b[i] + c * sin_b[i])
            ix = int(np.floor((hx - xmin) / delta))
            iy = int(np.floor((hy - ymin) / delta))
            if trace_free:
                _visit_line(tables, p, pool, refcount, free, free_top, x0, y0, ix, iy, nx, ny)
            if not hit[i] or ix < 0 or iy < 0 or ix >= nx or iy >= ny:
                continue
            t = _writable(tables, p, pool, refcount, free, free_top, iy >> TILE_SHIFT,
                          ix >> TILE_SHIFT)
            ly, lx = iy & (TILE - 1), ix & (TILE - 1)
            pool[t, ly, lx, 0] += 1.0
            pool[t, ly, lx, 1] += hx - (xmin + (ix + 0.5) * delta)
            pool[t, ly, lx, 2] += hy - (ymin + (iy + 0.5) * delta)
            pool[t, ly, lx, 3] += 1.0
