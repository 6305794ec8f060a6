"""A map made in a simulated world, judged against the world's SDF (ground truth, no rospy).

- ``explored_pct``: share [%] of the *reachable free area* known free in the map: the cells
  where the robot's centre keeps ``clearance`` from every wall, connected to the spawn
  (:func:`omni_sim.sdf_world.reachable`, on a 0.05 m raster over the walls' bounding box plus
  1 m: an open world counts that much of its outside);
- ``wall_err_m``: mean distance [m] from the centres of the map's occupied cells to the nearest
  wall footprint (0 inside one), ``wall_err_p95_m`` its 95th percentile.

The map's frame is placed in the world at ``map_pose`` (x, y, yaw): the spawn pose for a SLAM
map, whose frame starts where the robot does.
"""
from __future__ import annotations

import numpy as np

from omni_common.grid import GridGeometry
from omni_common.se2 import inverse_transform_points, transform_points
from omni_sim.sdf_world import Rect, distance_to_walls, reachable

RASTER = 0.05  # [m]
MARGIN = 1.0  # [m] around the walls' bounding box


def to_world(xy, pose) -> np.ndarray:
    """Points (n, 2) of a frame placed at ``pose`` (x, y, yaw) in the world -> world."""
    return transform_points(pose, np.asarray(xy, dtype=float).reshape(-1, 2))


def to_frame(xy, pose) -> np.ndarray:
    """World points (n, 2) -> the frame placed at ``pose``."""
    return inverse_transform_points(pose, np.asarray(xy, dtype=float).reshape(-1, 2))


def reachable_region(shapes, start, clearance: float):
    """(mask (h, w), origin (x, y), resolution) of the reachable free area (module doc)."""
    pts = [np.asarray(start, dtype=float)[:2]]
    for sh in shapes:
        if isinstance(sh, Rect):
            pts.extend(sh.corners())
        else:
            pts.extend([[sh.cx - sh.radius, sh.cy - sh.radius], [sh.cx + sh.radius,
                                                                 sh.cy + sh.radius]])
    pts = np.array(pts)
    lo = np.floor((pts.min(axis=0) - MARGIN) / RASTER) * RASTER
    w, h = (int(v) for v in np.ceil((pts.max(axis=0) + MARGIN - lo) / RASTER))
    return reachable(shapes, lo, RASTER, w, h, start, clearance), lo, RASTER


def map_figures(data: np.ndarray, resolution: float, origin, map_pose, shapes, start,
                clearance: float, region=None) -> dict:
    """Figures of an OccupancyGrid-ordered map (int8 (h, w), -1 / 0 / 100, row 0 at
    ``origin`` (x, y) in the map frame). ``region`` is a precomputed reachable_region."""
    data = np.asarray(data)
    mask, lo, res = region if region is not None else reachable_region(shapes, start,
                                                                       clearance)
    iy, ix = np.nonzero(mask)
    region_cells = GridGeometry(lo[0], lo[1], res, mask.shape[1], mask.shape[0])
    cells = np.stack(region_cells.cell_to_world(ix, iy), axis=1)
    local = to_frame(cells, map_pose)
    grid = GridGeometry(origin[0], origin[1], resolution, data.shape[1], data.shape[0])
    mx, my = grid.world_to_cell(local[:, 0], local[:, 1])
    inside = grid.contains(mx, my)
    known = np.zeros(len(cells), dtype=bool)
    known[inside] = data[my[inside], mx[inside]] == 0
    out = {"explored_pct": 100.0 * float(known.mean()) if len(cells) else 0.0,
           "reachable_m2": float(len(cells)) * res * res,
           "explored_m2": float(np.count_nonzero(known)) * res * res}
    oy, ox = np.nonzero(data == 100)
    if len(ox) == 0:
        return {**out, "wall_err_m": float("inf"), "wall_err_p95_m": float("inf")}
    occ = to_world(np.stack(grid.cell_to_world(ox, oy), axis=1), map_pose)
    err = distance_to_walls(shapes, occ)
    return {**out, "wall_err_m": float(err.mean()),
            "wall_err_p95_m": float(np.percentile(err, 95)), "occupied_cells": int(len(occ))}
