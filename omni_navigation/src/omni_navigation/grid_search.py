"""Dijkstra and A* over an 8-connected grid of traversal costs, the descent of their potential
(the global planner's gradient path), and the multi-source wavefront of the local planners'
distance maps (numba, cached).

A move between neighbouring cells u, v costs ``step * (c[u] + c[v]) / 2`` where ``step`` is 1 or
sqrt(2) cells and ``c`` the per-cell traversal cost; cells with ``c = inf`` are impassable and a
diagonal move may not cut the corner of an impassable cell. A*'s heuristic is
``min_cost * euclidean distance`` (admissible when every cell costs at least ``min_cost``), so
A* and Dijkstra return the same optimal cost.
"""
from __future__ import annotations

import numba
import numpy as np
from scipy import ndimage

_DX = np.array([1, -1, 0, 0, 1, 1, -1, -1], dtype=np.int64)
_DY = np.array([0, 0, 1, -1, 1, -1, 1, -1], dtype=np.int64)
_STEP = np.array([1.0, 1.0, 1.0, 1.0, np.sqrt(2.0), np.sqrt(2.0), np.sqrt(2.0), np.sqrt(2.0)])
_NO_TARGETS = np.zeros(0, dtype=np.bool_)


@numba.njit(cache=True, nogil=True)
def _heap_push(keys, vals, n, key, val):
    if n >= keys.shape[0]:
        k2 = np.empty(2 * keys.shape[0], dtype=keys.dtype)
        v2 = np.empty(2 * vals.shape[0], dtype=vals.dtype)
        k2[:n] = keys[:n]
        v2[:n] = vals[:n]
        keys, vals = k2, v2
    i = n
    keys[i] = key
    vals[i] = val
    while i > 0:
        p = (i - 1) >> 1
        if keys[p] <= keys[i]:
            break
        keys[p], keys[i] = keys[i], keys[p]
        vals[p], vals[i] = vals[i], vals[p]
        i = p
    return keys, vals, n + 1


@numba.njit(cache=True, nogil=True)
def _heap_pop(keys, vals, n):
    key, val = keys[0], vals[0]
    n -= 1
    keys[0], vals[0] = keys[n], vals[n]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= n:
            break
        c = left
        if left + 1 < n and keys[left + 1] < keys[left]:
            c = left + 1
        if keys[i] <= keys[c]:
            break
        keys[c], keys[i] = keys[i], keys[c]
        vals[c], vals[i] = vals[i], vals[c]
        i = c
    return key, val, n


@numba.njit(cache=True, nogil=True, inline='always')
def _relax(cost, g, parent, closed, keys, vals, n, u, gx, gy, heuristic_weight, dxs, dys,
           steps):
    """Relax the 8 moves out of the settled cell u; a move's key is its cost-to-come plus
    ``heuristic_weight`` x the straight line to (gx, gy). Returns the heap (keys, vals, n)."""
    h, w = cost.shape
    ux, uy = u % w, u // w
    cu = cost[uy, ux]
    for k in range(8):
        vx, vy = ux + dxs[k], uy + dys[k]
        if vx < 0 or vy < 0 or vx >= w or vy >= h:
            continue
        cv = cost[vy, vx]
        if not np.isfinite(cv):
            continue
        if k >= 4 and not (np.isfinite(cost[uy, vx]) and np.isfinite(cost[vy, ux])):
            continue
        v = vy * w + vx
        if closed[v]:
            continue
        nd = g[u] + steps[k] * 0.5 * (cu + cv)
        if nd < g[v]:
            g[v] = nd
            parent[v] = u
            f = nd
            if heuristic_weight > 0.0:
                f += heuristic_weight * np.sqrt(float((vx - gx) ** 2 + (vy - gy) ** 2))
            keys, vals, n = _heap_push(keys, vals, n, f, v)
    return keys, vals, n


@numba.njit(cache=True, nogil=True)
def grid_search(cost, sx, sy, gx, gy, heuristic_weight, dxs, dys, steps, targets, remaining):
    """Best-first search from (sx, sy); stops when (gx, gy) is settled (gx < 0: never), or
    when ``remaining`` cells of ``targets`` (flat bool, or empty: none) are settled.

    Returns (g, parent): the cost-to-come of settled or reached cells (inf if not reached) and
    each cell's predecessor (flat index, -1 for none).
    """
    h, w = cost.shape
    n_cells = h * w
    g = np.full(n_cells, np.inf)
    parent = np.full(n_cells, -1, dtype=np.int64)
    closed = np.zeros(n_cells, dtype=np.bool_)
    keys = np.empty(1024, dtype=np.float64)
    vals = np.empty(1024, dtype=np.int64)
    start = sy * w + sx
    g[start] = 0.0
    keys, vals, n = _heap_push(keys, vals, 0, 0.0, start)
    goal = gy * w + gx if gx >= 0 else -1
    while n > 0:
        _, u, n = _heap_pop(keys, vals, n)
        if closed[u]:
            continue
        closed[u] = True
        if u == goal:
            break
        if targets.size and targets[u]:
            remaining -= 1
            if remaining <= 0:
                break
        keys, vals, n = _relax(cost, g, parent, closed, keys, vals, n, u, gx, gy,
                               heuristic_weight if goal >= 0 else 0.0, dxs, dys, steps)
    return g, parent


