"""Frontiers of an occupancy grid: known free cells next to unknown space, clustered.

The grid is a :class:`~omni_navigation.costmap.grid.Costmap2D` holding the map's classes as
costmap values (see :func:`map_grid`): FREE_SPACE (0) for free cells, LETHAL_OBSTACLE for
occupied ones, NO_INFORMATION for unknown ones and INSCRIBED_INFLATED_OBSTACLE for cells in
between (neither free nor unknown). Cells are indexed ``data[iy, ix]``; cell arrays are (n, 2)
``(ix, iy)``; world coordinates [m] are in the grid's frame (the SLAM map's ``map``).

A frontier cell is a free cell with an unknown 4-neighbour. Unknown pockets smaller than
``min_pocket`` cells (holes between the lidar's beams far from the robot, the inside of short
walls) are not unknown space worth exploring and are ignored. Frontier cells are clustered
8-connected; a cluster longer than ``max_length`` is cut into pieces along its principal axis,
so that each piece's goal is near all of it. A cluster or piece is one :class:`Frontier`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..costmap.costs import (
    FREE_SPACE,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
)
from ..costmap.grid import Costmap2D

FOUR = ndimage.generate_binary_structure(2, 1)
EIGHT = ndimage.generate_binary_structure(2, 2)


def map_grid(occupancy: np.ndarray, resolution: float, origin_x: float, origin_y: float,
             free_below: int = 25, occupied_from: int = 65) -> Costmap2D:
    """The classes of an OccupancyGrid's data (int8 (h, w): -1 unknown, 0..100) as a grid:
    < ``free_below`` free, >= ``occupied_from`` occupied (map_server's 0.196 / 0.65)."""
    h, w = np.shape(occupancy)
    grid = Costmap2D(w, h, resolution, origin_x, origin_y, NO_INFORMATION)
    grid.data[:] = classes_of(occupancy, free_below, occupied_from)
    return grid


def classes_of(occupancy: np.ndarray, free_below: int = 25,
               occupied_from: int = 65) -> np.ndarray:
    """The classes of :func:`map_grid` for OccupancyGrid data (int8 (h, w)), as an array."""
    v = np.asarray(occupancy, dtype=np.int16)
    return np.where(v < 0, NO_INFORMATION,
                    np.where(v < free_below, FREE_SPACE,
                             np.where(v >= occupied_from, LETHAL_OBSTACLE,
                                      INSCRIBED_INFLATED_OBSTACLE))).astype(np.uint8)


def known_window(grid: Costmap2D, pad: int) -> tuple[slice, slice]:
    """(rows, columns) of the cells within ``pad`` cells of the bounding box of the known
    cells: where the explorer works (empty slices when nothing is known)."""
    known = grid.data != NO_INFORMATION
    rows, cols = np.flatnonzero(known.any(axis=1)), np.flatnonzero(known.any(axis=0))
    if rows.size == 0:
        return slice(0, 0), slice(0, 0)
    return (slice(max(0, rows[0] - pad), min(grid.size_y, rows[-1] + pad + 1)),
            slice(max(0, cols[0] - pad), min(grid.size_x, cols[-1] + pad + 1)))


def crop(grid: Costmap2D, window: tuple[slice, slice]) -> Costmap2D:
    """The cells ``window`` (rows, columns) of ``grid`` as a grid of their own (a copy)."""
    rows, cols = window
    res = grid.resolution
    out = Costmap2D(cols.stop - cols.start, rows.stop - rows.start, res,
                    grid.origin_x + cols.start * res, grid.origin_y + rows.start * res,
                    grid.default_value)
    out.data[:] = grid.data[rows, cols]
    return out


def window_over(grid: Costmap2D, other: Costmap2D, pad: int = 1) -> tuple[slice, slice]:
    """The cells of ``grid`` under ``other``'s extent, ``pad`` cells wider, clipped."""
    return world_window(grid, other.origin_x, other.origin_y,
                        other.origin_x + other.size_x * other.resolution,
                        other.origin_y + other.size_y * other.resolution, pad)


def world_window(grid: Costmap2D, xmin: float, ymin: float, xmax: float, ymax: float,
                 pad: int = 1) -> tuple[slice, slice]:
    """(rows, columns) of ``grid``'s cells under the world box [xmin, xmax] x [ymin, ymax]
    [m], ``pad`` cells wider, clipped to the grid."""
    x0, y0, _ = grid.world_to_map(xmin, ymin)
    x1, y1, _ = grid.world_to_map(xmax, ymax)
    return (slice(int(np.clip(y0 - pad, 0, grid.size_y)), int(np.clip(y1 + pad + 1, 0,
                                                                        grid.size_y))),
            slice(int(np.clip(x0 - pad, 0, grid.size_x)), int(np.clip(x1 + pad + 1, 0,
                                                                        grid.size_x))))


@dataclass
class Classes:
    """Boolean masks (h, w) of a map grid's cells."""

    free: np.ndarray
    occupied: np.ndarray  # occupied or in between: blocks the lidar's view
    unknown: np.ndarray  # unknown space worth exploring (small pockets removed)


def classify(grid: Costmap2D, min_pocket: int = 16) -> Classes:
    """The masks of ``grid``, unknown components (8-connected) of fewer than ``min_pocket``
    cells left out of ``unknown``."""
    d = grid.data
    unknown = d == NO_INFORMATION
    labels, n = ndimage.label(unknown, structure=EIGHT) if min_pocket > 1 else (None, 0)
    if n:
        sizes = np.bincount(labels.ravel(), minlength=n + 1)
        small = sizes < min_pocket
        small[0] = False
        unknown &= ~small[labels]
    return Classes(d == FREE_SPACE, (d == LETHAL_OBSTACLE) | (d == INSCRIBED_INFLATED_OBSTACLE),
                   unknown)


@dataclass
class Frontier:
    """One cluster of frontier cells and what the explorer worked out about it."""

    cells: np.ndarray  # (n, 2) int (ix, iy) in the map grid
    resolution: float  # [m/cell]
    centroid: np.ndarray  # (2,) [m]
    goal: np.ndarray | None = None  # (2,) [m] where the robot goes to see across it
    path_cost: float = np.inf  # [m] cost-weighted path length from the robot to the goal
    gain: float = 0.0  # [m^2] unknown area in view from the goal, within the sensor range
    cost: float = np.inf  # potential_scale * path_cost - gain_scale * gain (lower is better)
    dropped: str = ""  # why it is not worth visiting; "" = it is
    open: bool = False  # nothing beyond it within the sensor range (open space)

    @property
    def size(self) -> float:
        """Length [m]: the number of cells times the resolution."""
        return len(self.cells) * self.resolution

    @property
    def worth(self) -> bool:
        return not self.dropped


def frontier_mask(classes: Classes) -> np.ndarray:
    """Free cells with at least one unknown 4-neighbour."""
    near_unknown = ndimage.binary_dilation(classes.unknown, structure=FOUR)
    return classes.free & near_unknown


def find_frontiers(grid: Costmap2D, classes: Classes, keep: np.ndarray | None = None,
                   max_length: float = np.inf):
    """(labels (h, w) int, frontiers): the frontiers (8-connected clusters of frontier cells,
    pieces of at most ``max_length`` [m]), numbered 1..n in ``labels`` (0: no frontier) in the
    order of the list. ``keep`` (h, w) bool, if given, masks out frontier cells first."""
    mask = frontier_mask(classes)
    if keep is not None:
        mask &= keep
    labels, n = ndimage.label(mask, structure=EIGHT)
    if n == 0:
        return labels, []
    iy, ix = np.nonzero(labels)
    lab = labels[iy, ix]
    order = np.argsort(lab, kind="stable")
    ix, iy, lab = ix[order], iy[order], lab[order]
    starts = np.searchsorted(lab, np.arange(1, n + 1))
    ends = np.append(starts[1:], len(lab))
    max_cells = max(1, int(max_length / grid.resolution)) if np.isfinite(max_length) else None
    out = []
    for s, e in zip(starts, ends, strict=True):
        cells = np.stack([ix[s:e], iy[s:e]], axis=1)
        for piece in split(cells, max_cells):
            wx, wy = grid.map_to_world(piece[:, 0], piece[:, 1])
            out.append(Frontier(piece, grid.resolution, np.array([wx.mean(), wy.mean()])))
            labels[piece[:, 1], piece[:, 0]] = len(out)
    return labels, out


def split(cells: np.ndarray, max_cells: int | None) -> list[np.ndarray]:
    """``cells`` (n, 2) cut into pieces of at most about ``max_cells`` cells, consecutive
    along the cluster's principal axis (one piece if it is short enough or None)."""
    n = len(cells)
    if max_cells is None or n <= max_cells:
        return [cells]
    centred = cells - cells.mean(axis=0)
    _, _, vt = np.linalg.svd(centred.astype(float), full_matrices=False)
    order = np.argsort(centred @ vt[0], kind="stable")
    pieces = int(np.ceil(n / max_cells))
    return [cells[idx] for idx in np.array_split(order, pieces)]
