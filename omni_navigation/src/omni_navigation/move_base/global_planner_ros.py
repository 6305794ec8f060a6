"""move_base's planner plugins on ROS: the global planner and the local planner adapters.

GlobalPlannerROS (``~<Name>/``, Name = NavfnROS or GlobalPlanner):
  publishes ``plan`` (nav_msgs/Path, latched) and ``potential`` (navfn: sensor_msgs/PointCloud2
  with a ``pot`` field, when visualize_potential; global_planner: nav_msgs/OccupancyGrid scaled
  to publish_scale, when publish_potential); service ``make_plan`` (nav_msgs/GetPlan: from
  req.start to req.goal, the planner's default_tolerance, as navfn's and global_planner's).
LocalController (``~<Name>/``, Name = TrajectoryPlannerROS or DWAPlannerROS):
  subscribes ``odom`` (nav_msgs/Odometry: the robot's velocity); publishes ``local_plan``,
  ``global_plan`` (nav_msgs/Path), ``cost_cloud`` (sensor_msgs/PointCloud2, with
  publish_cost_grid_pc) and, for DWA, ``trajectory_cloud`` (with publish_traj_pc);
  dynamic_reconfigure server (BaseLocalPlanner.cfg or DWAPlanner.cfg), a change used from the
  next control cycle.
"""
from __future__ import annotations

import threading

import numpy as np
import rospy
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from nav_msgs.srv import GetPlan, GetPlanResponse
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import Header

from omni_common.conversions import grid_to_msg, path_msg
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import compose

from ..dwa.conversions import cost_grid_cloud, trajectory_cloud
from ..dwa.reconfigure import DWA_PLANNER
from ..trajectory_planner.reconfigure import BASE_LOCAL_PLANNER

ZERO = (0.0, 0.0, 0.0)
RECONFIGURE = {"dwa": DWA_PLANNER, "trajectory": BASE_LOCAL_PLANNER}
POTENTIAL_FIELDS = [PointField("x", 0, PointField.FLOAT32, 1),
                    PointField("y", 4, PointField.FLOAT32, 1),
                    PointField("z", 8, PointField.FLOAT32, 1),
                    PointField("pot", 12, PointField.FLOAT32, 1)]


class GlobalPlannerROS:
    """The global planner under its plugin name, on the global costmap."""

    def __init__(self, name: str, kind: str, planner, costmap, goal_pose):
        self.name, self.kind, self.planner, self.costmap = name, kind, planner, costmap
        self.goal_pose = goal_pose  # PoseStamped -> ((x, y, yaw) in the global frame, error)
        self.lock = threading.Lock()
        self.plan_pub = rospy.Publisher(f"~{name}/plan", Path, queue_size=1, latch=True)
        p = planner.params
        self.potential_pub = None
        if kind == "navfn" and p.visualize_potential:
            self.potential_pub = rospy.Publisher(f"~{name}/potential", PointCloud2, queue_size=1)
        elif kind == "global_planner":
            self.potential_pub = rospy.Publisher(f"~{name}/potential", OccupancyGrid,
                                                 queue_size=1)
        self.service = rospy.Service(f"~{name}/make_plan", GetPlan, self._srv_make_plan)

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
        p = self.planner.params
        stamp = rospy.Time.now()
        finite = np.isfinite(potential)
        if self.kind == "navfn":
            my, mx = np.nonzero(finite)
            wx, wy = cm.map_to_world(mx, my)
            rows = np.column_stack([wx, wy, np.zeros(len(wx)), potential[my, mx]])
            msg = point_cloud2.create_cloud(Header(frame_id=self.frame, stamp=stamp),
                                            POTENTIAL_FIELDS, rows.astype(np.float32).tolist())
        elif p.publish_potential:
            top = potential[finite].max() if finite.any() else 1.0
            scaled = np.where(finite, potential * p.publish_scale / max(top, 1e-9), -1)
            msg = grid_to_msg(scaled.astype(np.int8), cm.resolution,
                              (cm.origin_x, cm.origin_y, 0.0), self.frame, stamp)
        else:
            return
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