def search(cost: np.ndarray, start: tuple, goal: tuple | None, use_astar: bool = False):
    """(g, parent) over ``cost`` (float64, inf = impassable) from cell start=(x, y).

    With ``goal`` the search stops once the goal is settled; A* needs a goal.
    """
    weight = 0.0
    if use_astar and goal is not None:  # the least cell cost, for the heuristic
        finite = cost[np.isfinite(cost)]
        weight = float(finite.min()) if finite.size else 0.0
    gx, gy = goal if goal is not None else (-1, -1)
    return grid_search(np.ascontiguousarray(cost, dtype=np.float64), int(start[0]),
                       int(start[1]), int(gx), int(gy), weight, _DX, _DY, _STEP, _NO_TARGETS, 0)


def search_targets(cost: np.ndarray, start: tuple, targets: np.ndarray):
    """Dijkstra's (g, parent) as ``search(cost, start, None)`` gives them at ``targets`` (cells
    (n, 2) as (x, y)) and at every cell of their paths, the search stopped once every passable
    target is settled (all of them reachable: the cells nearer the start than the farthest
    target are expanded, not the whole grid). Elsewhere g may be a tentative or no value."""
    h, w = cost.shape
    cost = np.ascontiguousarray(cost, dtype=np.float64)
    mask = np.zeros(h * w, dtype=np.bool_)
    t = np.asarray(targets, dtype=np.int64).reshape(-1, 2)
    t = t[(t[:, 0] >= 0) & (t[:, 1] >= 0) & (t[:, 0] < w) & (t[:, 1] < h)]
    t = t[np.isfinite(cost[t[:, 1], t[:, 0]])]  # an impassable cell is never settled
    mask[t[:, 1] * w + t[:, 0]] = True
    mask[int(start[1]) * w + int(start[0])] = True  # settled first
    return grid_search(cost, int(start[0]), int(start[1]), -1, -1, 0.0, _DX, _DY, _STEP, mask,
                       int(np.count_nonzero(mask)))


@numba.njit(cache=True, nogil=True)
def _expand(cost, g, parent, closed, keys, vals, n, targets, remaining, dxs, dys, steps):
    """Dijkstra's loop on the state (g, parent, closed, heap keys/vals of n entries) until
    ``remaining`` cells of ``targets`` (flat bool) are newly settled or the heap is empty; a
    settled cell's neighbours are relaxed before it stops, so the search can go on later.
    Returns (keys, vals, n, settled): the heap and how many targets it settled."""
    settled = 0
    while n > 0 and settled < remaining:
        _, u, n = _heap_pop(keys, vals, n)
        if closed[u]:
            continue
        closed[u] = True
        if targets[u]:
            settled += 1
        keys, vals, n = _relax(cost, g, parent, closed, keys, vals, n, u, -1, -1, 0.0,
                               dxs, dys, steps)
    return keys, vals, n, settled


