"""Messages <-> the navigation cores' arrays (costmaps, plans, poses, twists, clouds)."""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Point32, PolygonStamped, PoseStamped, Twist
from nav_msgs.msg import OccupancyGrid, Path
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointField

from omni_common.se2 import quaternion_from_yaw, yaw_from_quaternion

from ..costmap.costs import occupancy_from_costs
from ..costmap.grid import Costmap2D


def pose2d_from_transform(tf) -> np.ndarray:
    """(x, y, yaw) of a geometry_msgs/TransformStamped (planar: roll and pitch ignored)."""
    t, q = tf.transform.translation, tf.transform.rotation
    return np.array([t.x, t.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)])


def pose2d_from_pose(pose) -> np.ndarray:
    q = pose.orientation
    return np.array([pose.position.x, pose.position.y,
                     yaw_from_quaternion(q.x, q.y, q.z, q.w)])


def quaternion_is_valid(q) -> bool:
    vals = [q.x, q.y, q.z, q.w]
    return all(math.isfinite(v) for v in vals) and sum(v * v for v in vals) > 1e-6


def compose2d(a, b) -> np.ndarray:
    """a (+) b for planar poses."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1],
                     math.atan2(math.sin(a[2] + b[2]), math.cos(a[2] + b[2]))])


def transform_poses(tf_pose, poses: np.ndarray) -> np.ndarray:
    """Poses (n, 3) given in frame B, expressed in frame A, with tf_pose = pose of B in A."""
    c, s = math.cos(tf_pose[2]), math.sin(tf_pose[2])
    out = np.empty_like(poses)
    out[:, 0] = tf_pose[0] + c * poses[:, 0] - s * poses[:, 1]
    out[:, 1] = tf_pose[1] + s * poses[:, 0] + c * poses[:, 1]
    out[:, 2] = np.arctan2(np.sin(poses[:, 2] + tf_pose[2]), np.cos(poses[:, 2] + tf_pose[2]))
    return out


def pose_stamped(x, y, yaw, frame, stamp) -> PoseStamped:
    msg = PoseStamped()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.pose.position.x, msg.pose.position.y = float(x), float(y)
    q = quaternion_from_yaw(float(yaw))
    (msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z,
     msg.pose.orientation.w) = q
    return msg


def path_msg(poses: np.ndarray, frame: str, stamp) -> Path:
    msg = Path()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.poses = [pose_stamped(p[0], p[1], p[2], frame, stamp) for p in poses]
    return msg


def twist_msg(twist) -> Twist:
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = (float(v) for v in twist)
    return msg


def occupancy_grid_msg(costmap: Costmap2D, frame: str, stamp) -> OccupancyGrid:
    msg = OccupancyGrid()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    msg.info.map_load_time = stamp
    msg.info.resolution = costmap.resolution
    msg.info.width, msg.info.height = costmap.size_x, costmap.size_y
    msg.info.origin.position.x, msg.info.origin.position.y = costmap.origin_x, costmap.origin_y
    msg.info.origin.orientation.w = 1.0
    msg.data = occupancy_from_costs(costmap.data).ravel().tolist()
    return msg


def map_arrays(msg: OccupancyGrid):
    """(int8 data (h, w), resolution, origin_x, origin_y, origin_yaw) of an OccupancyGrid."""
    info = msg.info
    data = np.asarray(msg.data, dtype=np.int8).reshape(info.height, info.width)
    return data, info.resolution, info.origin.position.x, info.origin.position.y, \
        pose2d_from_pose(info.origin)[2]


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


CLOUD_FIELDS_TRAJ = [PointField("x", 0, PointField.FLOAT32, 1),
                     PointField("y", 4, PointField.FLOAT32, 1),
                     PointField("z", 8, PointField.FLOAT32, 1),
                     PointField("theta", 12, PointField.FLOAT32, 1),
                     PointField("cost", 16, PointField.FLOAT32, 1)]
CLOUD_FIELDS_GRID = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in
                     enumerate(["x", "y", "z", "path_cost", "goal_cost", "occ_cost",
                                "total_cost"])]


def trajectory_cloud(trajs_poses: np.ndarray, costs: np.ndarray, frame: str, stamp):
    """dwa_local_planner's trajectory_cloud: every point of every valid trajectory."""
    keep = costs >= 0.0
    p = trajs_poses[keep]
    c = np.repeat(costs[keep], p.shape[1])
    p = p.reshape(-1, 3)
    rows = np.column_stack([p[:, 0], p[:, 1], np.zeros(len(p)), p[:, 2], c]).astype(np.float32)
    header = path_msg(np.zeros((0, 3)), frame, stamp).header
    return point_cloud2.create_cloud(header, CLOUD_FIELDS_TRAJ, rows.tolist())


def cost_grid_cloud(costmap: Costmap2D, path_cost, goal_cost, occ_cost, frame, stamp):
    """dwa_local_planner's cost_cloud: per cell path, goal, obstacle and total cost."""
    my, mx = np.mgrid[0:costmap.size_y, 0:costmap.size_x]
    wx, wy = costmap.map_to_world(mx, my)
    total = path_cost + goal_cost + occ_cost
    rows = np.column_stack([wx.ravel(), wy.ravel(), np.zeros(wx.size), path_cost.ravel(),
                            goal_cost.ravel(), occ_cost.ravel(), total.ravel()])
    rows = rows[np.isfinite(rows).all(axis=1)].astype(np.float32)
    header = path_msg(np.zeros((0, 3)), frame, stamp).header
    return point_cloud2.create_cloud(header, CLOUD_FIELDS_GRID, rows.tolist())
