"""The global planners' ROS side under move_base (``~<Name>/``, Name = NavfnROS or GlobalPlanner).

Publishes ``plan`` (nav_msgs/Path, latched) and ``potential`` (NavfnROS: sensor_msgs/PointCloud2
with a ``pot`` field, when visualize_potential; GlobalPlannerROS: nav_msgs/OccupancyGrid scaled
to publish_scale, when publish_potential); service ``make_plan`` (nav_msgs/GetPlan: from
req.start to req.goal, the planner's default_tolerance, as navfn's and global_planner's).
"""
from __future__ import annotations

import threading

import numpy as np
import rospy
from nav_msgs.msg import OccupancyGrid, Path
from nav_msgs.srv import GetPlan, GetPlanResponse
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import Header

from omni_common.conversions import grid_to_msg, path_msg

POTENTIAL_FIELDS = [PointField("x", 0, PointField.FLOAT32, 1),
                    PointField("y", 4, PointField.FLOAT32, 1),
                    PointField("z", 8, PointField.FLOAT32, 1),
                    PointField("pot", 12, PointField.FLOAT32, 1)]


class GlobalPlannerROS:
    """global_planner/GlobalPlanner under its class name, on the global costmap; the potential
    as an OccupancyGrid."""

    def __init__(self, name: str, planner, costmap, goal_pose):
        self.name, self.planner, self.costmap = name, planner, costmap
        self.goal_pose = goal_pose  # PoseStamped -> ((x, y, yaw) in the global frame, error)
        self.lock = threading.Lock()
        self.plan_pub = rospy.Publisher(f"~{name}/plan", Path, queue_size=1, latch=True)
        self.potential_pub = self._potential_publisher()
        self.service = rospy.Service(f"~{name}/make_plan", GetPlan, self._srv_make_plan)

    def _potential_publisher(self):
        return rospy.Publisher(f"~{self.name}/potential", OccupancyGrid, queue_size=1)

    def _potential_msg(self, cm, potential, stamp):
        """The potential's message (None: not published)."""
        p = self.planner.params
        if not p.publish_potential:
            return None
        finite = np.isfinite(potential)
        top = potential[finite].max() if finite.any() else 1.0
        scaled = np.where(finite, potential * p.publish_scale / max(top, 1e-9), -1)
        return grid_to_msg(scaled.astype(np.int8), cm.resolution, (cm.origin_x, cm.origin_y, 0.0),
                           self.frame, stamp)

    def shutdown(self):
        """Replaced by another global planner (move_base's reconfigure)."""
        self.service.shutdown()

    @property
    def frame(self) -> str:
        return self.costmap.params.global_frame

    def make_plan(self, start, goal, tolerance=None, costmap=None):
        """A plan on ``costmap`` (default: a snapshot of the global costmap); the potential
        published as configured."""
        cm = costmap if costmap is not None else self.costmap.snapshot()
        with self.lock:
            res = self.planner.make_plan(cm, start, goal, tolerance=tolerance)
            potential = self.planner.potential
        self.publish_potential(cm, potential)
        return res

    def publish_plan(self, poses):
        self.plan_pub.publish(path_msg(poses, self.frame, rospy.Time.now()))

    def publish_potential(self, cm, potential):
        if self.potential_pub is None or potential is None or \
                self.potential_pub.get_num_connections() == 0:
            return
        msg = self._potential_msg(cm, potential, rospy.Time.now())
        if msg is not None:
            self.potential_pub.publish(msg)

    def _srv_make_plan(self, req):
        resp = GetPlanResponse()
        resp.plan.header.frame_id = self.frame
        resp.plan.header.stamp = rospy.Time.now()
        start, err = self.goal_pose(req.start)
        goal, err2 = self.goal_pose(req.goal)
        if start is None or goal is None:
            rospy.logwarn("%s/make_plan: %s", self.name, err or err2)
            return resp
        res = self.make_plan(start, goal)
        if not res.ok:
            rospy.logwarn("%s/make_plan: %s", self.name, res.reason)
            return resp
        resp.plan = path_msg(res.poses, self.frame, rospy.Time.now())
        return resp


class NavfnROS(GlobalPlannerROS):
    """navfn/NavfnROS: the potential as a PointCloud2 with a ``pot`` field, when
    visualize_potential."""

    def _potential_publisher(self):
        if not self.planner.params.visualize_potential:
            return None
        return rospy.Publisher(f"~{self.name}/potential", PointCloud2, queue_size=1)

    def _potential_msg(self, cm, potential, stamp):
        my, mx = np.nonzero(np.isfinite(potential))
        wx, wy = cm.map_to_world(mx, my)
        rows = np.column_stack([wx, wy, np.zeros(len(wx)), potential[my, mx]])
        return point_cloud2.create_cloud(Header(frame_id=self.frame, stamp=stamp),
                                         POTENTIAL_FIELDS, rows.astype(np.float32).tolist())