class LocalController:
    """The local planner on the local costmap, with the global plan moved into its frame."""

    def __init__(self, name: str, kind: str, planner, local_costmap, global_frame: str):
        self.name, self.kind, self.planner = name, kind, planner
        self.costmap, self.global_frame = local_costmap, global_frame
        self.cfg = planner.params
        self.global_plan = np.zeros((0, 3))
        self.vel = np.zeros(3)
        self.pose = None
        self.odom_sub = rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=1)
        ns = f"~{name}/"
        self.local_pub = rospy.Publisher(ns + "local_plan", Path, queue_size=1)
        self.global_pub = rospy.Publisher(ns + "global_plan", Path, queue_size=1)
        self.cost_pub = rospy.Publisher(ns + "cost_cloud", PointCloud2, queue_size=1)
        self.traj_pub = rospy.Publisher(ns + "trajectory_cloud", PointCloud2, queue_size=1) \
            if kind == "dwa" else None
        self.pending = None  # parameters from dynamic_reconfigure, used from the next cycle
        self.reconfigure = ReconfigureServer(RECONFIGURE[kind], self.cfg, self._on_reconfigure,
                                             f"~{name}")

    def _on_reconfigure(self, cfg):
        self.pending = cfg

    def _apply_pending(self):
        cfg, self.pending = self.pending, None
        if cfg is not None:
            self.cfg = cfg
            self.planner.reconfigure(cfg)

    def close(self):
        """Replaced by another local planner (move_base's reconfigure)."""
        self.odom_sub.unregister()

    def _on_odom(self, msg: Odometry):
        t = msg.twist.twist
        v = np.array([t.linear.x, t.linear.y, t.angular.z])
        if np.all(np.isfinite(v)):
            self.vel = v

    def reset(self):
        self.planner.reset()

    def set_plan(self, plan_global: np.ndarray):
        self.global_plan = plan_global

    def _local_inputs(self):
        self._apply_pending()
        pose = self.costmap.get_robot_pose()
        if pose is None:
            return None
        tf_pose = self.costmap.lookup(self.global_frame)
        if tf_pose is None:
            return None
        self.pose = pose
        self.planner.set_plan(compose(tf_pose, self.global_plan))
        return pose

    def compute(self):
        pose = self._local_inputs()
        if pose is None:
            return False, ZERO, "no robot pose in the local costmap's frame"
        cm = self.costmap.snapshot()
        res = self.planner.compute_velocity(cm, self.costmap.layered.footprint,
                                            self.costmap.circumscribed_cost(), pose, self.vel)
        self._publish(res, self.costmap.params.global_frame)
        if not res.ok:
            rospy.logwarn_throttle(1.0, "move_base: %s: %s", self.name, res.reason)
        return res.ok, tuple(res.twist), res.reason

    def goal_reached(self) -> bool:
        if self._local_inputs() is None or len(self.global_plan) == 0:
            return False
        return self.planner.goal_reached(self.pose, self.vel)

    def _publish(self, res, frame):
        stamp = rospy.Time.now()
        self.local_pub.publish(path_msg(res.local_plan, frame, stamp))
        if res.context is not None:
            self.global_pub.publish(path_msg(res.context.plan, frame, stamp))
        if self.traj_pub is not None and self.cfg.publish_traj_pc and \
                res.trajectories is not None:
            self.traj_pub.publish(trajectory_cloud(res.trajectories.poses, res.costs, frame,
                                                   stamp))
        if self.cfg.publish_cost_grid_pc and res.context is not None and \
                self.cost_pub.get_num_connections() > 0:
            xy, columns = self.planner.cost_cloud(res.context)
            self.cost_pub.publish(cost_grid_cloud(xy, columns, frame, stamp))
