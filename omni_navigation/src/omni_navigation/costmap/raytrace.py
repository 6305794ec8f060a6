"""Vectorised Bresenham ray tracing over a grid, as costmap_2d's raytraceLine.

A ray from cell (x0, y0) to cell (x1, y1) visits ``max(|dx|, |dy|) + 1`` cells, the origin cell
and the end cell included; the minor coordinate advances when the error term, started at
``major // 2``, reaches ``major``. A maximum length [cells] shortens the ray along its own direction
(major steps scaled by ``min(1, max_length / hypot(dx, dy))``). All rays are traced in one batch.
"""
from __future__ import annotations

import numpy as np


def raytrace_cells(x0: int, y0: int, x1: np.ndarray, y1: np.ndarray,
                   max_cells: float = np.inf):
    """Cells (xs, ys) crossed by rays from (x0, y0) to each (x1[i], y1[i]).

    ``max_cells`` [cells] truncates each ray (costmap_2d's cell_raytrace_range).
    Returns flat int arrays (duplicates possible).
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
    safe = np.maximum(major, 1)[:, None]
    step_minor = (safe // 2 + k * minor[:, None]) // safe
    x_major = adx >= ady
    sx, sy = np.sign(dx)[:, None], np.sign(dy)[:, None]
    xs = np.where(x_major[:, None], x0 + sx * k, x0 + sx * step_minor)
    ys = np.where(x_major[:, None], y0 + sy * step_minor, y0 + sy * k)
    valid = k < n[:, None]
    return xs[valid], ys[valid]
