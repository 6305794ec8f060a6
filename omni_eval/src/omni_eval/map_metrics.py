"""Map quality against a world's true walls (SDF boxes): the figures of bench/slam_maze.py.

- ``wall_err_m``: mean distance [m] from the centres of occupied cells to the nearest wall
  footprint (0 for a centre inside a wall);
- ``wall_far_pct``: share [%] of the occupied cells farther than ``FAR`` (0.15 m) from every
  wall: a folded or doubled wall (a corridor drawn twice, a wing at an angle) puts whole walls
  there, while noise and the robot's own blind spots put a few cells;
- ``wall_seen_pct``: share [%] of the true wall surface (box outlines, sampled every 0.05 m, less
  the parts inside other walls and the outer faces of the world's bounding walls) that has an
  occupied cell centre within ``radius`` (0.1 m).

``aligned_map_figures`` gives the same figures after placing the map on the walls by the rigid
motion that fits it best, and that motion: for a map whose frame the odometry set askew.

The trajectory's figures are :mod:`omni_eval.trajectory_metrics`'.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from omni_common.grid import GridGeometry
from omni_common.se2 import inverse_transform_points, transform_points

FAR = 0.15  # [m] an occupied cell farther than this from every wall is on no wall
ALIGN_CAP = 0.3  # [m] a cell's distance to the walls counts up to this in the alignment


@dataclass(frozen=True)
class WallBox:
    """A wall's footprint: centre (x, y) [m], half length / half width [m], yaw [rad]."""

    x: float
    y: float
    hx: float
    hy: float
    yaw: float


def _pose(el) -> tuple[float, float, float, float]:
    """(x, y, z, yaw) of an SDF element's <pose> child (zeros if absent)."""
    p = el.find("pose")
    if p is None or not (p.text or "").strip():
        return 0.0, 0.0, 0.0, 0.0
    v = [float(a) for a in p.text.split()]
    return v[0], v[1], v[2], v[5]


def _compose(a, b):
    x, y = transform_points((a[0], a[1], a[3]), (b[0], b[1]))
    return (float(x), float(y), a[2] + b[2], a[3] + b[3])


def wall_boxes(sdf_path, min_height: float = 0.2) -> list[WallBox]:
    """Box collisions of an SDF world taller than ``min_height`` [m] (walls, furniture)."""
    root = ET.parse(Path(sdf_path)).getroot()
    boxes = []
    for model in root.iter("model"):
        mp = _pose(model)
        for link in model.iter("link"):
            lp = _compose(mp, _pose(link))
            for col in link.iter("collision"):
                size = col.find("geometry/box/size")
                if size is None:
                    continue
                sx, sy, sz = (float(v) for v in size.text.split())
                cp = _compose(lp, _pose(col))
                if sz >= min_height:
                    boxes.append(WallBox(cp[0], cp[1], sx / 2, sy / 2, cp[3]))
    return boxes


