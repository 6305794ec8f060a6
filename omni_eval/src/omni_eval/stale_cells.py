"""Stale obstacle cells of a costmap against the world's truth (no rospy).

A lethal cell is stale when nothing is near its centre: no wall of the world within ``within``
(0.1 m) and no moving object (a walker's cylinder, another robot's disc) within it either. The
costmap is given in its own frame with the pose of that frame in the world (the simulator's
ground truth composed with the robot's pose in the frame, so localisation error does not count).
Units SI (m); cell values as nav_msgs/OccupancyGrid carries them (100 = lethal).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import transform_points
from omni_sim.sdf_world import distance_to_walls

LETHAL = 100      # costmap_2d's translation of LETHAL_OBSTACLE (254) into an OccupancyGrid
WITHIN = 0.1      # [m] an object this near a lethal cell's centre makes the cell not stale


@dataclass(frozen=True)
class StaleCount:
    lethal: int          # lethal cells in the grid
    stale: int           # of them, with no object within ``within`` of the centre
    worst: tuple | None  # (x, y) [m] in the world of one stale cell, or None


def lethal_centres(data: np.ndarray, resolution: float, origin, lethal: int = LETHAL
                   ) -> np.ndarray:
    """Frame coordinates (n, 2) [m] of the centres of the cells >= ``lethal`` of
    ``data`` (height, width), whose cell (0, 0) has its lower-left corner at ``origin`` (x, y,
    yaw) of the grid's frame."""
    rows, cols = np.nonzero(np.asarray(data) >= lethal)
    local = np.column_stack([(cols + 0.5) * resolution, (rows + 0.5) * resolution])
    return transform_points(np.asarray(origin, dtype=float), local) if len(local) else local


def object_distance(points: np.ndarray, walls, circles) -> np.ndarray:
    """Distance [m] from each world point (n, 2) to the nearest wall footprint or circle
    (k, 3: x, y, radius), 0 inside one."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    best = distance_to_walls(walls, pts) if walls else np.full(len(pts), np.inf)
    circ = np.asarray(circles, dtype=float).reshape(-1, 3)
    if len(circ):
        d = np.linalg.norm(pts[:, None, :] - circ[None, :, :2], axis=-1) - circ[None, :, 2]
        best = np.minimum(best, np.maximum(d, 0.0).min(axis=1))
    return best


def stale_cells(data, resolution, origin, frame_in_world, walls, circles,
                within: float = WITHIN) -> StaleCount:
    """Count the lethal cells of a grid (in a frame at ``frame_in_world`` (x, y, yaw)) with no
    wall and no circle within ``within`` of their centre."""
    centres = lethal_centres(data, resolution, origin)
    if not len(centres):
        return StaleCount(0, 0, None)
    world = transform_points(np.asarray(frame_in_world, dtype=float), centres)
    stale = object_distance(world, walls, circles) > within
    worst = tuple(round(float(v), 3) for v in world[np.argmax(stale)]) if stale.any() else None
    return StaleCount(len(centres), int(stale.sum()), worst)
