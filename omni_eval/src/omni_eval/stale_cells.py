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


class WallDistances:
    """``distance_to_walls(walls, points)``, remembered per point (to KEY_STEP): a costmap's
    lethal cells are mostly the same from one sample to the next, and the exact distance to
    every wall segment costs about 50 ms for a maze's global costmap."""

    KEY_STEP = 1e-4  # [m] points closer than this share a key

    def __init__(self, walls):
        self.walls = walls
        self.keys = np.zeros(0, dtype=np.int64)    # sorted
        self.values = np.zeros(0)

    def _key(self, pts: np.ndarray) -> np.ndarray:
        q = np.round(pts / self.KEY_STEP).astype(np.int64)
        return q[:, 0] * (1 << 32) + q[:, 1]

    def __call__(self, points) -> np.ndarray:
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        if not self.walls:
            return np.full(len(pts), np.inf)
        keys = self._key(pts)
        at = np.searchsorted(self.keys, keys).clip(0, max(len(self.keys) - 1, 0))
        known = (self.keys[at] == keys) if len(self.keys) else np.zeros(len(keys), bool)
        out = np.empty(len(pts))
        out[known] = self.values[at[known]]
        if not known.all():
            new_keys, first = np.unique(keys[~known], return_index=True)
            new_values = distance_to_walls(self.walls, pts[~known][first])
            out[~known] = new_values[np.searchsorted(new_keys, keys[~known])]
            keys_all = np.concatenate([self.keys, new_keys])
            order = np.argsort(keys_all, kind="stable")
            self.keys = keys_all[order]
            self.values = np.concatenate([self.values, new_values])[order]
        return out


def object_distance(points: np.ndarray, walls, circles, wall_distance=None) -> np.ndarray:
    """Distance [m] from each world point (n, 2) to the nearest wall footprint or circle
    (k, 3: x, y, radius), 0 inside one. ``wall_distance``: a :class:`WallDistances` of
    ``walls`` to use instead of computing every distance."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if wall_distance is not None:
        best = wall_distance(pts)
    else:
        best = distance_to_walls(walls, pts) if walls else np.full(len(pts), np.inf)
    circ = np.asarray(circles, dtype=float).reshape(-1, 3)
    if len(circ):
        d = np.linalg.norm(pts[:, None, :] - circ[None, :, :2], axis=-1) - circ[None, :, 2]
        best = np.minimum(best, np.maximum(d, 0.0).min(axis=1))
    return best


def stale_cells(data, resolution, origin, frame_in_world, walls, circles,
                within: float = WITHIN, wall_distance=None) -> StaleCount:
    """Count the lethal cells of a grid (in a frame at ``frame_in_world`` (x, y, yaw)) with no
    wall and no circle within ``within`` of their centre (``wall_distance``: see
    :func:`object_distance`)."""
    centres = lethal_centres(data, resolution, origin)
    if not len(centres):
        return StaleCount(0, 0, None)
    world = transform_points(np.asarray(frame_in_world, dtype=float), centres)
    stale = object_distance(world, walls, circles, wall_distance) > within
    worst = tuple(round(float(v), 3) for v in world[np.argmax(stale)]) if stale.any() else None
    return StaleCount(len(centres), int(stale.sum()), worst)
