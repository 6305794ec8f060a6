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

from omni_sim.sdf_world import Rect, distance_to_walls, reachable

RASTER = 0.05  # [m]
MARGIN = 1.0  # [m] around the walls' bounding box


def to_world(xy, pose) -> np.ndarray:
    """Points (n, 2) of a frame placed at ``pose`` (x, y, yaw) in the world -> world."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return np.stack([pose[0] + c * xy[:, 0] - s * xy[:, 1],
                     pose[1] + s * xy[:, 0] + c * xy[:, 1]], axis=1)


def to_frame(xy, pose) -> np.ndarray:
    """World points (n, 2) -> the frame placed at ``pose``."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    d = np.asarray(xy, dtype=float).reshape(-1, 2) - np.asarray(pose[:2], dtype=float)
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)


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
    cells = np.stack([lo[0] + (ix + 0.5) * res, lo[1] + (iy + 0.5) * res], axis=1)
    local = to_frame(cells, map_pose)
    mx = np.floor((local[:, 0] - origin[0]) / resolution).astype(int)
    my = np.floor((local[:, 1] - origin[1]) / resolution).astype(int)
    inside = (mx >= 0) & (my >= 0) & (mx < data.shape[1]) & (my < data.shape[0])
    known = np.zeros(len(cells), dtype=bool)
    known[inside] = data[my[inside], mx[inside]] == 0
    out = {"explored_pct": 100.0 * float(known.mean()) if len(cells) else 0.0,
           "reachable_m2": float(len(cells)) * res * res,
           "explored_m2": float(np.count_nonzero(known)) * res * res}
    oy, ox = np.nonzero(data == 100)
    if len(ox) == 0:
        return {**out, "wall_err_m": float("inf"), "wall_err_p95_m": float("inf")}
    occ = to_world(np.stack([origin[0] + (ox + 0.5) * resolution,
                             origin[1] + (oy + 0.5) * resolution], axis=1), map_pose)
    err = distance_to_walls(shapes, occ)
    return {**out, "wall_err_m": float(err.mean()),
            "wall_err_p95_m": float(np.percentile(err, 95)), "occupied_cells": int(len(occ))}
