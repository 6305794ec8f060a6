"""Bresenham's line over grid cells: one definition, in the forms the hot loops need.

The line from cell (x0, y0) to cell (x1, y1) visits ``major + 1`` cells, ``major = max(|dx|,
|dy|)``: its k-th cell (k = 0..major) is k steps along the major axis and

    minor_steps(k) = (major // 2 + k * minor) // major,   minor = min(|dx|, |dy|)

steps along the minor one. That is costmap_2d's raytraceLine, whose error term starts at
``major // 2`` and gains ``minor`` per step, moving the minor coordinate when it reaches
``major``; it is also ROS amcl's ray-cast walk (which writes it as round(k minor / major)).

- :func:`minor_steps` is the closed form (numpy arrays or ints), for walks that jump;
- :func:`line_cells` gives every cell of many rays at once (numpy), optionally shortened;
- :func:`line_start` / :func:`line_step` are the incremental form, for numba loops.
"""
from __future__ import annotations

import numba
import numpy as np


def minor_steps(k, major, minor):
    """Minor-axis steps after ``k`` major-axis steps (``major`` > 0; numpy arrays or ints)."""
    return (major // 2 + k * minor) // major


@numba.njit(cache=True, inline="always")
def line_start(x0, y0, x1, y1):
    """The walk's state at (x0, y0) towards (x1, y1): (major, minor, sx, sy, x_major, err)."""
    adx, ady = abs(x1 - x0), abs(y1 - y0)
    sx = 1 if x1 >= x0 else -1
    sy = 1 if y1 >= y0 else -1
    x_major = adx >= ady
    major = adx if x_major else ady
    minor = ady if x_major else adx
    return major, minor, sx, sy, x_major, major // 2


@numba.njit(cache=True, inline="always")
def line_step(cx, cy, err, major, minor, sx, sy, x_major):
    """The cell after (cx, cy) on the walk: (cx, cy, err). After ``major`` steps: the end."""
    err += minor
    step_minor = err >= major
    if step_minor:
        err -= major
    if x_major:
        cx += sx
        if step_minor:
            cy += sy
    else:
        cy += sy
        if step_minor:
            cx += sx
    return cx, cy, err


def line_cells(x0: int, y0: int, x1, y1, max_cells: float = np.inf):
    """Cells (xs, ys) of the lines from (x0, y0) to each (x1[i], y1[i]), both ends included.

    ``max_cells`` [cells] shortens each line along its own direction (its major steps scaled by
    ``min(1, max_cells / hypot(dx, dy))``, costmap_2d's cell_raytrace_range). Returns flat int
    arrays, line after line (a cell may appear more than once).
    """
    x1 = np.asarray(x1, dtype=np.int64)
    y1 = np.asarray(y1, dtype=np.int64)
    dx, dy = x1 - x0, y1 - y0
    adx, ady = np.abs(dx), np.abs(dy)
    major = np.maximum(adx, ady)
    minor = np.minimum(adx, ady)
    if major.size == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    dist = np.hypot(dx, dy)
    scale = np.minimum(1.0, max_cells / np.where(dist == 0, 1.0, dist))
    n = np.minimum(major, np.floor(scale * major)).astype(np.int64) + 1
    k = np.arange(int(n.max()))[None, :]
    step_minor = minor_steps(k, np.maximum(major, 1)[:, None], minor[:, None])
    x_major = (adx >= ady)[:, None]
    sx, sy = np.where(dx >= 0, 1, -1)[:, None], np.where(dy >= 0, 1, -1)[:, None]
    xs = np.where(x_major, x0 + sx * k, x0 + sx * step_minor)
    ys = np.where(x_major, y0 + sy * step_minor, y0 + sy * k)
    valid = k < n[:, None]
    return xs[valid], ys[valid]
