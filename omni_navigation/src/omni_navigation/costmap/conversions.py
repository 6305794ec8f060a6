"""Messages <-> the costmap core: scans and clouds to points, costmaps and footprints to
messages, tf transforms to 3-D rigid motions."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point32, PolygonStamped
from map_msgs.msg import OccupancyGridUpdate
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import PointField

from omni_common.conversions import OccupancyGridArray, grid_update_msg, map_metadata
from omni_common.se2 import beam_endpoints

from .costs import occupancy_from_costs
from .grid import Costmap2D

_NUMPY = {PointField.INT8: "i1", PointField.UINT8: "u1", PointField.INT16: "i2",
          PointField.UINT16: "u2", PointField.INT32: "i4", PointField.UINT32: "u4",
          PointField.FLOAT32: "f4", PointField.FLOAT64: "f8"}


def occupancy_grid_msg(costmap: Costmap2D, frame: str, stamp) -> OccupancyGrid:
    """A costmap as nav_msgs/OccupancyGrid (costmap_2d's cost -> occupancy translation)."""
    msg = OccupancyGridArray()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.info = map_metadata(costmap.data.shape, costmap.resolution,
                            (costmap.origin_x, costmap.origin_y, 0.0), stamp)
    msg.data = np.ascontiguousarray(occupancy_from_costs(costmap.data), dtype=np.int8).ravel()
    return msg


def occupancy_update_msg(costmap: Costmap2D, window, frame: str, stamp) -> OccupancyGridUpdate:
    """The cells [x0, x1) x [y0, y1) of a costmap as map_msgs/OccupancyGridUpdate."""
    x0, y0, x1, y1 = window
    return grid_update_msg(occupancy_from_costs(costmap.data[y0:y1, x0:x1]), x0, y0, frame,
                           stamp)


def update_from_msg(msg: OccupancyGridUpdate):
    """(x, y, occupancy (height, width) int8) of a map update; ValueError when malformed."""
    if len(msg.data) != msg.width * msg.height:
        raise ValueError(f"map update of {msg.width} x {msg.height} cells carries "
                         f"{len(msg.data)} values")
    data = np.array(msg.data, dtype=np.int8).reshape(msg.height, msg.width)  # a copy
    return int(msg.x), int(msg.y), data


def footprint_msg(points: np.ndarray, frame: str, stamp) -> PolygonStamped:
    msg = PolygonStamped()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.polygon.points = [Point32(float(x), float(y), 0.0) for x, y in points]
    return msg


def laser_points(scan, inf_is_valid: bool):
    """(hits (n, 3), clear ends (m, 3)) in the scan's frame (z = 0); NaN dropped, inf ->
    range_max for clearing only when inf_is_valid (costmap_2d's laser handling)."""
    r = np.asarray(scan.ranges, dtype=float)
    a = scan.angle_min + scan.angle_increment * np.arange(len(r))
    hit = np.isfinite(r) & (r >= scan.range_min) & (r < scan.range_max)
    ends_r = r.copy()
    clear = hit.copy()
    if inf_is_valid:
        far = np.isposinf(r) | (np.isfinite(r) & (r >= scan.range_max))
        ends_r[far] = scan.range_max
        clear |= far
    zeros = np.zeros((len(r), 1))
    pts = np.hstack([beam_endpoints(np.zeros(3), a, r), zeros])
    ends = np.hstack([beam_endpoints(np.zeros(3), a, ends_r), zeros])
    return pts[hit], ends[clear]


def cloud_points(msg) -> np.ndarray:
    """The finite (x, y, z) points (n, 3) of a sensor_msgs/PointCloud."""
    pts = np.array([(p.x, p.y, p.z) for p in msg.points], dtype=float).reshape(-1, 3)
    return pts[np.all(np.isfinite(pts), axis=1)]


def cloud2_points(msg) -> np.ndarray:
    """The finite (x, y, z) points (n, 3) of a sensor_msgs/PointCloud2 (any layout that has
    x, y, z fields); ValueError when it lacks them or its size is inconsistent."""
    fields = {f.name: f for f in msg.fields}
    if not {"x", "y", "z"} <= set(fields):
        raise ValueError(f"cloud without x, y, z fields (has {', '.join(fields) or 'none'})")
    n = msg.width * msg.height
    if msg.point_step <= 0 or len(msg.data) < n * msg.point_step:
        raise ValueError(f"cloud of {n} points of {msg.point_step} bytes carries "
                         f"{len(msg.data)} bytes")
    order = ">" if msg.is_bigendian else "<"
    dtype = np.dtype({"names": ["x", "y", "z"],
                      "formats": [order + _NUMPY[fields[k].datatype] for k in "xyz"],
                      "offsets": [fields[k].offset for k in "xyz"],
                      "itemsize": msg.point_step})
    raw = np.frombuffer(bytes(msg.data), dtype=dtype, count=n) if msg.row_step == \
        msg.width * msg.point_step else np.concatenate([
            np.frombuffer(bytes(msg.data[r * msg.row_step:r * msg.row_step + msg.width *
                                         msg.point_step]), dtype=dtype, count=msg.width)
            for r in range(msg.height)])
    pts = np.stack([raw["x"], raw["y"], raw["z"]], axis=1).astype(float)
    return pts[np.all(np.isfinite(pts), axis=1)]


def rigid_from_transform(t) -> tuple[np.ndarray, np.ndarray]:
    """(rotation (3, 3), translation (3,)) of a geometry_msgs/Transform(Stamped)."""
    t = getattr(t, "transform", t)
    q = np.array([t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z], dtype=float)
    w, x, y, z = q / np.linalg.norm(q)
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return rot, np.array([t.translation.x, t.translation.y, t.translation.z], dtype=float)