def distance_to_walls(x, y, boxes: list[WallBox]) -> np.ndarray:
    """Distance [m] from points to the nearest box footprint (0 inside one)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    best = np.full(x.shape, np.inf)
    for b in boxes:
        local = inverse_transform_points((b.x, b.y, b.yaw), np.stack([x, y], axis=-1))
        lx, ly = local[..., 0], local[..., 1]
        d = np.hypot(np.maximum(np.abs(lx) - b.hx, 0), np.maximum(np.abs(ly) - b.hy, 0))
        best = np.minimum(best, d)
    return best


def wall_surface(boxes: list[WallBox], step: float = 0.05, probe: float = 0.03) -> np.ndarray:
    """Points (K, 2) on the visible outline of the walls, every ``step`` [m].

    A point of a box's outline counts if the point ``probe`` [m] out along the outline's normal
    is free (in no box) and inside the bounding box of all walls (outer faces do not count).
    """
    pts, probes = [], []
    for b in boxes:
        corners = [(-b.hx, -b.hy), (b.hx, -b.hy), (b.hx, b.hy), (-b.hx, b.hy), (-b.hx, -b.hy)]
        for (ax, ay), (bx, by) in zip(corners[:-1], corners[1:], strict=True):
            length = math.hypot(bx - ax, by - ay)
            n = max(int(length / step), 1)
            t = (np.arange(n) + 0.5) / n
            lx, ly = ax + t * (bx - ax), ay + t * (by - ay)
            nx, ny = (by - ay) / length, -(bx - ax) / length  # outward for this corner order
            for ox, oy, out in ((0.0, 0.0, pts), (probe * nx, probe * ny, probes)):
                px, py = lx + ox, ly + oy
                out.append(transform_points((b.x, b.y, b.yaw), np.stack([px, py], axis=1)))
    pts, probes = np.concatenate(pts), np.concatenate(probes)
    free = distance_to_walls(probes[:, 0], probes[:, 1], boxes) > 0.0
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    inside = np.all((probes >= lo) & (probes <= hi), axis=1)
    return pts[free & inside]


def occupied_centres(data: np.ndarray, resolution: float, origin) -> np.ndarray:
    """Centres (K, 2) [m] of the occupied cells (value 100) of an OccupancyGrid-ordered grid."""
    data = np.asarray(data)
    iy, ix = np.nonzero(data == 100)
    geometry = GridGeometry(origin[0], origin[1], resolution, data.shape[1], data.shape[0])
    return np.stack(geometry.cell_to_world(ix, iy), axis=1)


def map_figures(data: np.ndarray, resolution: float, origin, boxes: list[WallBox],
                radius: float = 0.1) -> dict:
    return point_figures(occupied_centres(data, resolution, origin), boxes, radius)


def aligned_map_figures(data: np.ndarray, resolution: float, origin, boxes: list[WallBox],
                        radius: float = 0.1) -> tuple[dict, np.ndarray]:
    """(the figures of the map placed on the walls, that placement (x, y, yaw) [m, m, rad]).

    A SLAM map's frame is its first scan's odometry pose: where the odometry's heading is off
    then (a gyro bias while the robot waits), the whole map is turned by it, however good it is
    in itself. The placement is the rigid motion of the map frame that minimises the mean
    distance of the occupied cells to the walls (each capped at ``ALIGN_CAP``, so stray cells
    do not pull), from the identity.
    """
    from scipy.optimize import minimize
    occ = occupied_centres(data, resolution, origin)
    if len(occ) == 0:
        return point_figures(occ, boxes, radius), np.zeros(3)

    def cost(pose):
        moved = transform_points(pose, occ)
        return float(np.mean(np.minimum(distance_to_walls(moved[:, 0], moved[:, 1], boxes),
                                        ALIGN_CAP)))

    start = np.zeros(3)
    fit = minimize(cost, start, method="Nelder-Mead",
                   options={"xatol": 1e-4, "fatol": 1e-7, "initial_simplex":
                            [start, [0.02, 0, 0], [0, 0.02, 0], [0, 0, np.radians(0.5)]]})
    pose = fit.x if fit.fun < cost(start) else start
    return point_figures(transform_points(pose, occ), boxes, radius), pose


def point_figures(occ: np.ndarray, boxes: list[WallBox], radius: float = 0.1) -> dict:
    """The figures of occupied cell centres ``occ`` (K, 2) [m] in the world frame."""
    if len(occ) == 0:
        return {"wall_err_m": float("inf"), "wall_seen_pct": 0.0, "occupied_cells": 0}
    err = distance_to_walls(occ[:, 0], occ[:, 1], boxes)
    surface = wall_surface(boxes)
    d, _ = cKDTree(occ).query(surface, distance_upper_bound=radius)
    return {"wall_err_m": float(err.mean()), "wall_err_p95_m": float(np.percentile(err, 95)),
            "wall_far_pct": float(100.0 * np.mean(err > FAR)),
            "wall_seen_pct": float(100.0 * np.mean(np.isfinite(d))),
            "occupied_cells": int(len(occ))}

