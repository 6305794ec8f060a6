"""Information gain: the unknown area a 360-degree lidar would see from a point.

Rays leave each point at ``n_rays`` evenly spaced angles and are sampled every ``step`` cells
up to ``range_cells``; a ray stops at the first blocking cell (an obstacle, or the grid's edge).
Each sample at distance r stands for the patch of its ray's sector between r - step/2 and
r + step/2, of area r * dtheta * step, so the unknown samples sum to the unknown area in view
(unknown cells are taken as transparent: what they hide is not known yet). Vectorised over
points, rays and samples at once.
"""
from __future__ import annotations

import numpy as np


def visible_unknown_area(unknown: np.ndarray, blocked: np.ndarray, points: np.ndarray,
                         range_cells: float, n_rays: int = 90, step: float = 1.0) -> np.ndarray:
    """Unknown area [cells^2] in view from each point (k, 2) given in cell units (x, y; the
    centre of cell (ix, iy) is (ix + 0.5, iy + 0.5)); masks are (h, w), indexed [iy, ix]."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return np.zeros(0)
    h, w = unknown.shape
    theta = np.arange(n_rays) * (2.0 * np.pi / n_rays)
    r = (np.arange(int(np.ceil(range_cells / step))) + 0.5) * step
    r = r[r <= range_cells]
    xs = pts[:, 0, None, None] + np.cos(theta)[None, :, None] * r[None, None, :]
    ys = pts[:, 1, None, None] + np.sin(theta)[None, :, None] * r[None, None, :]
    ix, iy = np.floor(xs).astype(np.int64), np.floor(ys).astype(np.int64)
    inside = (ix >= 0) & (iy >= 0) & (ix < w) & (iy < h)
    ixc, iyc = np.clip(ix, 0, w - 1), np.clip(iy, 0, h - 1)
    stop = ~inside | blocked[iyc, ixc]
    seen = np.cumsum(stop, axis=2) == 0  # before the first blocking sample
    hits = seen & unknown[iyc, ixc]
    return (hits * r[None, None, :]).sum(axis=(1, 2)) * (2.0 * np.pi / n_rays) * step
