"""Correlative scan matching: the best pose on a grid of poses, against a blurred point map.

The front end's coarse stage (:mod:`omni_slam.frontend.scan_odometry`), used when the odometry's
uncertainty
is larger than the fine matcher's basin. As in Olson's real-time correlative scan matching
(ICRA 2009), the local map's points are splatted into a likelihood grid of ``resolution`` [m]
cells, each cell holding exp(-d^2 / (2 resolution^2)) for the distance d to the nearest map
point (cut off at 3 cells); a pose's score is the mean likelihood of the scan's endpoints. Every
pose of the window is scored (rotations in steps small enough that the farthest endpoint moves
about one cell, translations in steps of one cell), so the result does not depend on where the
search starts, which a hill climber's does.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

KERNEL_CELLS = 3  # [cells] of the splatted Gaussian on each side


@dataclass(frozen=True)
class LikelihoodGrid:
    """A blurred point map: ``grid[iy, ix]`` for the cell at (x0 + ix res, y0 + iy res)."""

    grid: np.ndarray
    x0: float
    y0: float
    resolution: float


def likelihood_grid(points: np.ndarray, resolution: float, margin: float) -> LikelihoodGrid:
    """Splat ``points`` (N, 2) [m] into a grid covering them plus ``margin`` [m]."""
    lo = points.min(axis=0) - margin
    hi = points.max(axis=0) + margin
    shape = (int(np.ceil((hi[1] - lo[1]) / resolution)) + 1,
             int(np.ceil((hi[0] - lo[0]) / resolution)) + 1)
    grid = np.zeros(shape, dtype=np.float32)
    _splat(grid, np.ascontiguousarray(points, dtype=np.float64), lo[0], lo[1], resolution)
    return LikelihoodGrid(grid, float(lo[0]), float(lo[1]), float(resolution))


def search(lg: LikelihoodGrid, scan: np.ndarray, center: np.ndarray, half_xy: float,
           half_th: float, th_step: float) -> tuple[np.ndarray, float]:
    """Best pose (3,) within center +- (half_xy, half_xy, half_th) and its score in [0, 1].

    ``scan`` (K, 2) are endpoints in the laser frame; poses are in the grid's frame.
    """
    scores, poses = score_volume(lg, scan, center, half_xy, half_th, th_step)
    k = int(np.argmax(scores))
    return poses[k], float(scores.ravel()[k])


def score_volume(lg: LikelihoodGrid, scan: np.ndarray, center: np.ndarray, half_xy: float,
                 half_th: float, th_step: float) -> tuple[np.ndarray, np.ndarray]:
    """Scores (T, N, N) of every pose of the window and those poses (T * N * N, 3), in order."""
    nxy = int(np.ceil(half_xy / lg.resolution))
    nth = int(np.ceil(half_th / th_step)) if th_step > 0 else 0
    scores = _scores(lg.grid, lg.x0, lg.y0, lg.resolution,
                     np.ascontiguousarray(scan, dtype=np.float64), float(center[0]),
                     float(center[1]), float(center[2]), nxy, nth, float(th_step))
    th = center[2] + th_step * np.arange(-nth, nth + 1)
    off = lg.resolution * np.arange(-nxy, nxy + 1)
    gt, gy, gx = np.meshgrid(th, center[1] + off, center[0] + off, indexing="ij")
    return scores, np.stack([gx.ravel(), gy.ravel(), gt.ravel()], axis=1)


@numba.njit(cache=True)
def _splat(grid, points, x0, y0, res):
    ny, nx = grid.shape
    k = KERNEL_CELLS
    inv = 1.0 / (2.0 * res * res)
    for p in range(points.shape[0]):
        px, py = points[p, 0], points[p, 1]
        cx = int(np.floor((px - x0) / res + 0.5))
        cy = int(np.floor((py - y0) / res + 0.5))
        for iy in range(max(cy - k, 0), min(cy + k + 1, ny)):
            dy = y0 + iy * res - py
            for ix in range(max(cx - k, 0), min(cx + k + 1, nx)):
                dx = x0 + ix * res - px
                v = np.exp(-(dx * dx + dy * dy) * inv)
                if v > grid[iy, ix]:
                    grid[iy, ix] = v


@numba.njit(cache=True)
def _scores(grid, x0, y0, res, scan, cx, cy, cth, nxy, nth, th_step):
    ny, nx = grid.shape
    k = scan.shape[0]
    out = np.zeros((2 * nth + 1, 2 * nxy + 1, 2 * nxy + 1))
    gx = np.empty(k, dtype=np.int64)
    gy = np.empty(k, dtype=np.int64)
    for it in range(-nth, nth + 1):
        th = cth + it * th_step
        c, s = np.cos(th), np.sin(th)
        for i in range(k):  # endpoint cells for the centre translation
            gx[i] = int(np.floor((cx + c * scan[i, 0] - s * scan[i, 1] - x0) / res + 0.5))
            gy[i] = int(np.floor((cy + s * scan[i, 0] + c * scan[i, 1] - y0) / res + 0.5))
        for jy in range(-nxy, nxy + 1):
            for jx in range(-nxy, nxy + 1):
                total = 0.0
                for i in range(k):
                    ix, iy = gx[i] + jx, gy[i] + jy
                    if 0 <= ix < nx and 0 <= iy < ny:
                        total += grid[iy, ix]
                out[it + nth, jy + nxy, jx + nxy] = total / max(k, 1)
    return out
