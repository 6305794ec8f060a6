"""Messages <-> the costmap core: laser scans to points, costmaps and footprints to messages."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point32, PolygonStamped
from nav_msgs.msg import OccupancyGrid

from omni_common.conversions import map_metadata

from .costs import occupancy_from_costs
from .grid import Costmap2D


def occupancy_grid_msg(costmap: Costmap2D, frame: str, stamp) -> OccupancyGrid:
    """A costmap as nav_msgs/OccupancyGrid (costmap_2d's cost -> occupancy translation)."""
    msg = OccupancyGrid()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.info = map_metadata(costmap.data.shape, costmap.resolution,
                            (costmap.origin_x, costmap.origin_y, 0.0), stamp)
    msg.data = occupancy_from_costs(costmap.data).ravel().tolist()
    return msg


def footprint_msg(points: np.ndarray, frame: str, stamp) -> PolygonStamped:
    msg = PolygonStamped()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.polygon.points = [Point32(float(x), float(y), 0.0) for x, y in points]
    return msg


def laser_points(scan, inf_is_valid: bool):
    """(hits (n, 2), clear ends (m, 2)) in the scan's frame; NaN dropped, inf -> range_max
    for clearing only when inf_is_valid (costmap_2d's laser handling)."""
    r = np.asarray(scan.ranges, dtype=float)
    a = scan.angle_min + scan.angle_increment * np.arange(len(r))
    hit = np.isfinite(r) & (r >= scan.range_min) & (r < scan.range_max)
    ends_r = r.copy()
    clear = hit.copy()
    if inf_is_valid:
        far = np.isposinf(r) | (np.isfinite(r) & (r >= scan.range_max))
        ends_r[far] = scan.range_max
        clear |= far
    pts = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    ends = np.stack([ends_r * np.cos(a), ends_r * np.sin(a)], axis=1)
    return pts[hit], ends[clear]