class Expansion:
    """Dijkstra from ``start`` (x, y) over ``cost`` (float64 (h, w), inf = impassable) carried
    on only as far as asked: :meth:`settle` expands until the given cells are settled. The
    settled cells' ``g`` (flat cost-to-come) and ``parent`` are final and the same as
    :func:`search` gives, whenever the search stopped (its pops come in the same order).

    ``reachable`` (h, w) bool says which cells the search will ever settle, before it runs:
    the start's 4-connected component of passable cells (a diagonal move needs both cells it
    passes between passable, so it never joins cells that 4-moves do not)."""

    def __init__(self, cost: np.ndarray, start: tuple):
        self.cost = np.ascontiguousarray(cost, dtype=np.float64)
        h, w = self.cost.shape
        self.width = w
        self.g = np.full(h * w, np.inf)
        self.parent = np.full(h * w, -1, dtype=np.int64)
        self.closed = np.zeros(h * w, dtype=np.bool_)
        self._keys = np.empty(1024, dtype=np.float64)
        self._vals = np.empty(1024, dtype=np.int64)
        self._n = 0
        sx, sy = int(start[0]), int(start[1])
        self.reachable = np.zeros((h, w), dtype=bool)
        if 0 <= sx < w and 0 <= sy < h and np.isfinite(self.cost[sy, sx]):
            labels, _ = ndimage.label(np.isfinite(self.cost))
            self.reachable = labels == labels[sy, sx]
            i = sy * w + sx
            self.g[i] = 0.0
            self._keys[0], self._vals[0], self._n = 0.0, i, 1

    def settle(self, cells: np.ndarray) -> None:
        """Expand until every reachable cell of ``cells`` ((n, 2) as (x, y), on the grid) is
        settled."""
        c = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        flat = np.unique(c[:, 1] * self.width + c[:, 0])
        flat = flat[self.reachable.ravel()[flat] & ~self.closed[flat]]
        if flat.size == 0 or self._n == 0:
            return
        mask = np.zeros(self.closed.size, dtype=np.bool_)
        mask[flat] = True
        self._keys, self._vals, self._n, _ = _expand(
            self.cost, self.g, self.parent, self.closed, self._keys, self._vals, self._n,
            mask, int(flat.size), _DX, _DY, _STEP)

    @property
    def settled_cells(self) -> int:
        return int(np.count_nonzero(self.closed))


