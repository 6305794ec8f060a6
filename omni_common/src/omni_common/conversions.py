"""The messages every package converts, to and from the cores' plain numbers (a ROS adapter).

Planar poses are arrays ``(x [m], y [m], yaw [rad])``; roll and pitch of a message are ignored.
Occupancy grids are int8 arrays ``(height, width)`` with row 0 at the origin (-1 unknown,
0..100 occupancy), as nav_msgs/OccupancyGrid stores them. Package-specific messages (scans with
each package's range semantics, clouds, markers) stay in the package's own ``conversions``.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Pose, PoseStamped, Quaternion, Transform, TransformStamped, Twist
from map_msgs.msg import OccupancyGridUpdate
from nav_msgs.msg import MapMetaData, OccupancyGrid, Path
from rospy.numpy_msg import numpy_msg

from omni_common.se2 import quaternion_from_yaw, yaw_from_quaternion

# The grids' messages with their cells as a numpy array: the same messages on the wire (type and
# md5 alike, any publisher or subscriber talks to them), (de)serialised as one buffer instead of
# one Python int per cell: an 800 x 800 map sent in 0.5 ms instead of 33 ms and received in
# 0.5 ms instead of 50 ms, time a node's other threads (move_base's control cycle) waited for.
# Subscribe with these classes; a received grid's data is read-only (grid_from_msg copies it).
OccupancyGridArray = numpy_msg(OccupancyGrid)
OccupancyGridUpdateArray = numpy_msg(OccupancyGridUpdate)


# --- poses and transforms -------------------------------------------------------------------
def pose2d_from_pose(p) -> np.ndarray:
    """geometry_msgs/Pose -> (x, y, yaw)."""
    q = p.orientation
    return np.array([p.position.x, p.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)])


def pose2d_from_transform(t) -> np.ndarray:
    """geometry_msgs/Transform or TransformStamped -> (x, y, yaw) of the child in the parent."""
    t = getattr(t, 'transform', t)
    q = t.rotation
    return np.array([t.translation.x, t.translation.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)])


def quaternion_is_valid(q) -> bool:
    """A finite quaternion that is not all zeros (it can be normalised)."""
    vals = [q.x, q.y, q.z, q.w]
    return all(math.isfinite(v) for v in vals) and sum(v * v for v in vals) > 1e-6


def quaternion_msg(yaw: float) -> Quaternion:
    return Quaternion(*quaternion_from_yaw(float(yaw)))


def pose_msg(pose) -> Pose:
    """(x, y, yaw) -> geometry_msgs/Pose."""
    p = Pose()
    p.position.x, p.position.y = float(pose[0]), float(pose[1])
    p.orientation = quaternion_msg(pose[2])
    return p


def pose_stamped(pose, frame: str, stamp) -> PoseStamped:
    """(x, y, yaw) in ``frame`` -> geometry_msgs/PoseStamped."""
    msg = PoseStamped()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.pose = pose_msg(pose)
    return msg


def transform_msg(pose) -> Transform:
    """(x, y, yaw) of a child frame in its parent -> geometry_msgs/Transform."""
    t = Transform()
    t.translation.x, t.translation.y = float(pose[0]), float(pose[1])
    t.rotation = quaternion_msg(pose[2])
    return t


def transform_stamped(pose, parent: str, child: str, stamp) -> TransformStamped:
    """(x, y, yaw) -> geometry_msgs/TransformStamped parent -> child."""
    t = TransformStamped()
    t.header.frame_id, t.header.stamp, t.child_frame_id = parent, stamp, child
    t.transform = transform_msg(pose)
    return t


def path_msg(poses, frame: str, stamp) -> Path:
    """Poses (n, 3) in ``frame`` -> nav_msgs/Path."""
    msg = Path()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.poses = [pose_stamped(p, frame, stamp) for p in np.asarray(poses).reshape(-1, 3)]
    return msg


# --- laser scans ----------------------------------------------------------------------------
def scan_problem(msg) -> str | None:
    """Why a sensor_msgs/LaserScan cannot be used at all, or None: no beams, range limits that
    are not 0 <= range_min < range_max < inf, angles that are not finite, or a number of ranges
    that its angles do not give (angle_max = angle_min + (n - 1) angle_increment, +-1 beam).
    NaN / inf ranges are readings each package handles (no reading, no return)."""
    n = len(msg.ranges)
    if n == 0:
        return 'scan has no beams'
    if not (math.isfinite(msg.range_max) and math.isfinite(msg.range_min)
            and 0.0 <= msg.range_min < msg.range_max):
        return f'scan range limits [{msg.range_min}, {msg.range_max}] are not usable'
    if not all(math.isfinite(v) for v in (msg.angle_min, msg.angle_max, msg.angle_increment)):
        return 'scan angles are not finite'
    if msg.angle_increment != 0.0:
        expected = int(round((msg.angle_max - msg.angle_min) / msg.angle_increment)) + 1
        if abs(n - expected) > 1:
            return (f'scan has {n} ranges, its angles [{msg.angle_min:.3f}, '
                    f'{msg.angle_max:.3f}] step {msg.angle_increment:.4f} need {expected}')
    return None


# --- twists ---------------------------------------------------------------------------------
def twist_from_msg(msg) -> np.ndarray:
    """geometry_msgs/Twist -> array (vx [m/s], vy [m/s], wz [rad/s]) of the planar part."""
    return np.array([msg.linear.x, msg.linear.y, msg.angular.z], dtype=float)


def twist_msg(twist) -> Twist:
    """(vx, vy, wz) -> geometry_msgs/Twist."""
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = (float(v) for v in twist)
    return msg


# --- occupancy grids ------------------------------------------------------------------------
def grid_from_msg(msg) -> tuple[np.ndarray, float, tuple]:
    """nav_msgs/OccupancyGrid -> (int8 grid (height, width), resolution [m], origin (x, y, yaw)).

    Raises ValueError for a grid whose data does not fill width x height, whose resolution is
    not a positive number or whose origin is not finite.
    """
    info = msg.info
    if info.width * info.height != len(msg.data):
        raise ValueError(f'map of {info.width} x {info.height} cells has {len(msg.data)} values')
    if not (math.isfinite(info.resolution) and info.resolution > 0.0):
        raise ValueError(f'map resolution {info.resolution} is not a positive number')
    p, q = info.origin.position, info.origin.orientation
    if not all(math.isfinite(v) for v in (p.x, p.y, q.x, q.y, q.z, q.w)):
        raise ValueError(f'map origin ({p.x}, {p.y}) with orientation ({q.x}, {q.y}, {q.z}, '
                         f'{q.w}) is not a finite pose')
    data = np.array(msg.data, dtype=np.int8).reshape(info.height, info.width)  # a copy
    return data, float(info.resolution), tuple(float(v) for v in pose2d_from_pose(info.origin))


def map_metadata(shape, resolution: float, origin, stamp) -> MapMetaData:
    """nav_msgs/MapMetaData of a grid of ``shape`` (height, width) at ``origin`` (x, y, yaw)."""
    info = MapMetaData()
    info.map_load_time = stamp
    info.resolution = float(resolution)
    info.height, info.width = int(shape[0]), int(shape[1])
    info.origin = pose_msg(origin)
    return info


def grid_to_msg(data: np.ndarray, resolution: float, origin, frame_id: str,
                stamp) -> OccupancyGrid:
    """int8 grid (height, width), row 0 at the origin (x, y, yaw) -> nav_msgs/OccupancyGrid (an
    OccupancyGridArray: its data a flat int8 array)."""
    msg = OccupancyGridArray()
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    msg.info = map_metadata(data.shape, resolution, origin, stamp)
    msg.data = np.ascontiguousarray(data, dtype=np.int8).ravel()
    return msg


def grid_update_msg(cells: np.ndarray, x: int, y: int, frame_id: str,
                    stamp) -> OccupancyGridUpdate:
    """int8 cells (height, width) of a grid from cell (x, y) -> map_msgs/OccupancyGridUpdate (an
    OccupancyGridUpdateArray: its data a flat int8 array)."""
    msg = OccupancyGridUpdateArray()
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    msg.x, msg.y = int(x), int(y)
    msg.height, msg.width = (int(n) for n in cells.shape)
    msg.data = np.ascontiguousarray(cells, dtype=np.int8).ravel()
    return msg


def with_update(msg, update):
    """The OccupancyGrid ``msg`` with a map_msgs/OccupancyGridUpdate's window written in (as
    rviz applies ``costmap_updates``; costmap_2d sends the full grid only when its geometry
    changes, unless ``always_send_full_costmap``). ValueError when the window does not fit."""
    w, h = msg.info.width, msg.info.height
    x, y, uw, uh = update.x, update.y, update.width, update.height
    if x < 0 or y < 0 or x + uw > w or y + uh > h or len(update.data) != uw * uh:
        raise ValueError(f"costmap update {uw} x {uh} at ({x}, {y}) with {len(update.data)} "
                         f"cells does not fit the {w} x {h} costmap")
    data = np.array(msg.data, dtype=np.int8).reshape(h, w)
    data[y:y + uh, x:x + uw] = np.asarray(update.data, dtype=np.int8).reshape(uh, uw)
    out = OccupancyGrid(info=msg.info, data=data.ravel())
    out.header.frame_id = msg.header.frame_id
    out.header.stamp = update.header.stamp if not update.header.stamp.is_zero() \
        else msg.header.stamp
    return out
