"""dwa_local_planner's debug clouds (the scored trajectories, the per-cell critic costs) and our
markers of the moving bodies the MovingObstacle critic tracks."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointField
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

MOVING = ColorRGBA(1.0, 0.3, 0.1, 0.7)

CLOUD_FIELDS_TRAJ = [PointField("x", 0, PointField.FLOAT32, 1),
                     PointField("y", 4, PointField.FLOAT32, 1),
                     PointField("z", 8, PointField.FLOAT32, 1),
                     PointField("theta", 12, PointField.FLOAT32, 1),
                     PointField("cost", 16, PointField.FLOAT32, 1)]


def _header(frame: str, stamp) -> Header:
    header = Header()
    header.frame_id, header.stamp = frame, stamp
    return header


def trajectory_cloud(trajs_poses: np.ndarray, costs: np.ndarray, frame: str, stamp):
    """dwa_local_planner's trajectory_cloud: every point of every valid trajectory."""
    keep = costs >= 0.0
    p = trajs_poses[keep]
    c = np.repeat(costs[keep], p.shape[1])
    p = p.reshape(-1, 3)
    rows = np.column_stack([p[:, 0], p[:, 1], np.zeros(len(p)), p[:, 2], c]).astype(np.float32)
    return point_cloud2.create_cloud(_header(frame, stamp), CLOUD_FIELDS_TRAJ, rows.tolist())


def cost_grid_cloud(xy: np.ndarray, columns: dict, frame: str, stamp):
    """dwa_local_planner's cost_cloud: one point per cell centre ``xy`` (n, 2) [m] with a field
    per critic (``columns``: name -> (n,) cost, already scaled) and their ``total_cost``.

    Cells where a critic rejects (NaN or a negative cost) are left out, as in ROS.
    """
    names = list(columns)
    costs = np.column_stack([np.asarray(columns[n], dtype=float) for n in names]) \
        if names else np.zeros((len(xy), 0))
    keep = np.all(np.isfinite(costs) & (costs >= 0.0), axis=1)
    total = costs.sum(axis=1)
    rows = np.column_stack([xy, np.zeros(len(xy)), costs, total])[keep].astype(np.float32)
    fields = [PointField(n, 4 * i, PointField.FLOAT32, 1)
              for i, n in enumerate(["x", "y", "z", *names, "total_cost"])]
    return point_cloud2.create_cloud(_header(frame, stamp), fields, rows.tolist())


def moving_obstacle_markers(bodies, frame: str, stamp) -> MarkerArray:
    """One cylinder per tracked moving body (its radius, where it was last seen) and an arrow
    to where it will be 1 s later; a DELETEALL first, so that bodies no longer tracked go."""
    out = MarkerArray()
    clear = Marker()
    clear.action = Marker.DELETEALL
    out.markers.append(clear)
    for i, body in enumerate(bodies):
        for kind in (Marker.CYLINDER, Marker.ARROW):
            m = Marker()
            m.header = _header(frame, stamp)
            m.ns, m.id, m.type, m.action = "moving_obstacles", 2 * i + (kind == Marker.ARROW), \
                kind, Marker.ADD
            m.pose.orientation.w = 1.0
            m.color = MOVING
            if kind == Marker.CYLINDER:
                m.pose.position.x, m.pose.position.y = (float(v) for v in body.centre)
                m.pose.position.z = 0.5
                m.scale.x = m.scale.y = 2.0 * float(body.radius)
                m.scale.z = 1.0
            else:
                ahead = body.centre + body.velocity
                m.points = [Point(float(body.centre[0]), float(body.centre[1]), 1.0),
                            Point(float(ahead[0]), float(ahead[1]), 1.0)]
                m.scale.x, m.scale.y, m.scale.z = 0.05, 0.1, 0.1
            out.markers.append(m)
    return out