def extract_path(parent: np.ndarray, width: int, goal_index: int) -> np.ndarray:
    """Cells (n, 2) as (x, y) from the start to ``goal_index`` following parents."""
    idx = _chain(np.asarray(parent, dtype=np.int64), int(goal_index))
    return np.stack([idx % width, idx // width], axis=1)


@numba.njit(cache=True)
def _chain(parent, i):
    """Flat indices from the root to ``i`` following ``parent`` (-1 ends)."""
    n = 0
    j = i
    while j >= 0:
        n += 1
        j = parent[j]
    out = np.empty(n, dtype=np.int64)
    j = i
    for k in range(n - 1, -1, -1):
        out[k] = j
        j = parent[j]
    return out


@numba.njit(cache=True)  # holds the GIL: see geodesic_distance
def _wavefront(blocked, seeds, dxs, dys, steps):
    h, w = blocked.shape
    dist = np.full(h * w, np.inf)
    keys = np.empty(1024, dtype=np.float64)
    vals = np.empty(1024, dtype=np.int64)
    n = 0
    for i in range(h * w):
        if seeds.flat[i]:  # a seed in a blocked cell still reaches its free neighbours
            dist[i] = 0.0
            keys, vals, n = _heap_push(keys, vals, n, 0.0, i)
    while n > 0:
        d, u, n = _heap_pop(keys, vals, n)
        if d > dist[u]:
            continue
        ux, uy = u % w, u // w
        for k in range(8):
            vx, vy = ux + dxs[k], uy + dys[k]
            if vx < 0 or vy < 0 or vx >= w or vy >= h or blocked[vy, vx]:
                continue
            if k >= 4 and (blocked[uy, vx] or blocked[vy, ux]):
                continue
            v = vy * w + vx
            nd = d + steps[k]
            if nd < dist[v]:
                dist[v] = nd
                keys, vals, n = _heap_push(keys, vals, n, nd, v)
    return dist.reshape(h, w)


def geodesic_distance(blocked: np.ndarray, seeds: np.ndarray) -> np.ndarray:
    """Distance [cells] from the nearest seed cell through unblocked cells (8-connected, no
    corner cutting); inf where unreachable or blocked (except seeds, which are 0 and expand
    into free neighbours, as base_local_planner's MapGrid). A multi-source Dijkstra.

    The kernel keeps the GIL: it runs on the local costmap (a millisecond) in move_base's
    control loop, which would otherwise wait to get the GIL back from the node's other threads
    (docs/speed.md, finding 8)."""
    return _wavefront(np.ascontiguousarray(blocked, dtype=np.bool_),
                      np.ascontiguousarray(seeds, dtype=np.bool_), _DX, _DY, _STEP)


@numba.njit(cache=True, nogil=True, inline='always')
def _axis_slope(p, x, y, ddx, ddy, here_free):
    """navfn's gradient of ``p`` at cell (x, y) along one axis (ddx, ddy = the unit step): a
    free cell differences with its free neighbours on that axis only; a cell that is not free
    points to a free neighbour (-1 towards the one before, else +1 towards the one after)."""
    h, w = p.shape
    bx, by, ax, ay = x - ddx, y - ddy, x + ddx, y + ddy
    before = 0 <= bx < w and 0 <= by < h and np.isfinite(p[by, bx])
    after = 0 <= ax < w and 0 <= ay < h and np.isfinite(p[ay, ax])
    if not here_free:
        return -1.0 if before else (1.0 if after else 0.0)
    q = p[y, x]
    return (p[by, bx] - q if before else 0.0) + (q - p[ay, ax] if after else 0.0)


@numba.njit(cache=True, nogil=True)
def _direction(p, x, y):
    """The unit direction (ux, uy) of steepest descent of ``p`` at cell (x, y), as navfn's
    gradient (a zero gradient gives (0, 0))."""
    free = np.isfinite(p[y, x])
    dx = _axis_slope(p, x, y, 1, 0, free)
    dy = _axis_slope(p, x, y, 0, 1, free)
    norm = np.hypot(dx, dy)
    if norm == 0.0:
        norm = 1.0
    return dx / norm, dy / norm


@numba.njit(cache=True, nogil=True)
def _descend(potential, sx, sy, gx, gy, step):
    """gradient_path's walk: (points (n, 2), True), or (empty, False) where it stalls. The
    directions are worked out at the four cells of each interpolation only."""
    h, w = potential.shape
    limit = 4 * (w + h)
    out = np.empty((limit + 2, 2))
    px, py = float(gx), float(gy)
    tx, ty = float(sx), float(sy)
    out[0, 0], out[0, 1] = px, py
    n = 1
    for _ in range(limit):
        if np.hypot(px - tx, py - ty) <= 1.0:
            out[n, 0], out[n, 1] = tx, ty
            return out[:n + 1][::-1].copy(), True
        cx, cy = int(np.rint(px)), int(np.rint(py))
        block = 0 < cx < w - 1 and 0 < cy < h - 1
        if block:
            for yy in range(cy - 1, cy + 2):
                for xx in range(cx - 1, cx + 2):
                    if not np.isfinite(potential[yy, xx]):
                        block = False
        if block:
            x0, y0 = int(np.floor(px)), int(np.floor(py))
            fx, fy = px - x0, py - y0
            ux00, uy00 = _direction(potential, x0, y0)
            ux10, uy10 = _direction(potential, x0 + 1, y0)
            ux01, uy01 = _direction(potential, x0, y0 + 1)
            ux11, uy11 = _direction(potential, x0 + 1, y0 + 1)
            w00, w10 = (1 - fx) * (1 - fy), fx * (1 - fy)
            w01, w11 = (1 - fx) * fy, fx * fy
            dx = w00 * ux00 + w10 * ux10 + w01 * ux01 + w11 * ux11
            dy = w00 * uy00 + w10 * uy10 + w01 * uy01 + w11 * uy11
            norm = np.hypot(dx, dy)
            if norm > 1e-6:
                px, py = px + step * dx / norm, py + step * dy / norm
                out[n, 0], out[n, 1] = px, py
                n += 1
                continue
        # next to a cell that is not free: the 8-neighbour of least potential, if lower
        best_p = potential[cy, cx] if 0 <= cx < w and 0 <= cy < h else np.inf
        bx, by = -1, -1
        for k in range(8):
            x, y = cx + _DX[k], cy + _DY[k]
            if 0 <= x < w and 0 <= y < h and potential[y, x] < best_p:
                bx, by, best_p = x, y, potential[y, x]
        if bx < 0:
            return out[:0], False
        px, py = float(bx), float(by)
        out[n, 0], out[n, 1] = px, py
        n += 1
    return out[:0], False


def gradient_path(potential: np.ndarray, start: tuple, goal: tuple, step: float = 0.5):
    """Points (n, 2) [cells, centres at integers] from ``start`` to ``goal`` following the
    interpolated steepest descent of ``potential`` (the cost-to-come from the start) back from
    the goal, ``step`` cells at a time, as global_planner's GradientPath (navfn's path). Next to
    a cell that is not free (an obstacle, unreached, the border) it steps to the 8-neighbour of
    least potential instead, as navfn does. None when the descent stalls (a caller falls back
    to the grid path).

    The descent directions (navfn's gradient: a free cell differences with its free
    4-neighbours, a cell that is not free points to a free one) are worked out only at the
    cells the walk interpolates, in numba: the whole reached area's, which it used to compute
    with numpy, were a quarter of a plan's time in a 100 m map (docs/speed.md)."""
    points, ok = _descend(np.ascontiguousarray(potential, dtype=np.float64), float(start[0]),
                          float(start[1]), float(goal[0]), float(goal[1]), float(step))
    return points if ok else None


