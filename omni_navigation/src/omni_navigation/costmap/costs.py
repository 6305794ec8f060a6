"""Cost values of costmap_2d and their translation to nav_msgs/OccupancyGrid values."""
from __future__ import annotations

import numpy as np

FREE_SPACE = 0
INSCRIBED_INFLATED_OBSTACLE = 253
LETHAL_OBSTACLE = 254
NO_INFORMATION = 255


def occupancy_from_costs(costs: np.ndarray) -> np.ndarray:
    """int8 OccupancyGrid data for a uint8 cost array, as costmap_2d's Costmap2DPublisher.

    0 -> 0, 253 -> 99, 254 -> 100, 255 -> -1, 1..252 -> 1 + 97 (c - 1) / 251.
    """
    c = np.asarray(costs, dtype=np.int32)
    out = 1 + (97 * (c - 1)) // 251
    out = np.where(c == FREE_SPACE, 0, out)
    out = np.where(c == INSCRIBED_INFLATED_OBSTACLE, 99, out)
    out = np.where(c == LETHAL_OBSTACLE, 100, out)
    out = np.where(c == NO_INFORMATION, -1, out)
    return out.astype(np.int8)


def costs_from_published(occ: np.ndarray) -> np.ndarray:
    """uint8 costs of a costmap published as OccupancyGrid (the inverse of
    :func:`occupancy_from_costs`): -1 -> 255, 100 -> 254, 99 -> 253, 0 -> 0, and 1..98 -> the
    least cost that publishes as that value (a cost read back is at most 2 below the original)."""
    v = np.clip(np.asarray(occ, dtype=np.int32), -1, 100)
    out = 1 + (251 * (v - 1) + 96) // 97
    out = np.where(v <= 0, FREE_SPACE, out)
    out = np.where(v == 99, INSCRIBED_INFLATED_OBSTACLE, out)
    out = np.where(v == 100, LETHAL_OBSTACLE, out)
    out = np.where(v < 0, NO_INFORMATION, out)
    return out.astype(np.uint8)


def costs_from_occupancy(occ: np.ndarray, lethal_threshold: int = 100, unknown_value: int = -1,
                         track_unknown: bool = True, trinary: bool = True) -> np.ndarray:
    """uint8 costs of an OccupancyGrid (-1 / 0..100), as costmap_2d's StaticLayer interpretValue."""
    v = np.asarray(occ, dtype=np.int32)
    if trinary:
        out = np.where(v >= lethal_threshold, LETHAL_OBSTACLE, FREE_SPACE)
    else:
        scaled = (v * LETHAL_OBSTACLE) // 100
        out = np.where(v >= lethal_threshold, LETHAL_OBSTACLE, np.clip(scaled, 0, 252))
    unknown = v == unknown_value
    out = np.where(unknown, NO_INFORMATION if track_unknown else FREE_SPACE, out)
    return out.astype(np.uint8)
